"""Galerkin approximating-function families for a beam clamped at ξ = 0, and their integrals.

Seed 003 (Hu & Ulsoy 1994, § 3; BRIEF § D, § E). n dimensionless shape functions ψᵢ(ξ) per
family, ξ = x/L ∈ [0, 1], ψᵢ(0) = ψᵢ'(0) = 0, ∫₀¹ ψᵢ² dξ = 1, ψᵢ''(0) > 0, d/dξ throughout.

- ``clamped_free``: cantilever modes, 1 + cos λ cosh λ = 0 (:mod:`.admissible`);
- ``clamped_hinged``: ψ(1) = ψ''(1) = 0, tan λ = tanh λ (λ = 3.9266, 7.0686, 10.2102, …),
  ψ = cosh λξ − cos λξ − σ (sinh λξ − sin λξ), σ = (cosh λ − cos λ)/(sinh λ − sin λ);
- ``weighted``: ψᵢ = η ψᵢ^CH + (1 − η) ψᵢ^CF, option ``eta`` ∈ [0, 1], not renormalised;
- ``axially_loaded``: eigenfunctions of EI w'''' + N w'' + ρA ẅ = 0 (N compressive positive),
  i.e. ψ'''' + n ψ'' = Ω⁴ ψ with n = NL²/EI (option ``load``, negative = tension) and
  Ω⁴ = ρAω²L⁴/EI; option ``end``: ``"free"`` (dead load, ψ''(1) = 0, ψ'''(1) + n ψ'(1) = 0,
  buckling at n = π²/4) or ``"hinged"`` (ψ(1) = ψ''(1) = 0, buckling at n = 20.1907…).
  δ² = n/2 + √(n²/4 + Ω⁴), ε² = −n/2 + √(n²/4 + Ω⁴) (δ² − ε² = n, δε = Ω²), mode
  φ = cosh εξ − cos δξ − ξ_c (sinh εξ − (ε/δ) sin δξ) (eq. 3.4 as printed lacks ε/δ: φ'(0) ≠ 0).

Evaluation is overflow-free: hyperbolic terms as A e^{λ(ξ−1)} + B e^{−λξ} (CF, CH), the loaded
modes in the basis sin δξ/δ, cos δξ, e^{−εξ}, e^{−ε} sinh(εξ)/ε (:func:`.exact.loaded_basis`,
here in NumPy: bounded, independent as ε → 0 at buckling or δ → 0 in tension) with the null
vector of the 4×4 boundary matrix as coefficients. Loaded eigenvalues are bracketed on a grid
of step 0.02 in v = min(δ, ε) (the other is √(v² + |n|); roots are ≈ π apart in v). Integrals:
composite Gauss–Legendre (exact to rounding for these functions).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from .admissible import cantilever_mode, cantilever_roots

FAMILIES = ("clamped_free", "clamped_hinged", "weighted", "axially_loaded")
_OPTIONS = {"clamped_free": (), "clamped_hinged": (), "weighted": ("eta",),
            "axially_loaded": ("load", "end")}
BUCKLING_FREE = np.pi ** 2 / 4
BUCKLING_HINGED = brentq(lambda s: np.sin(s) - s * np.cos(s), 4.4, 4.6, xtol=1e-15) ** 2


def _real(value):
    """float(value) for a real number (not a bool), else NaN."""
    ok = isinstance(value, (int, float, np.number)) and not isinstance(value, bool)
    return float(value) if ok else np.nan


def _options(family, n, options):
    """Validate family, n and options; return them as a hashable tuple (defaults filled)."""
    if family not in FAMILIES:
        raise ValueError(f"unknown family {family!r}; expected one of {', '.join(FAMILIES)}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    extra = set(options) - set(_OPTIONS[family])
    if extra:
        raise ValueError(f"family {family!r} takes no option {', '.join(sorted(extra))}")
    if family == "weighted":
        eta = _real(options.get("eta"))
        if not 0.0 <= eta <= 1.0:
            raise ValueError(f"weighted needs the option eta in [0, 1], "
                             f"got {options.get('eta')!r}")
        return (eta,)
    if family == "axially_loaded":
        end = options.get("end", "free")
        if end not in ("free", "hinged"):
            raise ValueError(f"end must be 'free' or 'hinged', got {end!r}")
        load = _real(options.get("load"))
        limit = BUCKLING_FREE if end == "free" else BUCKLING_HINGED
        if not np.isfinite(load) or load >= limit:
            raise ValueError(f"axially_loaded needs a finite load below buckling ({limit:.6g}), "
                             f"got {options.get('load')!r}")
        return (load, end)
    return ()


@lru_cache(maxsize=None)
def _hinged_roots(n):
    """First n roots of tan λ = tanh λ (sin λ − cos λ tanh λ = 0), each within 0.5 of (k + ¼)π."""
    f = lambda lam: np.sin(lam) - np.cos(lam) * np.tanh(lam)
    return tuple(brentq(f, (k + 0.25) * np.pi - 0.5, (k + 0.25) * np.pi + 0.5, xtol=1e-15,
                        rtol=1e-15) for k in range(1, n + 1))


def _hinged_mode(lam, xi, k):
    """k-th derivative of cosh λξ − cos λξ − σ(sinh λξ − sin λξ), σ = (cosh λ − cos λ)/(sinh λ −
    sin λ); cosh λξ − σ sinh λξ = A e^{λ(ξ−1)} + B e^{−λξ}, A = (1 − σ)e^λ/2, B = (1 + σ)/2."""
    e1 = np.exp(-lam)
    den = 1 - e1 * e1 - 2 * e1 * np.sin(lam)
    sig = (1 + e1 * e1 - 2 * e1 * np.cos(lam)) / den
    A = (np.cos(lam) - np.sin(lam) - e1) / den
    B = 0.5 * (1 + sig)
    hyper = A * lam ** k * np.exp(lam * (xi - 1)) + B * (-lam) ** k * np.exp(-lam * xi)
    ph = lam * xi + k * np.pi / 2
    return hyper + lam ** k * (sig * np.sin(ph) - np.cos(ph))


def _wavenumbers(v, load):
    """(δ, ε) from the smaller one v: compression δ = √(v² + n), ε = v; tension δ = v."""
    other = np.sqrt(v * v + abs(load))
    return (other, v) if load > 0 else (v, other)


def _loaded_basis(d, e, xi, k):
    """Rows: k-th ξ-derivatives of sin δξ/δ, cos δξ, e^{−εξ}, e^{−ε} sinh(εξ)/ε (bounded; δ, ε
    or ξ may be arrays): e^{−ε} sinh εξ = e^{ε(ξ−1)}(−expm1(−2εξ))/2, e^{−ε} cosh εξ =
    (e^{ε(ξ−1)} + e^{−ε(ξ+1)})/2."""
    d, e, xi = np.broadcast_arrays(*(np.asarray(a, float) for a in (d, e, xi)))
    ph = d * xi + k * np.pi / 2
    f1 = xi * np.sinc(d * xi / np.pi) if k == 0 else d ** (k - 1) * np.sin(ph)
    grow = np.exp(e * (xi - 1))
    if k % 2:
        f4 = e ** (k - 1) * (grow + np.exp(-e * (xi + 1))) / 2
    else:
        safe = np.where(e > 0, e, 1.0)
        f4 = e ** k * grow * np.where(e > 0, -np.expm1(-2 * safe * xi) / (2 * safe), xi)
    return np.array([f1, d ** k * np.cos(ph), (-e) ** k * np.exp(-e * xi), f4])


def _boundary_matrix(v, load, end):
    """Boundary rows ψ(0), ψ'(0) and the tip rows (free: ψ''(1), ψ'''(1) + nψ'(1), combined
    without cancellation as −ε²cos δ, δε² sin δ, −εδ²e^{−ε}, δ² e^{−ε}cosh ε), each of unit
    norm; v scalar → (4, 4), v array → (len v, 4, 4)."""
    d, e = _wavenumbers(np.asarray(v, float), load)
    rows = [_loaded_basis(d, e, 0.0, 0), _loaded_basis(d, e, 0.0, 1)]
    if end == "free":
        rows += [_loaded_basis(d, e, 1.0, 2),
                 np.array([-e * e * np.cos(d), d * e * e * np.sin(d), -e * d * d * np.exp(-e),
                           d * d * (1 + np.exp(-2 * e)) / 2])]
    else:
        rows += [_loaded_basis(d, e, 1.0, 0), _loaded_basis(d, e, 1.0, 2)]
    M = np.moveaxis(np.array(rows), (0, 1), (-2, -1))
    return M / np.linalg.norm(M, axis=-1, keepdims=True)


def _det(v, load, end):
    """D(v) = det of the row-normalised boundary matrix (its zeros are the eigenvalues)."""
    return np.linalg.det(_boundary_matrix(v, load, end))


@lru_cache(maxsize=None)
def _loaded_roots(n, load, end):
    """First n zeros v of D, bracketed on a grid of step 0.02 (extended until n are found).
    A root below the first grid point (load within ~1e-12 of buckling) changes the sign of
    D there against the unloaded beam's and is refused."""
    v0 = 1e-6
    if np.sign(_det(v0, load, end)) != np.sign(_det(v0, 0.0, end)):
        raise ValueError(f"load {load!r} is too close to buckling to resolve the first mode")
    roots, lo = [], v0
    while len(roots) < n and lo < 10.0 * n + 100.0:      # ≈ π apart: n roots by v ≈ π(n + 1)
        grid = np.concatenate([[lo], np.arange(lo + 0.02, lo + 10.0, 0.02)])
        D = _det(grid, load, end)
        for i in np.flatnonzero(np.sign(D[:-1]) * np.sign(D[1:]) < 0):
            roots.append(brentq(_det, grid[i], grid[i + 1], args=(load, end), xtol=1e-15,
                                rtol=1e-15))
        lo = grid[-1]
    if len(roots) < n:
        raise ValueError(f"found {len(roots)} of {n} eigenvalues for load {load!r}")
    return tuple(roots[:n])


