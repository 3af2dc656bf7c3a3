"""Reduced-order transfer functions of an exact (transcendental) transfer function H(s)
(seed 000 App. A), next to the modal truncation, and their error against H.

With k the low-frequency power of H (k = 2 for a free rigid body: H ~ K₀/s²) and the
variable x = ω²/ω₁² (s = iω), g(x) = (iω)ᵏ H(iω) is analytic in x up to the first pole x = 1:

- **pole–zero product** (App. A: the Taylor coefficient at λ = 0 fixes the gain, the exact roots
  of D and N the factors):  H_n(s) = K₀/sᵏ · Πⱼ (1 − s²/zⱼ²) / Πⱼ (1 − s²/pⱼ²), the first n poles
  pⱼ² = −ωⱼ² and the first n zeros zⱼ² = −ω(λⱼ)² (complex λ of :mod:`.zeros`: a tip zero on
  arg λ = π/4 gives z² > 0, the non-minimum-phase pair);
- **Taylor (Padé)**: the Taylor coefficients of g in x (Cauchy's integral of the exact H on
  the circle |x| = 1/2, inside the radius of convergence: complex λ through the generated
  ``characteristic_complex``) and the [n/n] Padé approximant in x (``scipy.interpolate.pade``):
  a rational TF built from the expansion at s = 0 alone;
- **modal truncation**: the system-mode model with the rigid mode and n flexible modes.

:func:`error` is the RMS of the magnitude error in dB over a fixed band, so that orders compare.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import pade

CHEB_NODES = 64          # points on the Cauchy circle


def low_frequency_power(model, output, p, input=None):
    """k of H ~ K₀/sᵏ at s → 0 (from |H| at two small frequencies), and ω₁."""
    w1 = float(model.omega(model.exact_roots(1, p), p)[0])
    wa, wb = 1e-3 * w1, 2e-3 * w1
    Ha, Hb = model.frequency_response([wa, wb], output, p, input=input)
    k = int(round(np.log(abs(Ha) / abs(Hb)) / np.log(wb / wa)))
    return k, w1


def exact_at(model, output, x, p, input=None):
    """g(x) = sᵏ H(s)/… at complex x = ω²/ω₁² (s² = −ω₁² x): H = C M(λ)⁻¹ B at complex λ =
    λ₁ x^(1/4) (generated ``characteristic_complex``; the row scaling cancels in H)."""
    oi, j = model.output_index(output), model.input_index(input)
    fc = model.function("characteristic_complex")
    lam1 = float(model.exact_roots(1, p)[0])
    out = []
    for xv in np.atleast_1d(x):
        lam = lam1 * complex(xv) ** (1.0 / model.meta["lambda_power"])
        Mr, Mi, Br, Bi, Cr, Ci = (v.full() for v in fc(lam.real, lam.imag, p)[:6])
        z = np.linalg.solve(Mr + 1j * Mi, (Br + 1j * Bi)[:, j])
        out.append(((Cr + 1j * Ci)[oi] @ z))
    return np.array(out)


def taylor_coefficients(model, output, p, m, input=None):
    """(c₀..c_m of g(x) = Σ cᵢ xⁱ, k, ω₁) by Cauchy's integral on |x| = 1/2 (inside the
    radius of convergence 1, the first pole): cᵢ = (1/N) Σ g(r e^{iθ}) e^{−iiθ} / rⁱ."""
    if model.electrical_states:
        raise ValueError("Taylor coefficients of the mechanical TF only (no motors)")
    k, w1 = low_frequency_power(model, output, p, input)
    if k % 2:
        raise ValueError(f"low-frequency power {k} is odd: no series in s²")
    r, N = 0.5, CHEB_NODES
    th = 2 * np.pi * (np.arange(N) + 0.5) / N
    x = r * np.exp(1j * th)
    g = (-w1 ** 2 * x) ** (k // 2) * exact_at(model, output, x, p, input)
    c = np.array([np.mean(g * np.exp(-1j * i * th)) / r ** i for i in range(m + 1)])
    return c.real, k, w1


def product_form(model, output, n, p, input=None, lam_zeros=None):
    """H_n(iω) as a callable: K₀/sᵏ Π(1 − s²/z²)/Π(1 − s²/p²) with the first n poles/zeros
    (``lam_zeros``: the zeros as complex λ, if already known; the first n are used)."""
    k, w1 = low_frequency_power(model, output, p, input)
    wa = 1e-3 * w1
    K0 = ((1j * wa) ** k * model.frequency_response([wa], output, p, input=input)[0]).real
    w_p = model.omega(model.exact_roots(n, p), p)
    if lam_zeros is None:
        lam_zeros = model.zeros(output, n, p, input=input) if n else np.array([])
    lam_z = np.asarray(lam_zeros)[:n]
    c = float(model.omega(1.0, p)[0])              # ω = c λ^(power/2)
    power = model.meta["lambda_power"] / 2
    z2 = -(c * lam_z.astype(complex) ** power) ** 2          # s² at the zeros

    def H(omega):
        s2 = -np.asarray(omega, float) ** 2
        num = np.prod([1 - s2 / z for z in z2], axis=0) if len(z2) else 1.0
        den = np.prod([1 - s2 / (-wp ** 2) for wp in w_p], axis=0)
        return K0 / (1j * np.asarray(omega, float)) ** k * num / den
    return H, {"K0": K0, "k": k, "poles_rad_s": w_p.tolist(),
               "zeros_s2": [[float(v.real), float(v.imag)] for v in z2]}


def pade_form(model, output, n, p, input=None, **_):
    """H_n(iω) from the [n/n] Padé approximant in x = ω²/ω₁² of the Taylor series of g."""
    import warnings
    coef, k, w1 = taylor_coefficients(model, output, p, 2 * n, input)
    with warnings.catch_warnings():   # high orders: the Padé system is ill-conditioned (the
        warnings.simplefilter("ignore")   # far poles barely touch the series at s = 0)
        num, den = pade(coef, n)

    def H(omega):
        x = (np.asarray(omega, float) / w1) ** 2
        return num(x) / den(x) / (1j * np.asarray(omega, float)) ** k
    return H, {"k": k, "taylor": coef.tolist(),
               "poles_rad_s": (w1 * np.sqrt(np.roots(den.coeffs).astype(complex))).tolist()}


def modal_form(model, output, n, p, input=None, **_):
    """The modal truncation of an exact TF: residues and poles of its first n modes."""
    modal = model.sibling("system_modes", n)

    def H(omega):
        return modal.frequency_response(omega, output, p, input=input)
    return H, {}


FORMS = {"pole-zero product": product_form, "Taylor [n/n] Pade": pade_form,
         "modal truncation": modal_form}


def error(H_r, H_exact) -> float:
    """RMS over the grid of 20 log10 |H_r / H| [dB]."""
    d = 20 * np.log10(np.abs(H_r) / np.abs(H_exact))
    return float(np.sqrt(np.mean(d ** 2)))


def study(model, output, p, orders, omega, input=None) -> dict:
    """Every form at every order on ``omega``: {"exact": H, form: {n: (H, error, info)}}."""
    exact = model.frequency_response(omega, output, p, input=input)
    out = {"omega": omega, "exact": exact}
    lam_z = model.zeros(output, max(orders), p, input=input)       # once, for every order
    for name, form in FORMS.items():
        out[name] = {}
        for n in orders:
            H, info = form(model, output, n, p, input, lam_zeros=lam_z)
            Hn = H(omega)
            out[name][n] = (Hn, error(Hn, exact), info)
    return out
