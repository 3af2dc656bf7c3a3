"""Statics under the weight (issue 10, gravity's transverse part): K q = F with F = −∂V₁/∂q of
the derived dead-load potential, against the cantilever's closed form and a shooting solution
of the beam-column EI w'''' − (N w')' = q under its own axial weight."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import flexsym
from flexsym.runtime.assembly import numbering
from flexsym.runtime.static import static_response, static_state

FLEXSYM = str(Path(sys.executable).parent / "flexsym")
SAG = {"gravity": True, "centrifugal_stiffening": False, "tip_mass": True}


@pytest.fixture(scope="module")
def models():
    return {n: flexsym.load("spinup_beam", "fem", n, assumptions=SAG) for n in (4, 60)} | {
        ("am", n): flexsym.load("spinup_beam", "assumed_modes", n, assumptions=SAG)
        for n in (3, 6, 12)}


def closed_form(P, x, tip_mass):
    """w(x) = q x²(6L² − 4Lx + x²)/(24EI) + P_t x²(3L − x)/(6EI), q = ρA gₙ, P_t = M gₙ."""
    EI, L = P["E"] * P["I"], P["L"]
    q, Pt = P["rho"] * P["A"] * P["g_n"], tip_mass * P["g_n"]
    return q * x ** 2 * (6 * L ** 2 - 4 * L * x + x ** 2) / (24 * EI) \
        + Pt * x ** 2 * (3 * L - x) / (6 * EI)


@pytest.mark.parametrize("tip_mass", [0.0, 2.0])
def test_fem_sag_is_the_closed_form_at_every_node(models, tip_mass):
    """Hermite elements with consistent loads: nodal w(x) exact (to rounding) for any mesh."""
    for n in (4, 60):
        m = models[n]
        p = m.params({"M_tip": tip_mass})
        P = dict(zip(m.parameter_names, p))
        q = static_state(m, p)
        index, _ = numbering(m.meta["fem"], n)
        x = np.linspace(0.0, P["L"], n + 1)
        w = np.array([0.0 if index["w", i, 0] is None else q[index["w", i, 0]]
                      for i in range(n + 1)])
        ref = closed_form(P, x, tip_mass)
        assert np.abs(w - ref).max() < 1e-8 * np.abs(ref).max()
        tip = static_response(m, p)["tip_deflection"]
        assert tip == pytest.approx(closed_form(P, P["L"], tip_mass), rel=1e-8)
        assert tip < 0                                # g_n < 0: the weight pulls along −w


def test_assumed_modes_converge_to_the_closed_form(models):
    """Cantilever modes: the tip error falls at least like n⁻³ (measured ≈ n⁻⁴) and 12 modes
    are within 1e-6 (uniform load) of qL⁴/(8EI)."""
    m = models["am", 12]
    p = m.params()
    ref = closed_form(dict(zip(m.parameter_names, p)), 10.0, 0.0)
    ns = (3, 6, 12)
    err = np.array([abs(static_response(models["am", n], p)["tip_deflection"] / ref - 1)
                    for n in ns])
    assert err[-1] < 1e-6
    rate = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    assert rate > 3.0, (err, rate)


def test_load_vector_is_derived_from_the_weight_potential():
    """F = −∂V₁/∂q with V₁ = −∫ρA gₙ y dx − M gₙ y(L): on a single Hermite element spanning
    the beam (y = (R + x)θ + w) the generated vector is ∫ρA gₙ (∂y/∂dof) dx + M gₙ ∂y(L)/∂dof."""
    from flexsym.derive.components import build_system
    from flexsym.derive.config import load_config
    from flexsym.derive.discretize import finite_elements, h, x_e
    system = build_system(load_config("spinup_beam", SAG))
    loads = {}
    finite_elements(system, loads)
    S = system.symbols
    q, L, R = S["rho"] * S["A"] * S["g_n"], S["L"], S["R"]
    z = sp.Symbol("z")
    N = [1 - 3 * z ** 2 + 2 * z ** 3, L * (z - 2 * z ** 2 + z ** 3), 3 * z ** 2 - 2 * z ** 3,
         L * (-z ** 2 + z ** 3)]
    expected = [sp.integrate(q * (R + L * z) * L, (z, 0, 1))] + \
        [sp.integrate(q * Ni * L, (z, 0, 1)) for Ni in N]
    got = loads["w"].subs({x_e: 0, h: L})
    assert all(sp.simplify(g - e) == 0 for g, e in zip(got, expected))


def _shooting(P):
    """EI w'''' − (N w')' = q, N = ρA g (L − x), clamped root, free tip (solve_bvp)."""
    from scipy.integrate import solve_bvp
    EI, rhoA, L = P["E"] * P["I"], P["rho"] * P["A"], P["L"]
    q, g = rhoA * P["g_n"], P["g"]

    def rhs(x, y):
        N, dN = rhoA * g * (L - x), -rhoA * g
        return np.vstack([y[1], y[2], y[3], (q + dN * y[1] + N * y[2]) / EI])

    def bc(a, b):
        return np.array([a[0], a[1], b[2], b[3]])
    x = np.linspace(0, L, 201)
    sol = solve_bvp(rhs, bc, x, np.zeros((4, x.size)), tol=1e-10, max_nodes=100000)
    assert sol.success
    return float(sol.sol(L)[0])


def test_inclined_beam_axial_weight_reduces_the_sag(models):
    """Beam inclined 30° below the horizontal, hanging outwards (g = 9.81 sin 30° along the axis:
    tension, gₙ = −9.81 cos 30°): the geometric stiffness of the axial weight makes the sag
    smaller than the un-tensioned closed form; FEM 60 and 12 modes against solve_bvp."""
    over = {"g": 9.81 * 0.5, "g_n": -9.81 * np.cos(np.pi / 6)}
    fem, am = models[60], models["am", 12]
    p = fem.params(over)
    P = dict(zip(fem.parameter_names, p))
    ref = _shooting(P)
    tip = static_response(fem, p)["tip_deflection"]
    assert tip == pytest.approx(ref, rel=1e-7)
    assert static_response(am, p)["tip_deflection"] == pytest.approx(ref, rel=1e-4)
    assert 0.9 < ref / closed_form(P, P["L"], 0.0) < 0.97        # measured 0.9487


ASSUME_SAG = [a for k, v in SAG.items() for a in ("--assume", f"{k}={str(v).lower()}")]


def _one_line_error(extra):
    run = subprocess.run([FLEXSYM, "static", "spinup_beam", *extra], capture_output=True,
                         text=True)
    errors = [ln for ln in run.stderr.splitlines() if not ln.startswith("[flexsym]")]
    assert run.returncode == 2 and len(errors) == 1, run.stderr   # (progress lines aside)


def test_cli_static_json_and_errors(models):
    """The CLI on the variant the fixture generated (shared through the cache): JSON with
    units; no dead load, and a method that does not apply, as one-line errors."""
    run = subprocess.run([FLEXSYM, "static", "spinup_beam", *ASSUME_SAG, "--param", "g_n=-1",
                          "--json"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["method"] == "fem" and out["units"]["tip_deflection"] == "m"
    assert out["static"]["tip_deflection"] == pytest.approx(-1.2 * 1e4 / (8 * 14000), rel=1e-8)
    for extra in ([], [*ASSUME_SAG, "--method", "exact"]):
        _one_line_error(extra)


@pytest.mark.slow
def test_cli_static_free_rigid_coordinate_is_an_error():
    """A load on the free hub has no static equilibrium: a one-line error naming the remedy
    (slow: the variant is generated for this case alone)."""
    _one_line_error([*ASSUME_SAG, "--assume", "prescribed_hub=false"])
