"""Tests that fail on plausible one-line bugs the rest of the suite let through (issue 8).

Each names the bug it catches (``make mutate`` applies them and checks they are killed).
"""
import numpy as np
import pytest
from scipy.optimize import brentq

import flexsym
from flexsym.runtime.roots import adaptive_grid, find_roots


# -- (a) roots.py: two roots in one grid cell ------------------------------------------------
def _cell_around(x, lam_max=4.0):
    """The grid cell of find_roots (same windows, same grid) that contains x."""
    grids = []

    def record(g):
        grids.append(np.array(g))
        return np.ones_like(g), np.zeros_like(g)
    find_roots(record, 1, lam_max=lam_max)
    cells = [(a, b) for g in grids if g.size > 1 for a, b in zip(g[:-1], g[1:]) if a <= x < b]
    assert len(cells) == 1
    return cells[0]


def test_close_pair_in_one_cell_gives_both_roots():
    """Bug: a wrong bracket value in the close-pair branch (``_refine(.., m, b, Da, ..)``)."""
    a, b = _cell_around(3.0)
    r1, r2 = a + 0.13 * (b - a), a + 0.71 * (b - a)     # like 3.001 and 3.02: one cell

    def D(g):
        g = np.asarray(g, float)
        return (g - r1) * (g - r2) * np.exp(-g), ((g - r2) + (g - r1) - (g - r1) * (g - r2)) \
            * np.exp(-g)
    # the two roots are in one cell: no sign change at the grid points, only D' changes sign
    assert D(np.array([a]))[0] * D(np.array([b]))[0] > 0
    roots = find_roots(D, 2, lam_max=4.0)
    np.testing.assert_allclose(roots, [r1, r2], rtol=0, atol=1e-12)


def test_close_pair_with_a_neighbouring_simple_root():
    a, b = _cell_around(3.0)
    r1, r2 = a + 0.3 * (b - a), a + 0.35 * (b - a)

    def D(g):
        g = np.asarray(g, float)
        f = (g - 1.5) * (g - r1) * (g - r2)
        df = (g - r1) * (g - r2) + (g - 1.5) * (g - r2) + (g - 1.5) * (g - r1)
        return f, df
    np.testing.assert_allclose(find_roots(D, 3, lam_max=4.0), [1.5, r1, r2], atol=1e-12)


def test_adaptive_grid_spacing():
    g = adaptive_grid(1e-4, 10.0, 0.05)
    assert g[0] == 1e-4 and np.all(np.diff(g) > 0) and np.max(np.diff(g)) <= 0.05 + 1e-12


# -- (b) modal damping: every flexible mode has damping ratio ζ --------------------------------
def _damping_ratios(model, zeta):
    A = model.state_space(zeta=zeta)[0]
    ev = np.linalg.eigvals(A)
    flexible = ev[np.abs(ev) > 1e-6 * np.max(np.abs(ev))]
    flexible = flexible[flexible.imag > 0]
    return -flexible.real / np.abs(flexible), len(flexible)


@pytest.mark.parametrize("config, method, n, modes", [
    ("hub_beam", "fem", 6, 12), ("hub_beam", "assumed_modes", 4, 4),
    ("rotor_shaft_hub_beam", "fem", 8, None), ("hub_beam", "system_modes", 3, 3),
])
@pytest.mark.parametrize("zeta", [0.02, 0.3])
def test_modal_damping_ratio_equals_zeta(config, method, n, modes, zeta):
    """Bug: ``2 * zeta * w`` → ``zeta * w`` in Model.state_space (Ritz or system modes)."""
    model = flexsym.load(config, method, n)
    ratios, count = _damping_ratios(model, zeta)
    if modes is not None:
        assert count == modes
    assert count >= 3
    np.testing.assert_allclose(ratios, zeta, rtol=1e-6)


# -- (c) the FEM tip output y(L) = (R + L)θ + w(L) where R is not small ------------------------
def test_fem_tip_output_row_includes_hub_radius():
    """Bug: the FEM tip output drops R (y = Lθ + w) — invisible where R ≈ 0."""
    fem = flexsym.load("hub_beam", "fem", 6)
    values = fem.resolve_parameters()
    assert values["R"] > 5                       # Appendix A: R = 5.625 in, L = 36 in
    C = fem.ritz(fem.params())[3]
    tip = fem.outputs.index("tip")
    assert C[tip, 0] == pytest.approx(values["R"] + values["L"], rel=1e-12)
    assert C[fem.outputs.index("theta"), 0] == 1.0


