"""Admissible functions for assumed-mode models: clamped–free (cantilever) beam modes.

ψᵢ(ξ) = cosh λᵢξ − cos λᵢξ − σᵢ (sinh λᵢξ − sin λᵢξ),  1 + cos λᵢ cosh λᵢ = 0,
σᵢ = (sinh λᵢ − sin λᵢ)/(cosh λᵢ + cos λᵢ), normalised so that ∫₀¹ ψᵢ² dξ = 1 and ψᵢ(1) = ±2
(Craig et al. 1990, p. 8; the report uses φᵢ(x) = L ψᵢ(x/L), so φᵢ(L) = ±2L = ±72 in).

The hyperbolic part is evaluated as A e^{λ(ξ−1)} + B e^{−λξ}: cosh − σ sinh cancels to
O(e^{−λ}) and would lose every digit for λ ≳ 35 if computed directly.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import brentq


@lru_cache(maxsize=None)
def cantilever_roots(n: int) -> tuple:
    """First n roots of 1 + cos λ cosh λ = 0, written as cos λ + 1/cosh λ = 0 (bounded)."""
    f = lambda lam: np.cos(lam) + 1.0 / np.cosh(lam)
    roots = []
    for k in range(1, n + 1):
        centre = (2 * k - 1) * np.pi / 2
        roots.append(brentq(f, centre - 0.5 if k > 1 else 1.0, centre + 0.5 if k > 1 else 2.5, xtol=1e-14,
                            rtol=1e-15, maxiter=200))
    return tuple(roots)


def cantilever_sigma(lam: float) -> float:
    """σ = (sinh λ − sin λ)/(cosh λ + cos λ), divided through by cosh λ."""
    e1 = np.exp(-lam)
    return (1 - e1 * e1 - 2 * e1 * np.sin(lam)) / (1 + e1 * e1 + 2 * e1 * np.cos(lam))


def cantilever_mode(lam: float, xi: np.ndarray, derivative: int = 0) -> np.ndarray:
    """ψ⁽ᵏ⁾(ξ) (derivative with respect to ξ) of the cantilever mode with root ``lam``."""
    sig = cantilever_sigma(lam)
    e1 = np.exp(-lam)
    # cosh λξ − σ sinh λξ = A e^{λ(ξ−1)} + B e^{−λξ}
    A = (e1 + np.cos(lam) + np.sin(lam)) / (1 + 2 * np.cos(lam) * e1 + e1 * e1)
    B = 0.5 * (1.0 + sig)
    k = derivative
    hyper = A * lam ** k * np.exp(lam * (xi - 1.0)) + B * (-lam) ** k * np.exp(-lam * xi)
    trig_c = -lam ** k * np.cos(lam * xi + k * np.pi / 2)
    trig_s = sig * lam ** k * np.sin(lam * xi + k * np.pi / 2)
    return hyper + trig_c + trig_s


def gauss_legendre(n: int = 200):
    """Nodes and weights on [0, 1]."""
    z, wts = np.polynomial.legendre.leggauss(n)
    return 0.5 * (z + 1.0), 0.5 * wts