def eigenvalues(family: str, n: int, **options) -> np.ndarray:
    """Frequency parameters of the first n modes of a family.

    Parameters
    ----------
    family : str
        ``clamped_free`` (λ: 1 + cos λ cosh λ = 0), ``clamped_hinged`` (tan λ = tanh λ) or
        ``axially_loaded`` (Ω = (ρAω²L⁴/EI)^{1/4} = √(δε), options ``load`` and ``end``).
    n : int
        Number of modes.
    **options
        As for :func:`shapes`.

    Returns
    -------
    numpy.ndarray
        (n,) increasing; ∫ψᵢ''ψⱼ'' dξ = λᵢ⁴ δᵢⱼ for the unloaded families and
        ∫(ψᵢ''ψⱼ'' − n ψᵢ'ψⱼ') dξ = Ωᵢ⁴ δᵢⱼ for the loaded one.
    """
    opts = _options(family, n, options)
    if family == "weighted":
        raise ValueError("the weighted family is not a set of eigenfunctions")
    if family == "clamped_free":
        return np.array(cantilever_roots(n))
    if family == "clamped_hinged":
        return np.array(_hinged_roots(n))
    return np.array([np.sqrt(np.prod(_wavenumbers(v, opts[0]))) for v in _loaded_roots(n, *opts)])


