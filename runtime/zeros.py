"""Transmission zeros of the exact transfer functions, and the FEM root-count cross-check.

Zeros of output/input are the roots of N(λ) = det[[M, b], [c, 0]] (b the input's column of B,
c the output's row of C), found as complex λ in the first quadrant: bracketed along the rays
arg λ = π/4 (where a beam's tip zeros lie) and arg λ = 0 (real zeros), then searched by complex
Newton (AD derivative ∂/∂Re λ, analytic) from a polar grid of seeds; polished values are
deduplicated.

A Ritz model (assumed modes, FEM) has its own zeros, those of the truncated model: the finite
eigenvalues μ = s² of the second-order Rosenbrock pencil det [[K + μM, −b], [c, 0]] = 0
(prescribed coordinates imposed, as in its response), mapped to λ by λ^power = −μ/ω²(1) in the
first quadrant. They are the only zeros where the exact complex split is not derived (an
axially loaded beam's wavenumbers), and converge to the exact ones where it is (tests).
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigError


def zeros(model, output, k, p, input_index=0):
    """Transmission zeros of an output/input pair: roots of the bordered boundary matrix, complex λ
    sorted by modulus."""
    if model.method not in ("exact", "system_modes"):
        return ritz_zeros(model, output, k, p, input_index)
    why = model.meta["unavailable"].get("zeros")
    if why:
        raise ConfigError(f"{model.name}: zeros are not available ({why})")
    oi = model.output_index(output)
    fc = model.function("characteristic_complex")
    j = input_index

    def N_and_dN(lam):
        r = fc(lam.real, lam.imag, p)
        Mr, Mi, Br, Bi, Cr, Ci, dMr, dMi, dCr, dCi, dBr, dBi = (v.full() for v in r)
        A = np.block([[Mr + 1j * Mi, Br[:, j:j + 1] + 1j * Bi[:, j:j + 1]],
                      [Cr[oi:oi + 1] + 1j * Ci[oi:oi + 1], np.zeros((1, 1))]])
        dA = np.block([[dMr + 1j * dMi, dBr[:, j:j + 1] + 1j * dBi[:, j:j + 1]],
                       [dCr[oi:oi + 1] + 1j * dCi[oi:oi + 1], np.zeros((1, 1))]])
        scale = np.max(np.abs(A), axis=1, keepdims=True)
        scale[scale == 0] = 1
        A, dA = A / scale, dA / scale
        Nv = np.linalg.det(A)
        dN = sum(np.linalg.det(np.vstack([A[:i], dA[i:i + 1], A[i + 1:]]))
                 for i in range(A.shape[0]))
        return Nv, dN

    def newton(lam, limit):
        """Complex Newton; (λ, converged) — converged means a step below 1e-12|λ|."""
        for _ in range(60):
            Nv, dN = N_and_dN(lam)
            if dN == 0 or not np.isfinite(dN):
                return lam, False
            step = Nv / dN
            lam = lam - step
            if abs(lam) > limit:
                return lam, False
            if abs(step) < 1e-12 * max(1.0, abs(lam)):
                return lam, abs(N_and_dN(lam)[0]) < 1e-8
        return lam, False

    found = []
    r_max = 4.0 * k + 10
    for angle in (np.pi / 4, 0.0):
        phase = np.exp(1j * angle)
        radii = np.arange(0.05, r_max, 0.05)
        vals = np.array([N_and_dN(r * phase)[0] for r in radii])
        ref = vals[np.argmax(np.abs(vals))]
        proj = np.real(vals * np.conj(ref) / abs(ref))
        for i in np.nonzero(np.sign(proj[:-1]) * np.sign(proj[1:]) < 0)[0]:
            lam, ok = newton(0.5 * (radii[i] + radii[i + 1]) * phase, 2 * r_max)
            if ok and lam.real > 1e-6:
                found.append(lam)
    reach = max([abs(z) for z in found][:k] + [4.0 * k]) * 1.05
    for r in np.arange(0.5, reach, 0.5):
        for angle in np.linspace(0.05, np.pi / 2 - 0.05, 7):
            lam, ok = newton(r * np.exp(1j * angle), 2 * reach)
            if ok and abs(lam) <= reach and lam.real > 1e-6 and lam.imag > -1e-9:
                found.append(complex(lam.real, max(lam.imag, 0.0)))
    uniq = []
    for z in sorted(found, key=abs):
        if abs(z.imag) < 1e-12 * abs(z):   # a real zero: drop the rounding-level imaginary part
            z = complex(z.real, 0.0)
        if all(abs(z - u) > 1e-8 * max(1, abs(z)) for u in uniq):
            uniq.append(z)
    return np.array(uniq[:k])


def ritz_zeros(model, output, k, p, input_index=0):
    """Zeros of a truncated (Ritz) model as complex λ, first quadrant, by modulus (see the
    module docstring)."""
    import scipy.linalg as sla
    M, K, B, C = model.ritz(p)
    oi, j = model.output_index(output), input_index
    n = M.shape[0]
    S = np.block([[K, -B[:, j:j + 1]], [C[oi:oi + 1], np.zeros((1, 1))]])
    E = np.zeros_like(S)
    E[:n, :n] = -M
    scale = np.abs(S).max()
    mu = sla.eigvals(S / scale, E / scale)
    mu = mu[np.isfinite(mu)]
    w2 = float(model.function("frequency")(1.0, p))
    power = model.meta["lambda_power"] or 4
    lam = []
    for m in mu:
        roots = np.roots([1.0] + [0.0] * (power - 1) + [complex(m) / w2])
        lam += [complex(r.real, max(r.imag, 0.0)) for r in roots
                if r.real > 1e-9 and r.imag >= -1e-9 * abs(r)]
    lam = sorted((z if abs(z.imag) > 1e-9 * abs(z) else complex(z.real, 0.0) for z in lam),
                 key=abs)
    uniq = []
    for z in lam:
        if all(abs(z - u) > 1e-9 * abs(z) for u in uniq):
            uniq.append(z)
    return np.array(uniq[:k])


def verify_root_count(model, roots, p, elements=None):
    """FEM eigenvalues are Ritz upper bounds converging as h⁴ (beams) or h² (linear shaft
    elements); with enough elements exactly one FEM eigenvalue lies in [λₖ, λₖ(1 + 1e-3)] for
    every exact λₖ and none is left over below the last one (FEM may dip 1e-5 below through
    eigh rounding on fine meshes). Without ``elements`` the mesh is refined (×2, up to 192
    elements) until the count is decided; the problems of the finest mesh are returned."""
    roots = np.asarray(roots, float)
    meshes = [elements] if elements else [max(24, int(4 * roots[-1])) * 2 ** i for i in range(4)]
    problems = []
    for n_el in [n for n in meshes if n <= max(192, meshes[0])]:
        lf = model.sibling("fem", n_el, "casadi").eigenvalues(len(roots) + 2, p)
        problems = []
        below = lf[lf < roots[-1] * (1 + 1e-3)]
        if len(below) != len(roots):
            problems.append(f"{len(roots)} exact roots but {len(below)} FEM roots below "
                            f"{roots[-1]:.6g} ({n_el} elements)")
        else:
            rel = below / roots - 1
            if np.any(rel < -1e-5) or np.any(rel > 1e-3):
                problems.append(f"FEM and exact roots disagree (relative {rel.min():.2e}.."
                                f"{rel.max():.2e}, {n_el} elements)")
        if not problems:
            break
    return problems
