"""Exact solution against Appendix A of Craig, Mattice & Coleman (1990)."""
import math

import numpy as np
import pytest

import flexsym


def paper_D(l, eps, delta):
    return (eps * l ** 3 * (1 + np.cos(l) * np.cosh(l)) + (1 + l * l * delta ** 2) * np.sin(l) * np.cosh(l)
            + 2 * l * delta * np.sin(l) * np.sinh(l) + (l * l * delta ** 2 - 1) * np.cos(l) * np.sinh(l))


def test_D_is_the_papers_up_to_a_positive_smooth_factor(exact):
    p = exact.params()
    P = dict(zip(exact.parameter_names, p))
    rhoA = P["rho"] * math.pi * P["d"] ** 2 / 4
    eps, delta = P["J"] / (rhoA * P["L"] ** 3), P["R"] / P["L"]
    ls = np.array([0.7, 1.3, 2.9, 3.7, 6.1, 9.4, 13.2])
    M = exact.characteristic(ls, p)[0]
    ratio = np.linalg.det(M) / (paper_D(ls, eps, delta) * np.exp(-ls) * ls ** 7 * (1 + ls) ** -10)
    assert np.allclose(ratio, ratio[0], rtol=1e-9)


def test_no_overflow_for_large_lambda(exact):
    ls = np.linspace(150, 260, 50)
    D, dD = exact.D(ls, exact.params())
    assert np.all(np.isfinite(D)) and np.all(np.isfinite(dD))
    roots = exact.exact_roots(70, exact.params(), lam_max=240)
    assert np.all(np.diff(roots) > 2.0)            # ≈ π apart, none duplicated
    assert roots[-1] == pytest.approx((70 - 0.5) * math.pi, rel=1e-4)   # clamped-pinned-like asymptote


def test_published_system_and_cantilever_roots(exact):
    lam_sys = exact.eigenvalues(4)
    assert np.round(lam_sys, 3) == pytest.approx([2.393, 4.807, 7.895, 11.018], abs=1e-9)
    cant = exact.zeros("theta", 4).real
    assert np.round(cant, 3) == pytest.approx([1.875, 4.694, 7.855, 10.996], abs=1e-9)
    p = exact.params()
    # the paper evaluated f at its rounded roots
    f_sys = exact.omega(np.round(lam_sys, 3), p) / 2 / np.pi
    assert f_sys == pytest.approx([8.941, 36.077, 97.318, 189.536], rel=1e-4)
    f_cant = exact.omega(np.round(cant, 3), p) / 2 / np.pi
    assert f_cant == pytest.approx([5.489, 34.401, 96.334, 188.78], rel=1e-4)


def test_tip_zeros_on_the_diagonal(exact):
    z = exact.zeros("tip", 4)
    assert np.round(z.real, 3) == pytest.approx([2.12, 5.081, 8.129, 11.214], abs=1.1e-3)
    assert np.abs(z.imag - z.real) == pytest.approx(0, abs=1e-5)     # arg λ = π/4
    assert np.abs(z) == pytest.approx([2.998, 7.186, 11.496, 15.859], abs=1e-3)


def test_root_count_against_fem(exact):
    """Every exact root below λ = 16 has one FEM partner (Ritz upper bound), none extra."""
    roots = exact.exact_roots(5, exact.params())
    fem = flexsym.load("hub_beam", "fem", 40)
    lf = fem.eigenvalues(8)
    below = lf[lf < roots[-1] + 1.0]
    assert len(below) == len(roots)
    assert np.all(below >= roots - 1e-9) and np.allclose(below, roots, rtol=1e-5)


def test_compiled_and_casadi_backends_agree(exact):
    pure = flexsym.load("hub_beam", "exact", backend="casadi")
    p = exact.params({"R": 2.0, "J": 0.1})
    assert np.allclose(pure.eigenvalues(5, p), exact.eigenvalues(5, p), rtol=1e-12)


def test_transfer_function_low_frequency_is_rigid_body(exact):
    """θ/u → −1/(I_total ω²) as ω → 0 (rigid rotation of disk + beam)."""
    p = exact.params()
    P = dict(zip(exact.parameter_names, p))
    rhoA = P["rho"] * math.pi * P["d"] ** 2 / 4
    L, R = P["L"], P["R"]
    I_tot = P["J"] + rhoA * ((R + L) ** 3 - R ** 3) / 3
    w = np.array([0.05, 0.1])
    H = exact.frequency_response(w, "theta")
    assert H.real * -(I_tot * w ** 2) == pytest.approx([1, 1], rel=1e-3)


def test_exact_modes_match_many_mode_truncation(exact):
    """Exact TF and a 30-system-mode truncation agree between resonances."""
    sm = flexsym.load("hub_beam", "system_modes", 30)
    w = np.array([20.0, 120.0, 400.0, 900.0])
    for out in ("theta", "tip"):
        He = exact.frequency_response(w, out)
        Hm = sm.frequency_response(w, out)
        assert np.allclose(Hm.real, He.real, rtol=2e-3), out