def _nodes(kmax, per_panel=32):
    """Composite Gauss–Legendre on [0, 1]: max(4, ⌈kmax/4⌉) panels for wavenumbers ≤ kmax."""
    m = max(4, int(np.ceil(kmax / 4)))
    z, w = np.polynomial.legendre.leggauss(per_panel)
    edges = np.linspace(0.0, 1.0, m + 1)
    h = np.diff(edges)[:, None]
    return (edges[:-1, None] + h * (z + 1) / 2).ravel(), (h * w / 2).ravel()


@lru_cache(maxsize=None)
def _pure(family, n, opts):
    """(evaluate(ξ, k) → (n, len ξ) unnormalised, scale (n,), kmax) for CF, CH and loaded."""
    if family in ("clamped_free", "clamped_hinged"):
        lams = cantilever_roots(n) if family == "clamped_free" else _hinged_roots(n)
        mode = cantilever_mode if family == "clamped_free" else _hinged_mode
        raw = lambda x, k: np.array([mode(lam, x, k) for lam in lams])
        kmax = lams[-1]
    else:
        load, end = opts
        modes = []
        for v in _loaded_roots(n, load, end):
            c = np.linalg.svd(_boundary_matrix(v, load, end))[2][-1]   # the null vector
            modes.append((*_wavenumbers(v, load), c))
        raw = lambda x, k: np.array([c @ _loaded_basis(d, e, x, k) for d, e, c in modes])
        kmax = max(modes[-1][:2])
    x, w = _nodes(kmax)
    return raw, np.sign(raw(np.zeros(1), 2)[:, 0]) / np.sqrt(raw(x, 0) ** 2 @ w), kmax


def _evaluate(family, n, opts, xi, k):
    """(ψᵢ⁽ᵏ⁾(ξ), kmax) for validated options (the weighted family from its two parts)."""
    if family == "weighted":
        (h, kh), (f, kf) = (_evaluate(fam, n, (), xi, k)
                            for fam in ("clamped_hinged", "clamped_free"))
        return opts[0] * h + (1 - opts[0]) * f, max(kh, kf)
    raw, scale, kmax = _pure(family, n, opts)
    return scale[:, None] * raw(xi, k), kmax


