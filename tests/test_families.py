"""Galerkin approximating-function families (derive/families.py; seed 003, Hu & Ulsoy 1994).

Checked against values computed independently of the module: tabulated roots, closed-form
integrals, a Hermite-cubic FEM with a geometric-stiffness matrix, the corrected closed form of
seed 003 eq. (3.4), adaptive quadrature and finite differences.
"""
import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import quad_vec

from flexsym.derive import families as F
from flexsym.derive.families import FAMILIES, cross_integrals, eigenvalues, integrals, shapes

XI = np.linspace(0.0, 1.0, 201)
LOADED = [("free", 0.0), ("free", 1.5), ("free", 2.4), ("free", -40.0), ("free", -3000.0),
          ("hinged", 0.0), ("hinged", 10.0), ("hinged", 19.5), ("hinged", -40.0)]
KEYS = {"int", "int_xi", "tip", "tip_slope", "mass", "stiffness", "slope0", "slope1", "slope2"}


def every_family():
    yield "clamped_free", {}
    yield "clamped_hinged", {}
    yield "weighted", {"eta": 0.35}
    for end, load in LOADED:
        yield "axially_loaded", {"load": load, "end": end}


def fem(load, end, n, elements=60):
    """Ω⁴ of the clamped beam ψ'''' + nψ'' = Ω⁴ψ: Hermite cubics, K − n K_G (dead load)."""
    h = 1.0 / elements
    k = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                  [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h ** 3
    m = h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                            [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    g = np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
                  [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]]) / (30 * h)
    size = 2 * (elements + 1)
    K, M, G = (np.zeros((size, size)) for _ in range(3))
    for e in range(elements):
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += k
        M[s, s] += m
        G[s, s] += g
    keep = [i for i in range(2, size) if not (end == "hinged" and i == size - 2)]
    sub = np.ix_(keep, keep)
    return sla.eigh((K - load * G)[sub], M[sub], eigvals_only=True)[:n]


def test_roots_against_tabulated_values():
    cf = [1.875104, 4.694091, 7.854757, 10.995541]
    assert eigenvalues("clamped_free", 4) == pytest.approx(cf, abs=1e-6)
    lam = eigenvalues("clamped_hinged", 6)
    assert lam[:4] == pytest.approx([3.926602, 7.068583, 10.210176, 13.351769], abs=1e-6)
    assert np.tan(lam) == pytest.approx(np.tanh(lam), abs=1e-12)
    assert lam[-1] == pytest.approx(6.25 * np.pi, abs=1e-12)     # (k + ¼)π, e^{-2λ} off


@pytest.mark.parametrize("end, load", LOADED)
def test_loaded_roots_count_and_order_against_fem(end, load):
    omega4 = eigenvalues("axially_loaded", 6, load=load, end=end) ** 4
    assert np.all(np.diff(omega4) > 0)
    assert omega4 == pytest.approx(fem(load, end, 6), rel=3e-5)   # FEM error ~1e-5, no gap


@pytest.mark.parametrize("family, opts", list(every_family()))
def test_clamped_root_sign_and_normalisation(family, opts):
    n = 6
    scale = np.array([1.0, 1.0, 20.0, 400.0])        # ≈ λ_max^k
    for k in (0, 1):
        assert np.abs(shapes(family, n, [0.0], k, **opts)) == pytest.approx(0, abs=1e-12 * scale[k])
    assert np.all(shapes(family, n, [0.0], 2, **opts) > 0)
    T = integrals(family, n, **opts)
    assert set(T) == KEYS
    assert all(T[k].shape == ((n,) if T[k].ndim == 1 else (n, n)) for k in T)
    if family != "weighted":
        assert T["mass"] == pytest.approx(np.eye(n), abs=1e-13)