def test_fem_tip_response_matches_exact_on_hub_beam():
    exact = flexsym.load("hub_beam", "exact")
    fem = flexsym.load("hub_beam", "fem", 30)
    w = np.array([2.0, 20.0, 120.0, 600.0])    # between the resonances (56, 227, 633 rad/s)
    h_exact = exact.frequency_response(w, "tip")
    h_fem = fem.frequency_response(w, "tip")
    np.testing.assert_allclose(h_fem.real, h_exact.real, rtol=2e-3)
    # at low frequency the rigid body dominates: y/u → (R + L)/(J_total s²)
    assert np.sign(h_exact.real[0]) == -1


# -- (d) an independent reference for the tip mass ---------------------------------------------
def clamped_tip_body_equation(lam, alpha, j):
    """Frequency equation of a clamped–free Euler–Bernoulli beam carrying a tip body of mass
    ratio α = M/(ρAL) and rotary inertia ratio j = J_t/(ρAL³) (the textbook equation, e.g.
    Laura, Pombo & Susemihl 1974; tip conditions EI w3 = -ω²M w, EI w2 = ω²J_t w1):

        1 + cos λ cosh λ + αλ (cos λ sinh λ − sin λ cosh λ)
          − jλ³ (cosh λ sin λ + sinh λ cos λ) + αjλ⁴ (1 − cos λ cosh λ) = 0
    """
    c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
    return (1 + c * ch + alpha * lam * (c * sh - s * ch) - j * lam ** 3 * (ch * s + sh * c)
            + alpha * j * lam ** 4 * (1 - c * ch))


def _first_roots(f, k, hi=15.0):
    g = np.linspace(0.05, hi, 6000)
    v = f(g)
    idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0]
    return np.array([brentq(f, g[i], g[i + 1], xtol=1e-14) for i in idx[:k]])


def test_reference_equation_limits():
    """α = j = 0 is the cantilever (1.8751, 4.6941, 7.8548)."""
    roots = _first_roots(lambda g: clamped_tip_body_equation(g, 0.0, 0.0), 3)
    np.testing.assert_allclose(roots, [1.87510407, 4.69409113, 7.85475744], atol=1e-7)


@pytest.mark.parametrize("alpha, j", [(0.5, 0.05), (2.0, 0.01), (0.2, 0.0)])
def test_tip_mass_exact_against_clamped_closed_form(alpha, j):
    """Bug: the tip body's kinetic energy without the frame motion, or without its rotary
    inertia — compared with a textbook equation, not with flexsym's own derivation."""
    model = flexsym.load("hub_beam", "exact", assumptions={"tip_mass": True})
    v = model.resolve_parameters()
    rhoAL = v["rho"] * np.pi * v["d"] ** 2 / 4 * v["L"]
    lam = model.eigenvalues(3, {"J": 1e8, "M_tip": alpha * rhoAL,    # J → ∞: the hub is a clamp
                                "J_tip": j * rhoAL * v["L"] ** 2})
    ref = _first_roots(lambda g: clamped_tip_body_equation(g, alpha, j), 3)
    np.testing.assert_allclose(lam, ref, rtol=1e-7)


def pinned_tip_body_equation(lam, alpha, j):
    """The same tip body on a pinned–free beam (y(0) = y''(0) = 0): a hub of no inertia and no
    radius, so the tip body turns with the *absolute* slope y' = θ + w'. With Y = A sin λξ +
    B sinh λξ the two tip conditions Y'' = λ⁴ j Y', Y''' = −λ⁴ α Y give this 2×2 determinant
    (α = j = 0: tan λ = tanh λ)."""
    s, c, sh, ch = np.sin(lam), np.cos(lam), np.sinh(lam), np.cosh(lam)
    return ((-s - j * lam ** 3 * c) * (ch + alpha * lam * sh)
            - (sh - j * lam ** 3 * ch) * (-c + alpha * lam * s))


@pytest.mark.parametrize("alpha, j", [(0.0, 0.0), (0.5, 0.05), (2.0, 0.01)])
def test_tip_mass_rides_the_frame_pinned_closed_form(alpha, j):
    """Bug: the tip body's angular velocity without the frame rotation (θ̇ + ẇ' → ẇ') — only
    visible when the hub turns, so: J → 0, R = 0 (a pinned root)."""
    model = flexsym.load("hub_beam", "exact", assumptions={"tip_mass": True})
    v = model.resolve_parameters()
    rhoAL = v["rho"] * np.pi * v["d"] ** 2 / 4 * v["L"]
    lam = model.eigenvalues(3, {"J": 1e-12, "R": 0.0, "M_tip": alpha * rhoAL,
                                "J_tip": j * rhoAL * v["L"] ** 2})
    ref = _first_roots(lambda g: pinned_tip_body_equation(g, alpha, j), 3)
    if alpha == j == 0.0:
        np.testing.assert_allclose(ref, [3.92660231, 7.06858275, 10.21017612], atol=1e-7)
    np.testing.assert_allclose(lam, ref, rtol=1e-7)