def shapes(family: str, n: int, xi, derivative: int = 0, **options) -> np.ndarray:
    """The first n shape functions of a family, or a derivative, at the points ξ.

    Parameters
    ----------
    family : str
        One of :data:`FAMILIES` (the equations are in the module docstring).
    n : int
        Number of functions (≥ 1).
    xi : array_like
        Points ξ = x/L in [0, 1].
    derivative : int
        k = 0, 1, 2 or 3: d^k ψᵢ/dξ^k.
    **options
        ``eta`` (weighted, required, 0 ≤ η ≤ 1); ``load`` (axially_loaded, required,
        n = NL²/EI, compression positive, below buckling) and ``end`` ("free" default, "hinged").

    Returns
    -------
    numpy.ndarray
        (n, len(xi)); row i is ψᵢ⁽ᵏ⁾, ∫ψᵢ² = 1 (before weighting), ψᵢ''(0) > 0.

    Raises
    ------
    ValueError
        Unknown family or option, a bad value, ξ outside [0, 1].
    """
    opts = _options(family, n, options)
    if derivative not in (0, 1, 2, 3):
        raise ValueError(f"derivative must be 0, 1, 2 or 3, got {derivative!r}")
    xi = np.atleast_1d(np.asarray(xi, float))
    if xi.ndim != 1 or not np.all((xi >= 0) & (xi <= 1)):
        raise ValueError("xi must be a 1-d array of points in [0, 1]")
    return _evaluate(family, n, opts, xi, derivative)[0]


def cross_integrals(family_a: str, family_b: str, n: int, options_a=None, options_b=None) -> dict:
    """Integral tables of the mixed products of two families' functions over ξ ∈ [0, 1].

    Parameters
    ----------
    family_a, family_b : str
        Families of :data:`FAMILIES`.
    n : int
        Number of functions of each.
    options_a, options_b : dict, optional
        Their options (as for :func:`shapes`).

    Returns
    -------
    dict of numpy.ndarray
        The keys of :func:`integrals`: "mass" ∫ψᵢᵃψⱼᵇ, "stiffness" ∫ψᵢᵃ''ψⱼᵇ'', "slope0/1/2"
        ∫ξᵏψᵢᵃ'ψⱼᵇ' (n, n); the vectors are family a's. With X = cross(CF, CH) the weighted
        family's tables are (1−η)² T_CF + η(1−η)(X + Xᵀ) + η² T_CH (matrices) and
        (1−η) v_CF + η v_CH (vectors).
    """
    oa = _options(family_a, n, dict(options_a or {}))
    ob = _options(family_b, n, dict(options_b or {}))
    x, w = _nodes(max(_evaluate(f, n, o, np.zeros(1), 0)[1] for f, o in ((family_a, oa),
                                                                          (family_b, ob))))
    a = [_evaluate(family_a, n, oa, x, k)[0] for k in range(3)]
    b = [_evaluate(family_b, n, ob, x, k)[0] for k in range(3)]
    out = {"int": a[0] @ w, "int_xi": a[0] @ (w * x),
           "tip": _evaluate(family_a, n, oa, np.ones(1), 0)[0][:, 0],
           "tip_slope": _evaluate(family_a, n, oa, np.ones(1), 1)[0][:, 0],
           "mass": (a[0] * w) @ b[0].T, "stiffness": (a[2] * w) @ b[2].T}
    for p in range(3):
        out[f"slope{p}"] = (a[1] * w * x ** p) @ b[1].T
    return out


def integrals(family: str, n: int, **options) -> dict:
    """Integral table of the first n shape functions of a family over ξ ∈ [0, 1].

    Parameters
    ----------
    family : str
        One of :data:`FAMILIES`.
    n : int
        Number of functions.
    **options
        As for :func:`shapes`.

    Returns
    -------
    dict of numpy.ndarray
        "int" ∫ψᵢ, "int_xi" ∫ξψᵢ, "tip" ψᵢ(1), "tip_slope" ψᵢ'(1) (n,); "mass" ∫ψᵢψⱼ,
        "stiffness" ∫ψᵢ''ψⱼ'', "slope0", "slope1", "slope2" ∫ξᵏψᵢ'ψⱼ' (n, n); composite
        Gauss–Legendre, ~1e-15 relative to each table's scale (λ⁴ for the stiffness).
    """
    return cross_integrals(family, family, n, options, options)