@pytest.mark.parametrize("family, opts", [f for f in every_family() if f[0] != "weighted"])
def test_stiffness_is_the_rayleigh_quotient(family, opts):
    """∫(ψᵢ''ψⱼ'' − n ψᵢ'ψⱼ') = Ωᵢ⁴ δᵢⱼ: the Galerkin matrices of the eigenfunctions."""
    T = integrals(family, 6, **opts)
    lam4 = eigenvalues(family, 6, **opts) ** 4
    K = T["stiffness"] - opts.get("load", 0.0) * T["slope0"]
    assert np.abs(K - np.diag(lam4)).max() < 1e-12 * lam4[-1]


@pytest.mark.parametrize("family, opts", list(every_family()))
def test_tip_conditions(family, opts):
    end = {"clamped_free": "free", "clamped_hinged": "hinged"}.get(family, opts.get("end"))
    if end is None:
        return
    d = [shapes(family, 6, [1.0], k, **opts)[:, 0] for k in range(4)]
    scale = eigenvalues(family, 6, **opts)[-1] + abs(opts.get("load", 0.0)) ** 0.5
    if end == "free":
        assert np.abs(d[2]).max() < 1e-12 * scale ** 2
        assert np.abs(d[3] + opts.get("load", 0.0) * d[1]).max() < 1e-11 * scale ** 3
    else:
        assert np.abs(d[0]).max() < 1e-13 and np.abs(d[2]).max() < 1e-12 * scale ** 2


@pytest.mark.parametrize("family, opts", list(every_family()))
def test_derivatives_by_finite_differences(family, opts):
    x, h = np.linspace(0.05, 0.95, 19), 1e-5
    for k in range(3):
        fd = (shapes(family, 4, x + h, k, **opts) - shapes(family, 4, x - h, k, **opts)) / (2 * h)
        exact = shapes(family, 4, x, k + 1, **opts)
        assert np.abs(fd - exact).max() < 1e-6 * (1 + np.abs(exact).max())


@pytest.mark.parametrize("end, load", [("free", 1.0), ("hinged", 12.0), ("free", -30.0)])
def test_loaded_mode_satisfies_the_field_equation(end, load):
    """ψ'''' + nψ'' = Ω⁴ψ, ψ'''' from central differences of ψ'''."""
    x, h = np.linspace(0.05, 0.95, 10), 1e-5
    om4 = eigenvalues("axially_loaded", 4, load=load, end=end) ** 4
    d4 = (shapes("axially_loaded", 4, x + h, 3, load=load, end=end)
          - shapes("axially_loaded", 4, x - h, 3, load=load, end=end)) / (2 * h)
    res = d4 + load * shapes("axially_loaded", 4, x, 2, load=load, end=end) \
        - om4[:, None] * shapes("axially_loaded", 4, x, 0, load=load, end=end)
    assert np.abs(res).max() < 1e-5 * om4[-1]


@pytest.mark.parametrize("end, family", [("free", "clamped_free"), ("hinged", "clamped_hinged")])
def test_zero_load_reproduces_the_unloaded_families(end, family):
    lam = eigenvalues(family, 6)
    assert eigenvalues("axially_loaded", 6, load=0.0, end=end) == pytest.approx(lam, abs=1e-12)
    for k in range(4):
        diff = shapes("axially_loaded", 6, XI, k, load=0.0, end=end) - shapes(family, 6, XI, k)
        assert np.abs(diff).max() < 1e-10 * lam[-1] ** k


def test_against_the_corrected_closed_form_of_eq_3_4():
    """φ = cosh εξ − cos δξ − ξ_c (sinh εξ − (ε/δ) sin δξ), ξ_c from φ''(1) = 0 (free end)."""
    load = 1.2
    om = eigenvalues("axially_loaded", 3, load=load)
    for i, o in enumerate(om):
        d = np.sqrt(load / 2 + np.sqrt(load ** 2 / 4 + o ** 4))
        e = np.sqrt(-load / 2 + np.sqrt(load ** 2 / 4 + o ** 4))
        xc = (e ** 2 * np.cosh(e) + d ** 2 * np.cos(d)) / (e ** 2 * np.sinh(e) + e * d * np.sin(d))
        phi = np.cosh(e * XI) - np.cos(d * XI) - xc * (np.sinh(e * XI) - e / d * np.sin(d * XI))
        psi = shapes("axially_loaded", 3, XI, load=load)[i]
        assert psi == pytest.approx(phi * psi[-1] / phi[-1], abs=1e-11)
        printed = lambda x: np.cosh(e * x) - np.cos(d * x) - xc * (np.sinh(e * x) - np.sin(d * x))
        assert abs((printed(1e-6) - printed(-1e-6)) / 2e-6) > 1e-3   # printed form: φ'(0) ≠ 0


