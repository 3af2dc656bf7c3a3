"""Independent solutions of axially loaded beams, for the tests: shooting on the 4th-order ODE.

Dimensionless (L = EI = ρA = 1): a clamped root, w(0) = w'(0) = 0, and

    w'''' = (n(x) w')' + (ω̄² + s γ²) w,
    n(x) = γ² (δ (1 − x) + (1 − x²)/2) + μ γ² (1 + δ) − n_c,

γ = Ω√(ρAL⁴/EI), δ = R/L, s = 1 bending in the plane of rotation (the softening ρAΩ²w), 0
flapwise; μ = M_tip/(ρAL); n_c = NL²/EI a compressive end load. Free tip: w''(1) = 0,
w'''(1) − n(1) w'(1) + μ (ω̄² + s γ²) w(1) = 0; or a hinged tip: w(1) = w''(1) = 0. Two
solutions from the root (w'' = 1 or w''' = 1) are integrated with scipy's DOP853 and the 2×2
tip determinant D(ω̄²) is bracketed on a grid and refined with brentq. Nothing here is shared
with flexsym's derivation (no SymPy, no Ritz basis).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def _axial(x, gamma, delta, mu, n_c):
    g2 = gamma ** 2
    n = g2 * (delta * (1 - x) + (1 - x * x) / 2) + mu * g2 * (1 + delta) - n_c
    dn = -g2 * (delta + x)
    return n, dn


def tip_determinant(om2, gamma=0.0, delta=0.0, inplane=False, mu=0.0, n_c=0.0, tip="free"):
    """det of the two tip conditions on the two root solutions, at ω̄² = om2."""
    s = 1.0 if inplane else 0.0
    rhs_w = om2 + s * gamma ** 2

    def f(x, y):       # both root solutions at once: (w, w1, w2, w3) twice
        n, dn = _axial(x, gamma, delta, mu, n_c)
        y = y.reshape(2, 4)
        d4 = dn * y[:, 1] + n * y[:, 2] + rhs_w * y[:, 0]
        return np.column_stack([y[:, 1], y[:, 2], y[:, 3], d4]).ravel()

    sol = solve_ivp(f, (0.0, 1.0), [0, 0, 1, 0, 0, 0, 0, 1], method="DOP853", rtol=1e-12,
                    atol=1e-14)
    cols = []
    for w, w1, w2, w3 in sol.y[:, -1].reshape(2, 4):
        if tip == "free":
            n1 = _axial(1.0, gamma, delta, mu, n_c)[0]
            cols.append([w2, w3 - n1 * w1 + mu * rhs_w * w])
        else:
            cols.append([w, w2])
    return np.linalg.det(np.array(cols).T)


def frequencies(k, om_max=None, **kw):
    """First k ω̄ (≥ 0) of the clamped beam, by bracketing D on a grid in ω̄."""
    gamma = kw.get("gamma", 0.0)
    om_max = om_max or (k + 1.5) ** 2 * np.pi ** 2 + 3 * gamma ** 2 + 50
    grid = np.linspace(1e-6, om_max, int(12 * (k + 2)))
    D = lambda om: tip_determinant(om * om, **kw)
    vals = [D(om) for om in grid]
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa * fb < 0:
            roots.append(brentq(D, a, b, xtol=1e-13, rtol=1e-13))
            if len(roots) == k:
                return np.array(roots)
    raise ValueError(f"only {len(roots)} roots below {om_max}")


def root_near(guess, rel=0.02, **kw):
    """The oracle's root of D(ω̄²) within ±rel of ``guess`` (ValueError if D does not change
    sign there): fast, and a guess off by more than rel fails."""
    D = lambda om: tip_determinant(om * om, **kw)
    a, b = guess * (1 - rel), guess * (1 + rel)
    if D(a) * D(b) > 0:
        raise ValueError(f"no root of the oracle within {rel:.0%} of {guess}")
    return brentq(D, a, b, xtol=1e-13, rtol=1e-13)
