"""Roots of the characteristic function: bracketing on the scaled D(λ), safeguarded Newton.

D(λ) = det M(λ) is evaluated from the generated boundary matrix, rows equilibrated (a positive
factor per row, so signs and roots are unchanged), D'(λ) from the AD derivative dM/dλ as
Σᵢ det(M with row i replaced by dMᵢ) — well defined even where M is singular.

Bracketing walks a grid of step ``step`` (well below the root spacing, ≈ π for a beam) and
also probes every interval where D' changes sign without D doing so: a close pair of roots
(or a double root) hides there, and the extremum of D is located to decide. Every bracket is
then refined by Newton steps kept inside the bracket (bisection when a step leaves it) to
|Δλ| ≤ tol·max(1, λ).
"""
from __future__ import annotations

import numpy as np


def equilibrated(M: np.ndarray) -> np.ndarray:
    """Rows divided by their max-norm (batched over leading axes)."""
    scale = np.max(np.abs(M), axis=-1, keepdims=True)
    scale[scale == 0] = 1.0
    return M / scale


def det_and_derivative(M: np.ndarray, dM: np.ndarray):
    """D and D' for a batch of matrices (..., n, n); rows scaled together with dM."""
    scale = np.max(np.abs(M), axis=-1, keepdims=True)
    scale[scale == 0] = 1.0
    Ms, dMs = M / scale, dM / scale
    D = np.linalg.det(Ms)
    n = M.shape[-1]
    dD = np.zeros_like(D)
    for i in range(n):
        A = Ms.copy()
        A[..., i, :] = dMs[..., i, :]
        dD += np.linalg.det(A)
    return D, dD


MAX_PHASE_STEP = np.pi / 8   # no field's wavenumber advances more than this per grid step


GEOMETRIC = 0.25             # near λ = 0 the spacing is at most this fraction of λ


def adaptive_grid(lo, hi, step, rate=None):
    """Grid on [lo, hi]: spacing ≤ step, ≤ MAX_PHASE_STEP / rate(λ) (fine in λ and in η), and
    geometric (≤ GEOMETRIC·λ) close to λ = 0, where roots of a soft driveline can sit."""
    head = []
    a = lo
    while a < min(hi, step / GEOMETRIC):
        head.append(a)
        a *= 1 + GEOMETRIC
    start = a if head else lo
    coarse = np.concatenate([np.array(head), np.arange(start, hi + step / 2, step)])
    if rate is None:
        return coarse
    r = rate(coarse)
    pieces = [coarse[:1]]
    for a, b, ra, rb in zip(coarse[:-1], coarse[1:], r[:-1], r[1:]):
        m = max(1, int(np.ceil((b - a) * max(ra, rb) / MAX_PHASE_STEP)))
        pieces.append(np.linspace(a, b, m + 1)[1:])
    return np.concatenate(pieces)


def find_roots(D_dD, k: int, lam_min: float = 1e-4, lam_max: float = 200.0, step: float = 0.05,
               tol: float = 1e-13, grow: bool = True, rate=None):
    """First k roots of D in (lam_min, lam_max]; ``D_dD(array) -> (D, D')`` is vectorized,
    ``rate(array)`` the largest phase rate dΛ/dλ of the fields (refines the grid)."""
    roots = []
    lo, width = lam_min, 2.0
    while len(roots) < k and lo < lam_max:
        hi = min(lam_max, lo + width)
        width *= 2
        grid = adaptive_grid(lo, hi, step, rate)
        D, dD = D_dD(grid)
        for a, b, Da, Db, dDa, dDb in zip(grid[:-1], grid[1:], D[:-1], D[1:], dD[:-1], dD[1:]):
            if Da == 0.0:
                roots.append(float(a))
            elif Da * Db < 0:
                roots.append(_refine(D_dD, a, b, Da, tol))
            elif dDa * dDb < 0:
                # extremum inside without a sign change: a close pair if D crosses zero there
                m = _extremum(D_dD, a, b)
                Dm = D_dD(np.array([m]))[0][0]
                if Dm == 0.0 or Dm * Da < 0:
                    roots.append(_refine(D_dD, a, m, Da, tol))
                    roots.append(_refine(D_dD, m, b, Dm, tol))
        lo = hi
        if not grow:
            break
    roots = sorted(roots)
    return np.array(roots[:k])


def _refine(D_dD, a, b, Da, tol):
    x = 0.5 * (a + b)
    for _ in range(200):
        D, dD = (v[0] for v in D_dD(np.array([x])))
        if D == 0.0:
            return float(x)
        if D * Da < 0:
            b = x
        else:
            a, Da = x, D
        step = D / dD if dD != 0 else np.inf
        xn = x - step
        if not (a < xn < b):
            xn = 0.5 * (a + b)
        if abs(xn - x) <= tol * max(1.0, abs(x)) or (b - a) <= tol * max(1.0, abs(x)):
            return float(xn)
        x = xn
    return float(x)


def _extremum(D_dD, a, b):
    _, da = (v[0] for v in D_dD(np.array([a])))
    for _ in range(60):
        m = 0.5 * (a + b)
        _, dm = (v[0] for v in D_dD(np.array([m])))
        if dm * da > 0:
            a, da = m, dm
        else:
            b = m
    return 0.5 * (a + b)