@pytest.mark.parametrize("end, limit", [("free", np.pi ** 2 / 4),
                                        ("hinged", 4.493409457909064 ** 2)])   # tan √n = √n
def test_first_eigenvalue_vanishes_at_the_buckling_load(end, limit):
    loads = limit - np.array([2e-4, 1e-4])
    om4 = [eigenvalues("axially_loaded", 1, load=n, end=end)[0] ** 4 for n in loads]
    zero = loads[1] - om4[1] * (loads[1] - loads[0]) / (om4[1] - om4[0])
    assert zero == pytest.approx(limit, abs=1e-7)
    close = eigenvalues("axially_loaded", 2, load=limit - 1e-6, end=end)
    assert close[0] ** 4 < 1e-4 and close[1] > 3.0               # no root lost below the grid
    with pytest.raises(ValueError, match="buckling"):
        eigenvalues("axially_loaded", 1, load=limit + 1e-3, end=end)


@pytest.mark.parametrize("end, family", [("free", "clamped_free"), ("hinged", "clamped_hinged")])
def test_eigenvalue_linear_in_load_with_the_slope_integral(end, family):
    """dΩ₁⁴/dn at n = 0 is −∫ψ₁'² (first-order perturbation of the Rayleigh quotient)."""
    h = 1e-3
    om4 = [eigenvalues("axially_loaded", 1, load=n, end=end)[0] ** 4 for n in (-h, 0.0, h)]
    slope = (om4[2] - om4[0]) / (2 * h)
    assert slope == pytest.approx(-integrals(family, 1)["slope0"][0, 0], rel=1e-6)
    assert abs(om4[2] - 2 * om4[1] + om4[0]) < 1e-2 * abs(om4[2] - om4[0])


def test_cantilever_closed_form_integrals():
    """ψᵢ(1) = ±2, ∫ψᵢ = 2σᵢ/λᵢ, ∫ξψᵢ = 2/λᵢ² (cantilever modes, Blevins table 8-1 form)."""
    lam = eigenvalues("clamped_free", 6)
    sig = (np.sinh(lam) - np.sin(lam)) / (np.cosh(lam) + np.cos(lam))
    T = integrals("clamped_free", 6)
    assert T["tip"] == pytest.approx(2 * (-1.0) ** np.arange(6), abs=1e-13)
    assert T["int"] == pytest.approx(2 * sig / lam, abs=1e-14)
    assert T["int_xi"] == pytest.approx(2 / lam ** 2, abs=1e-14)


@pytest.mark.parametrize("family, opts", [("clamped_hinged", {}), ("weighted", {"eta": 0.6}),
                                          ("axially_loaded", {"load": -800.0, "end": "hinged"})])
def test_tables_against_adaptive_quadrature(family, opts):
    T = integrals(family, 5, **opts)
    d = lambda x, k: shapes(family, 5, [x], k, **opts)[:, 0] 
    q = lambda g: quad_vec(g, 0, 1, epsabs=1e-14, epsrel=1e-14, limit=400)[0]
    assert T["tip_slope"] == pytest.approx(d(1.0, 1), abs=1e-13)
    assert T["int_xi"] == pytest.approx(q(lambda x: x * d(x, 0)), abs=1e-13)
    for p in (1, 2):
        ref = q(lambda x: x ** p * np.outer(d(x, 1), d(x, 1)))
        assert T[f"slope{p}"] == pytest.approx(ref, abs=1e-11)
    K = q(lambda x: np.outer(d(x, 2), d(x, 2)))
    assert np.abs(T["stiffness"] - K).max() < 1e-12 * np.abs(K).max()


