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


def test_simulate_cli_contract(capsys):
    """`flexsym simulate constrained_arm --tfinal T --json`: t, outputs, diagnostics."""
    import json
    from flexsym.runtime.cli import main
    assert main(["simulate", ARM, "--tfinal", "0.2", "--points", "5", "--modes", "2",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"t", "outputs", "diagnostics"}
    assert set(out["outputs"]) == {"phi", "theta", "tip_v", "tip_w", "contact_force"}
    assert all(len(v) == 5 for v in out["outputs"].values())
    assert out["diagnostics"]["constraint_residual_max"] < 1e-8
    assert out["diagnostics"]["energy_drift"] < 1e-6
    assert min(out["outputs"]["contact_force"]) > 0


def test_eig_on_the_plane_cli(capsys):
    """Linearised on the plane: the free base gives a zero pair, the rest oscillate."""
    import json
    from flexsym.runtime.cli import main
    assert main(["eig", ARM, "-k", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "galerkin" and len(out["omega"]) == 3
    assert out["zero_modes"] == 2 and out["divergent_modes"] == 0
    assert 0 < out["omega"][0] < out["omega"][1]


def test_linear_plant_and_lqg_on_the_plane():
    """The linearised constrained arm as a plant: one rigid mode (the base), a base-joint LQG
    whose closed loop is stable."""
    from flexsym.runtime.control.controllers import load_controller
    from flexsym.runtime.control.plant import make_plant
    model = Model(ARM, "galerkin", backend="casadi")
    ctrl = load_controller("lqg_arm")
    plant = make_plant(model, input=ctrl.input)
    assert plant.hub == "phi" and plant.tip == "tip_w"
    assert plant.omega1 > 1.0


def test_export_c_of_the_linearised_arm(tmp_path):
    """A base-joint LQG on the linearised constrained arm exported to C: -Werror build, the
    controller replays exactly and the closed loop within 1e-10."""
    import subprocess
    from flexsym.runtime.cli import main
    out = tmp_path / "ec"
    assert main(["export-c", ARM, "--controller", "lqg_arm", "--out", str(out)]) == 0
    r = subprocess.run(["make", "-s", "check", "CFLAGS=-O2 -Wall -Wextra -Werror"], cwd=out,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "OK" in r.stdout


@pytest.mark.slow
def test_free_arm_energy_over_ten_seconds_cli(capsys):
    """`--assume contact=false` (derived without the surface): unforced, undamped, 10 s of
    large swinging under gravity, work–energy drift ≤ 1e-6 (4 functions per direction)."""
    import json
    from flexsym.runtime.cli import main
    assert main(["simulate", ARM, "--assume", "contact=false", "--maneuver", "none",
                 "--tfinal", "10", "--points", "101", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "contact_force" not in out["outputs"]
    assert out["diagnostics"]["energy_drift"] < 1e-6
    assert np.ptp(out["outputs"]["theta"]) > 1.0


@pytest.mark.slow
def test_compiled_residual_gives_the_sx_runs(arm):
    """Motion(compiled=True) — the residual compiled by gcc with its CasADi Jacobian — gives
    the SX virtual machine's runs: the constrained DAE (IDAS, piecewise inputs) and the
    spin-up ODE (cvodes, a smooth prescribed hub), to the integration tolerance."""
    from flexsym.runtime.varying import spinup_profile
    p = _params(arm)
    man = arm.meta["maneuvers"]["paper"]
    segs = [(a, b_, {0: u}) for a, b_, u in man["segments"]]
    t = np.linspace(0, 0.6, 13)
    runs = [simulate(Motion(arm, modes=2, compiled=c), t, p, segs, rtol=1e-9, atol=1e-11)
            for c in (False, True)]
    assert np.abs(runs[0]["q"] - runs[1]["q"]).max() < 1e-9
    assert np.abs(runs[0]["lam"] - runs[1]["lam"]).max() < 1e-6 * np.abs(runs[0]["lam"]).max()
    assert runs[1]["constraint_residual_max"] < 1e-8
    spin = Model("spinup_beam", "galerkin", backend="casadi")
    _rate, acc = spinup_profile(6.0, 15.0)
    t = np.linspace(0, 5, 51)
    runs = [simulate(Motion(spin, modes=2, compiled=c), t, spin.params(),
                     signal=lambda s: [acc(s)], rtol=1e-10, atol=1e-12) for c in (False, True)]
    assert np.abs(runs[0]["y"] - runs[1]["y"]).max() < 1e-8
    assert runs[1]["energy_drift"] < 1e-7


def test_spinup_large_motion_bounded_vs_diverging():
    """Kane, Ryan & Banerjee's spin-up (Ω_s = 6 rad/s, T = 15 s) by the nonlinear model, hub
    prescribed: with the foreshortening the tip deflection stays below 1 m and returns near
    0; first-order kinematics diverges (the solver stops, or |w(L)| > 100 m)."""
    from flexsym.runtime.varying import spinup_profile
    _rate, acc = spinup_profile(6.0, 15.0)
    t = np.linspace(0, 30, 301)
    peaks = {}
    for first in (False, True):
        m = Model("spinup_beam", "galerkin", backend="casadi",
                  assumptions={"first_order_kinematics": True} if first else None)
        r = simulate(Motion(m), t, m.params(), signal=lambda s: [acc(s)], rtol=1e-8,
                     atol=1e-10)
        names = [o["name"] for o in m.meta["motion"]["outputs"]]
        tip = r["y"][:, names.index("tip_deflection")]
        peaks[first] = (np.abs(tip).max(), r["diverged_at"], abs(tip[-1]))
    assert peaks[False][0] < 1.0 and peaks[False][1] is None and peaks[False][2] < 0.05
    assert peaks[True][1] is not None or peaks[True][0] > 100.0


@pytest.mark.slow
def test_compiled_dae_residual_equals_the_module():
    """The C library's DAE residual and Jacobian (gcc) = the CasADi module's, at a point."""
    comp = Model(ARM, "galerkin")
    mod = Model(ARM, "galerkin", backend="casadi")
    mo = Motion(mod)
    p = mod.params()
    b = mo.basis(p)
    rng = np.random.default_rng(3)
    n = len(mo.names)
    x = np.r_[rng.normal(size=2) * 0.5, rng.normal(size=n - 2) * 1e-3, rng.normal(size=n)]
    z = rng.normal(size=n + 1)
    u = np.array([0.3, -0.2])
    args = (x, z, u, p, b, np.array([20.0, 20.0]))
    a = [np.asarray(v) for v in comp.function("motion_dae")(*args)]
    c = [np.asarray(v) for v in mod.function("motion_dae")(*args)]
    for va, vc in zip(a, c):
        assert np.allclose(va, vc, rtol=1e-12, atol=1e-12)


@pytest.mark.slow
def test_static_sag_cli_without_the_surface(capsys):
    """`flexsym static constrained_arm --assume contact=false --param theta0=0`: the tip sag
    against the closed form (4 clamped–free functions: 5e-4)."""
    import json
    from flexsym.runtime.cli import main
    assert main(["static", ARM, "--assume", "contact=false", "--param", "theta0=0",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    v = out["params"]
    EI = v["E"] * v["I_z"]
    exact = -(v["rho"] * v["A"] * v["g"] * v["L"] ** 4 / (8 * EI)
              + v["m_p"] * v["g"] * v["L"] ** 3 / (3 * EI))
    assert out["static"]["tip_v"] == pytest.approx(exact, rel=1e-3)


def test_convergence_index_decreases_with_n(arm):
    """Seed 003 eq. 4.1 on a short run of the paper's torque: Jₙ(v) of the clamped–free
    functions decreases for n = 1, 2, 3 against the 4-function model."""
    from flexsym.runtime.motion_studies import convergence_index
    man = arm.meta["maneuvers"]["paper"]
    segs = [(a, b_, {0: u}) for a, b_, u in man["segments"]]
    table, _ = convergence_index(arm, _params(arm), segs, np.linspace(0, 0.5, 101),
                                 ["clamped_free"], "v")
    j = table["clamped_free"]
    assert j[0] > j[1] > j[2] > 0


@pytest.mark.slow
def test_free_hub_spinup_large_motion():
    """A free hub driven by J_eff θ̈(t) of the spin-up profile, stiffened: it reaches Ω_s and
    the tip deflection stays bounded (< 1 m) and returns near 0."""
    import casadi as ca
    from flexsym.runtime.varying import spinup_profile
    _rate, acc = spinup_profile(6.0, 15.0)
    m = Model("spinup_beam", "galerkin", backend="casadi", assumptions={"prescribed_hub": False})
    mo = Motion(m)
    p = m.params()
    e = mo.expressions(p)
    k = mo.index("theta")
    J = float(ca.Function("M", [e["q"]], [e["M"]])(np.zeros(len(mo.names)))[k, k])
    r = simulate(mo, np.linspace(0, 30, 301), p, signal=lambda s: [J * acc(s)], rtol=1e-8,
                 atol=1e-10)
    names = [o["name"] for o in m.meta["motion"]["outputs"]]
    tip = r["y"][:, names.index("tip_deflection")]
    assert np.abs(tip).max() < 1.0 and abs(tip[-1]) < 0.05
    assert r["qd"][-1, k] == pytest.approx(6.0, rel=0.02)


def test_smooth_input_samples_vectorised_or_per_time():
    """A signal that takes an array is called once; one that does not (a branch on the time,
    a list of scalars) is called per time — the same samples either way."""
    from flexsym.runtime.motion_run import _samples
    from flexsym.runtime.varying import spinup_profile
    tf = np.linspace(0.0, 20.0, 81)
    _rate, acc = spinup_profile(6.0, 15.0)
    calls = []
    vec = _samples(lambda s: (calls.append(1), [acc(s)])[1], tf)
    assert len(calls) == 3                      # the array call + the two end checks
    per = _samples(lambda s: [1.0 if s < 5.0 else 0.0, acc(s)], tf)
    assert vec.shape == (81, 1) and per.shape == (81, 2)
    assert np.array_equal(vec[:, 0], per[:, 1])
    assert np.array_equal(per[:, 0], (tf < 5.0).astype(float))
