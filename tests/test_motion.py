"""Large-motion Galerkin models (derive/motion.py, runtime/motion*.py): the constrained arm
(seed 003) and the spin-up beam (issue 10) — Lagrange's equations against their own energy,
the basis against the families' integrals, conservation, the constraint, static sag and the
rotating cantilever against independent values."""
import numpy as np
import pytest

from flexsym.derive import families
from flexsym.runtime.model import Model
from flexsym.runtime.motion import Motion
from flexsym.runtime.motion_linear import linearize, modes
from flexsym.runtime.motion_run import simulate, static_equilibrium

ARM = "constrained_arm"


@pytest.fixture(scope="module")
def arm():
    return Model(ARM, "galerkin", backend="casadi")


def _params(model, **over):
    return model.params(model.resolve_parameters(None, over))


def test_method_is_the_only_one(arm):
    assert list(arm.meta["methods"]) == ["galerkin"]
    assert "large-motion" in arm.meta["unavailable"]["exact"]
    assert Model(ARM).method == "galerkin"


@pytest.mark.parametrize("fam,opts", [("clamped_free", {}), ("clamped_hinged", {}),
                                      ("weighted", {"eta": 0.3}),
                                      ("axially_loaded", {"load": 1.0, "end": "hinged"})])
def test_basis_equals_the_families_integrals(arm, fam, opts):
    """The runtime's quadrature over the sampled shapes = derive.families.integrals."""
    choice = (fam, opts["eta"]) if fam == "weighted" else fam
    mo = Motion(arm, functions={"v": choice, "w": "clamped_free"})
    b = mo.basis(_params(arm))
    ref = families.integrals(fam, 4, **opts)
    keys = {"int": "int", "int_xi": "int_xi", "tip": "tip", "mass": "mass",
            "stiffness": "stiffness", "slope0": "slope0", "slope1": "slope1", "slope2": "slope2"}
    checked = 0
    for e, val in zip(arm.meta["motion"]["basis"], b):
        if e["direction"] != "v":
            continue
        table = ref[keys[e["key"]]]
        want = table[e["i"]] if e["j"] is None else table[e["i"], e["j"]]
        assert val == pytest.approx(want, rel=1e-10, abs=1e-10 * max(1.0, abs(want)))
        checked += 1
    assert checked > 40


def test_kinetic_energy_is_the_mass_matrix_form(arm):
    """T(q, q̇) printed from the energy = ½ q̇ᵀ M(q) q̇ from Lagrange's M; M symmetric > 0."""
    mo = Motion(arm)
    p = _params(arm)
    b = mo.basis(p)
    rng = np.random.default_rng(1)
    n = len(mo.names)
    for _ in range(3):
        q = rng.normal(size=n) * np.r_[1, 1, [1e-3] * (n - 2)]   # small deflection
        qd = rng.normal(size=n)
        M = np.asarray(mo.fn["motion_mass"](q, p, b)[0])
        T = float(mo.fn["motion_energy"](q, qd, p, b)[0])
        assert np.allclose(M, M.T, rtol=0, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0
        assert T == pytest.approx(0.5 * qd @ M @ qd, rel=1e-12)


def test_free_arm_conserves_energy(arm):
    """Unforced, undamped, no surface: E = T + V constant to the solver tolerance."""
    mo = Motion(arm, modes=2, constrained=False)     # 2 functions per direction: fast
    r = simulate(mo, np.linspace(0, 1.0, 21), _params(arm))
    assert np.ptp(r["q"][:, 1]) > 0.5            # it swings: large joint motion
    assert r["energy_drift"] < 1e-7


def test_contact_run_keeps_the_constraint(arm):
    """The paper's run on the plane: |g| at the solver tolerance, a positive contact force,
    the constraint does no work (E − work conserved)."""
    mo = Motion(arm, modes=2)
    p = _params(arm)
    man = arm.meta["maneuvers"]["paper"]
    segs = [(a, b_, {0: u}) for a, b_, u in man["segments"]]
    r = simulate(mo, np.linspace(0, 1.0, 21), p, segs)
    assert r["constraint_residual_max"] < 1e-8
    assert r["lam"].min() > 0
    assert r["energy_drift"] < 1e-6
    assert np.ptp(r["q"][:, 0]) > 0.05            # the base turned


def test_static_sag_against_the_closed_form(arm):
    """Horizontal arm held, no surface: tip sag under its weight and the tip mass,
    v(L) = −(ρAgL⁴/8EI + m g L³/3EI) (Euler–Bernoulli cantilever), clamped–free functions."""
    p = _params(arm, theta0=0.0)
    vals = arm.resolve_parameters(None, {"theta0": 0.0})
    mo = Motion(arm, functions={"v": "clamped_free"}, constrained=False)
    q, _lam, _ = static_equilibrium(mo, p)
    e = mo.expressions(p)
    import casadi as ca
    y = np.asarray(ca.Function("y", [e["q"], e["qd"]], [e["y"]])(q, 0 * q)).ravel()
    EI = vals["E"] * vals["I_z"]
    q_load, P = vals["rho"] * vals["A"] * vals["g"], vals["m_p"] * vals["g"]
    L = vals["L"]
    exact = -(q_load * L ** 4 / (8 * EI) + P * L ** 3 / (3 * EI))
    names = [o["name"] for o in arm.meta["motion"]["outputs"] if o["multiplier"] is None]
    assert y[names.index("tip_v")] == pytest.approx(exact, rel=2e-3)
    assert abs(y[names.index("tip_w")]) < 1e-12


def test_rotating_cantilever_frequencies(arm):
    """Base spinning steadily at Ω, elevation held horizontal, g = 0, no tip mass, R = 0:
    the flexible member's flapwise (v) frequencies against the published values at γ = 12
    (BRIEF § E: 13.1702, 37.6031) — 4 clamped–free functions converge to 0.3 %."""
    vals = arm.resolve_parameters(None, {"g": 0.0, "m_p": 0.0, "theta0": 0.0, "L1": 0.0})
    scale = np.sqrt(vals["E"] * vals["I_z"] / (vals["rho"] * vals["A"] * vals["L"] ** 4))
    mo = Motion(arm, functions={"v": "clamped_free", "w": "clamped_free"}, constrained=False,
                hold={"phi": 12 * scale, "theta": 0.0})
    M, C, K, _info = linearize(mo, arm.params(vals))
    w = modes(M, C, K)["omega"] / scale
    for ref in (13.1702, 37.6031):
        assert np.min(np.abs(w - ref)) / ref < 3e-3