@pytest.mark.parametrize("eta", [0.0, 0.25, 0.5, 1.0])
def test_weighted_tables_assemble_from_pure_and_cross_tables(eta):
    n = 6
    TF, TH = integrals("clamped_free", n), integrals("clamped_hinged", n)
    X = cross_integrals("clamped_free", "clamped_hinged", n)
    W = integrals("weighted", n, eta=eta)
    for key, w in W.items():
        if w.ndim == 2:
            ref = ((1 - eta) ** 2 * TF[key] + eta * (1 - eta) * (X[key] + X[key].T)
                   + eta ** 2 * TH[key])
        else:
            ref = (1 - eta) * TF[key] + eta * TH[key]
        assert np.abs(w - ref).max() < 1e-12 * max(1.0, np.abs(w).max()), key


def test_weighted_family_is_the_combination_and_not_renormalised():
    eta = 0.4
    w = shapes("weighted", 5, XI, 2, eta=eta)
    assert w == pytest.approx(eta * shapes("clamped_hinged", 5, XI, 2)
                              + (1 - eta) * shapes("clamped_free", 5, XI, 2), abs=1e-12)
    X = cross_integrals("clamped_free", "clamped_hinged", 5)["mass"]
    mass = integrals("weighted", 5, eta=eta)["mass"]
    ref = eta ** 2 + (1 - eta) ** 2 + 2 * eta * (1 - eta) * np.diag(X)
    assert np.diag(mass) == pytest.approx(ref)
    assert np.all(np.diag(mass) < 1 - 1e-3)


def test_large_arguments_do_not_overflow():
    psi = shapes("clamped_hinged", 40, XI, 3)
    assert np.all(np.isfinite(psi))
    T = integrals("clamped_hinged", 40)
    assert T["mass"] == pytest.approx(np.eye(40), abs=1e-12)
    T = integrals("axially_loaded", 3, load=-2e5)            # ε ≈ 450: boundary layer at ξ = 0
    om4 = eigenvalues("axially_loaded", 3, load=-2e5) ** 4
    assert T["mass"] == pytest.approx(np.eye(3), abs=1e-12)
    assert np.abs(T["stiffness"] + 2e5 * T["slope0"] - np.diag(om4)).max() < 1e-11 * om4[-1]


@pytest.mark.parametrize("call", [
    lambda: shapes("clamped_pinned", 2, XI),
    lambda: shapes("clamped_free", 2, XI, eta=0.5),
    lambda: shapes("weighted", 2, XI),
    lambda: shapes("weighted", 2, XI, eta=1.5),
    lambda: shapes("axially_loaded", 2, XI),
    lambda: shapes("axially_loaded", 2, XI, load="big"),
    lambda: shapes("axially_loaded", 2, XI, load=1.0, end="pinned"),
    lambda: shapes("axially_loaded", 2, XI, load=3.0),
    lambda: shapes("clamped_free", 2, XI, 4),
    lambda: shapes("clamped_free", 0, XI),
    lambda: shapes("clamped_free", 2, [1.5]),
    lambda: integrals("weighted", 2, eta=0.5, load=1.0),
    lambda: cross_integrals("clamped_free", "axially_loaded", 2, {}, {"end": "free"}),
    lambda: eigenvalues("weighted", 2, eta=0.5),
])
def test_bad_requests_raise_one_line_value_errors(call):
    with pytest.raises(ValueError) as info:
        call()
    assert "\n" not in str(info.value)


def test_family_names():
    assert FAMILIES == ("clamped_free", "clamped_hinged", "weighted", "axially_loaded")
    assert F.BUCKLING_HINGED == pytest.approx(20.1907286, abs=1e-7)
