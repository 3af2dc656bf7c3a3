"""Controllers: presets, TOML, discretization, closed loop, saturation, LQG, tuning, CLI."""
import json
import math

import casadi as ca
import control
import numpy as np
import pytest
import scipy.signal

import flexsym
from flexsym.runtime.errors import ConfigError
from flexsym.runtime import control as C
from flexsym.runtime.control import constraints as K
from flexsym.runtime.control import tuning as T
from flexsym.runtime.cli import main


@pytest.fixture(scope="module")
def plant():
    return C.make_plant(flexsym.load("hub_beam", "assumed_modes", 4), zeta=0.01)


def test_plant_data(plant):
    assert plant.nx == 10 and plant.hub == "theta" and plant.tip == "tip"
    np.testing.assert_allclose(plant.y_ref, [1.0, 5.625 + 36.0], rtol=1e-12)
    assert abs(plant.omega1 / (2 * np.pi) - 8.94) < 0.05         # first flexible mode ≈ 8.9 Hz
    # rigid inertia: hub + beam about the axis (J + ρA ∫(R + x)² dx)
    rhoA = 0.000725 * np.pi * 0.25 ** 2 / 4
    J = 0.416 + rhoA * ((5.625 + 36) ** 3 - 5.625 ** 3) / 3
    assert abs(plant.inertia / J - 1) < 1e-3


@pytest.mark.parametrize("name", sorted(C.PRESETS))
@pytest.mark.parametrize("domain", ["discrete", "continuous"])
def test_presets_stable(plant, name, domain):
    d = C.design(name, plant, {"time_domain": domain})
    real = d.realize()
    cl = C.closed_loop(plant, real)
    assert cl.stable, np.max(np.abs(cl.poles))
    assert cl.A.shape == (plant.nx + real.nx,) * 2
    # rest-to-rest: converges to the commanded hub angle and the rigid tip position
    _t, r = C.slew(0.5, 0.5, 4.0, real.ts)
    tr = C.simulate_discrete(plant, real, r)
    assert abs(tr.output("theta")[-1] - 0.5) < 5e-3
    assert abs(tr.output("tip")[-1] - 0.5 * plant.y_ref[1]) < 0.2
    assert min(C.flexible_damping(plant, cl, 1)) > 0.01          # at least the open loop's


@pytest.mark.parametrize("name", ["pd", "pid", "pd_tip", "lqg"])
def test_continuous_design_analog_loop(plant, name):
    """Analog loop poles of a continuous design ≈ the sampled (Tustin, 1 kHz) loop's, as s."""
    d = C.design(name, plant, {"time_domain": "continuous"})
    _A, poles = C.closed_loop_continuous(plant, d)
    assert poles.real.max() < 0
    sampled = C.closed_loop(plant, d.realize()).s_poles
    for p in poles[np.abs(poles) < 150]:   # well below Nyquist (3142 rad/s); Tustin warps the
        # fast real pole of pd_tip (derivative filter at 560 rad/s in the loop) by ~17 %
        assert np.min(np.abs(sampled - p)) < 0.2 * abs(p)
    with pytest.raises(ConfigError, match="discrete-time"):
        C.design(name, plant).analog()


def test_pid_integral_rejects_disturbance(plant):
    """With a constant torque disturbance only the integrator removes the hub-angle offset."""
    for name, expect_zero in (("pd", False), ("pid", True)):
        real = C.design(name, plant).realize()
        Ad, Bd = plant.discrete(real.ts)
        x, xc = np.zeros(plant.nx), real.init()
        for _ in range(20000):
            u, _v, xc = real.step_fast(xc, np.r_[0.0, plant.C[0] @ x])
            x = Ad @ x + Bd[:, 0] * (u + 1.0)
        assert (abs(plant.C[0] @ x) < 1e-4) == expect_zero


def test_saturation_and_antiwindup(plant):
    ctrl = C.load_controller("pid", {"u_max": 3.0})
    _t, r = C.slew(0.5, 0.5, 3.0, ctrl.sample_time, "step")
    runs = {}
    for aw in ("none", "clamping", "back_calculation"):
        real = C.Design(C.load_controller({"kind": "pid", "u_max": 3.0, "anti_windup": aw,
                                           "options": {"tt": 0.05}}), plant).realize()
        tr = C.simulate(plant, real, r)            # cvodes plant, held torque
        assert np.max(np.abs(tr.u)) <= 3.0 + 1e-12
        assert np.mean(tr.u != tr.v) > 0.05          # the limit is active
        runs[aw] = tr
    overshoot = {k: tr.output("theta").max() - 0.5 for k, tr in runs.items()}
    assert overshoot["clamping"] < 0.5 * overshoot["none"]
    assert overshoot["back_calculation"] < 0.5 * overshoot["none"]
    # the integrator state winds up without anti-windup
    assert abs(runs["none"].v).max() > abs(runs["clamping"].v).max()
    del ctrl


def test_cvodes_matches_zoh(plant):
    real = C.design("lqg", plant).realize()
    _t, r = C.slew(0.5, 0.3, 0.6, real.ts)
    a = C.simulate(plant, real, r, saturate=False)
    b = C.simulate_discrete(plant, real, r, saturate=False)
    np.testing.assert_allclose(a.y, b.y, atol=1e-6 * np.abs(b.y).max())
    c = C.simulate_discrete(plant, real, r, saturate=False, exact_order=True)
    np.testing.assert_allclose(c.u, b.u, rtol=1e-9, atol=1e-9)


def test_lqg_matches_python_control(plant):
    d = C.design("lqg", plant)
    real = d.realize()
    ts = real.ts
    sysd = control.c2d(control.ss(plant.A, plant.B, plant.C, 0), ts, "zoh")
    Ad, Bd = np.asarray(sysd.A), np.asarray(sysd.B)
    Q, R, RN = C._weights_lqg({**d.options, **d.gains}, plant, ["theta", "tip"], plant.A)
    K, _, _ = control.dlqr(Ad, Bd, Q, R)
    L, _, _ = control.dlqe(Ad, np.eye(10), plant.C, C._process_noise(Bd, d.options), RN)
    np.testing.assert_allclose(-real.Cc, np.asarray(K).ravel(), rtol=1e-8, atol=1e-8 * abs(K).max())
    np.testing.assert_allclose(real.Ac, Ad - L @ plant.C - Bd @ K, atol=1e-8)
    np.testing.assert_allclose(real.Bc[:, 1:], L, atol=1e-10)
    np.testing.assert_allclose(real.Baw, Bd[:, 0], atol=1e-14)
    # separation principle: closed-loop poles = eig(A - BK) ∪ eig(A - LC)
    expect = np.r_[np.linalg.eigvals(Ad - Bd @ K), np.linalg.eigvals(Ad - L @ plant.C)]
    got = C.closed_loop(plant, real).poles
    for z in expect:
        assert np.min(np.abs(got - z)) < 1e-6


def test_kleinman_tracks_riccati(plant):
    """The differentiable LQR (Newton–Kleinman from the nominal K) equals dlqr at new weights."""
    d = C.design("lqg", plant)
    w = {**d.gains, "q_theta": 30 * d.gains["q_theta"], "r": 0.1 * d.gains["r"]}
    real = d.realize(w)                      # numeric: dlqr at the new weights
    Cc_sym = np.asarray(d.function(np.array([w[k] for k in d.gain_names]))[2]).ravel()
    Q, R, _ = C._weights_lqg({**d.options, **w}, plant, d.outputs, plant.A)
    K, _, _ = control.dlqr(*plant.discrete(real.ts), Q, R)
    for got in (-real.Cc, -Cc_sym):
        np.testing.assert_allclose(got, np.asarray(K).ravel(), rtol=1e-7,
                                   atol=1e-9 * abs(K).max())


def test_lqr_fallback_when_riccati_solver_fails(plant, monkeypatch):
    """scipy's DARE (QZ reordering) gives up on some weightings: Newton–Kleinman from the
    default weights must then reach the same gain."""
    w = {"q_theta": 806.7, "q_tip": 1.57, "q_rate": 0.04, "r": 0.5}
    ref = C.design({"kind": "lqg", "gains": w}, plant).K0
    real_dlqr = control.dlqr
    default_r = C.defaults(C.load_controller("lqg"), plant)[0]["r"]

    def flaky(A, B, Q, R):
        if abs(R[0, 0] - default_r) > 1e-12 * default_r:
            raise ValueError("Reordering of (A, B) failed")
        return real_dlqr(A, B, Q, R)
    monkeypatch.setattr(control, "dlqr", flaky)
    got = C.design({"kind": "lqg", "gains": w}, plant).K0
    np.testing.assert_allclose(got, ref, rtol=1e-7, atol=1e-9 * abs(ref).max())


def test_tustin_matches_scipy(plant):
    d = C.Design(C.load_controller({"kind": "pid", "time_domain": "continuous",
                                    "anti_windup": "back_calculation",
                                    "gains": {"kp": 30.0, "ki": 5.0, "kd": 10.0},
                                    "options": {"tf": 0.002, "tt": 0.5}}), plant)
    real = d.realize()
    tf, tt = 0.002, 0.5
    # continuous: states (derivative filter, integrator), inputs (r, θ, u - v)
    A = np.array([[-1 / tf, 0], [0, 0]])
    B = np.array([[0, 1 / tf, 0], [5.0, -5.0, 1 / tt]])
    Cm = np.array([[10.0 / tf, 1.0]])
    D = np.array([[30.0, -30.0 - 10.0 / tf, 0]])
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, Cm, D), real.ts, method="bilinear")
    np.testing.assert_allclose(real.Ac, Ad, rtol=1e-12)
    np.testing.assert_allclose(real.Bc, Bd[:, :2], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(real.Baw, Bd[:, 2], rtol=1e-12)
    np.testing.assert_allclose(real.Cc, Cd.ravel(), rtol=1e-12)
    np.testing.assert_allclose(real.Dc, Dd.ravel()[:2], rtol=1e-12)


def test_discrete_pd_difference_equation(plant):
    """D_k = a D_{k-1} - b (y_k - y_{k-1}), u = kp (r - y) + D."""
    real = C.Design(C.load_controller({"kind": "pd", "gains": {"kp": 3.0, "kd": 2.0},
                                       "options": {"tf": 0.004}}), plant).realize()
    a, b = 0.004 / 0.005, 2.0 / 0.005
    rng = np.random.default_rng(0)
    xc, D, yp = real.init(), 0.0, 0.0
    for _ in range(50):
        r, y = rng.normal(size=2)
        u, _, xc = real.step(xc, [r, y])
        D = a * D - b * (y - yp)
        yp = y
        assert abs(u - (3.0 * (r - y) + D)) < 1e-9 * (1 + abs(u))


def test_margins_match_python_control(plant):
    real = C.design("pd", plant).realize()
    m = C.margins(plant, real)
    Ad, Bd = plant.discrete(real.ts)
    P = control.ss(Ad, Bd, plant.C[:1], 0, real.ts)
    K = control.ss(real.Ac, real.Bc[:, 1:], real.Cc[None, :], real.Dc[None, 1:], real.ts)
    w = m["w_gain_crossover"]
    Lw = -(control.series(P, K))(np.exp(1j * w * real.ts))
    assert abs(abs(Lw) - 1) < 1e-3
    assert abs(180 + np.degrees(np.angle(Lw)) - m["phase_margin_deg"]) < 0.5
    assert 30 < m["phase_margin_deg"] < 90


def test_gelfand_bound(plant):
    real = C.design("pd_tip", plant).realize()
    A = C.closed_loop(plant, real).A
    rho = np.max(np.abs(np.linalg.eigvals(A)))
    bound = math.exp(float(K.log_spectral_bound(ca.DM(A))))
    assert rho <= bound < rho + 1e-2 * (1 - rho)


def _independent_return_difference(P, real, omega):
    """|1 + L| from python-control's own state-space evaluation (not the tuner's code)."""
    Ad, Bd = P.discrete(real.ts)
    Cy = P.output_rows(real.inputs[1:])
    Pz = control.ss(Ad, Bd, Cy, 0, real.ts)
    Kz = control.ss(real.Ac, real.Bc[:, 1:], real.Cc[None, :], real.Dc[None, 1:], real.ts)
    L = -control.series(Pz, Kz)
    z = np.exp(1j * omega * real.ts)
    return np.abs(1 + np.array([complex(np.squeeze(L(zi))) for zi in z]))


def _dense_omega(P, ts, n=6000):
    """log grid plus ±5 half-power widths around every plant mode below Nyquist."""
    wn = np.pi / ts
    w = [np.logspace(np.log10(P.omega1 / 1000), np.log10(wn * (1 - 1e-7)), n)]
    ev = np.linalg.eigvals(P.A)
    for e in ev[(ev.imag > 0) & (np.abs(ev) < wn)]:
        w.append(abs(e) + np.linspace(-5, 5, 401) * max(-e.real, 1e-3))
    return np.unique(np.concatenate(w))


def _check_shippable(P, real, req):
    """Independent checks of a tuned loop: dense |1 + L| (python-control), damping of every
    closed-loop pole below the stated bandwidth, decay rate (numpy eigenvalues)."""
    w = _dense_omega(P, real.ts, 3000)
    rd = _independent_return_difference(P, real, w)
    assert rd.min() >= req.min_margin, (rd.min(), w[np.argmin(rd)])
    Ad, Bd = P.discrete(real.ts)
    ev = np.linalg.eigvals(C.closed_loop(P, real).A)
    s = np.log(ev[np.abs(ev) > 0].astype(complex)) / real.ts
    band = s[np.abs(s) < req.band(P)]
    assert np.all(-band.real / np.abs(band) >= req.min_damping - 1e-9)
    assert np.max(np.abs(ev)) <= math.exp(-req.min_decay * real.ts)


def test_return_difference_constraint_matches_python_control(plant):
    """The CasADi constraint log|1 + L|² at the grid = python-control's loop, any gains."""
    d = C.design("pd_tip_slew", plant, {"sample_time": 0.002})
    prob = T.TuneProblem(d, [plant], {"ise_tip": 1.0}, T.Slew(0.5, 0.1, 0.1))
    z = prob.z0 + np.array([0.3, -0.2, 0.1, 0.2])
    gv = np.asarray(prob.G(z)).ravel()
    i = sum(n for kind, n in prob.kinds[:[k for k, _ in prob.kinds].index("margin")])
    w = prob.grids[0]
    got = np.sqrt(np.exp(gv[i:i + len(w)]))
    ref = _independent_return_difference(plant, d.realize(prob.gains_of(z)), w)
    np.testing.assert_allclose(got, ref, rtol=1e-6)   # z → 1: the double integrator rounds


def test_damping_callback_gradient(plant):
    d = C.design("pd_slew", plant, {"sample_time": 0.002})
    prob = T.TuneProblem(d, [plant], {"ise_tip": 1.0}, T.Slew(0.5, 0.1, 0.1))
    n = T.DAMPING_ROWS
    z = prob.z0 + np.array([0.1, -0.2])
    g = ca.Function("g", [prob.z], [prob.g_expr[-n:]])
    Jg = ca.Function("Jg", [prob.z], [ca.jacobian(prob.g_expr[-n:], prob.z)])
    h = 1e-5     # eigenvalue rounding / h dominates below
    fd = np.column_stack([(np.asarray(g(z + h * e)) - np.asarray(g(z - h * e))).ravel() / (2 * h)
                          for e in np.eye(2)])
    np.testing.assert_allclose(np.asarray(Jg(z)), fd, rtol=1e-4, atol=1e-7)
    # the smallest row is the least damped pole below the bandwidth
    cl = C.closed_loop(plant, d.realize(prob.gains_of(z)))
    s = cl.s_poles[np.isfinite(cl.s_poles)]
    band = s[np.abs(s) < prob.req.band(plant)]
    assert float(np.asarray(g(z)).ravel()[0]) == pytest.approx(np.min(-band.real / np.abs(band)),
                                                        rel=1e-10)


def test_objective_gradient_exact(plant):
    d = C.design("lqg_slew", plant, {"sample_time": 0.002})
    prob = T.TuneProblem(d, [plant], T.parse_objective("ise_tip+1e-3*effort+settling"),
                         T.Slew(0.5, 0.2, 0.4))
    grad = ca.Function("grad", [prob.z], [ca.gradient(prob.J(prob.z), prob.z)])
    z = prob.z0 + 0.05
    h = 1e-3     # the Kronecker-form Lyapunov solves round at ~1e-11: central FD noise ∝ 1/h
    fd = [(prob.objective(z + h * e) - prob.objective(z - h * e)) / (2 * h) for e in np.eye(len(z))]
    np.testing.assert_allclose(np.asarray(grad(z)).ravel(), fd, rtol=1e-5)


@pytest.fixture(scope="module")
def plant2():
    return C.make_plant(flexsym.load("hub_beam", "assumed_modes", 2), zeta=0.01)


def test_tuning_meets_requirements(plant2):
    """The issue's case (pd_tip_slew on ise_tip): converges, margins/damping/decay hold on an
    independent dense check, the objective is the recursion at the tuned gains."""
    plant = plant2
    d = C.design("pd_tip_slew", plant, {"sample_time": 0.002})
    req = C.Requirements()
    res = T.tune(d, [plant], "ise_tip", T.Slew(0.5, 0.3, 0.6), req)
    assert res.success and res.status in T.SUCCESS, res.status
    assert res.start_met_requirements and max(res.violation_initial.values()) == 0.0
    assert res.objective_final < 0.5 * res.objective_initial
    _check_shippable(plant, res.realization, req)
    assert res.checks[0]["u_peak"] <= 20.0 * (1 + 1e-6)
    assert set(res.on_bounds) <= set(res.gains)
    tr = C.simulate_discrete(plant, res.realization, res.problem.r, saturate=False)
    e = tr.output("tip")[:-1] - plant.y_ref[1] * res.problem.r[:-1]
    assert abs(0.002 * np.sum(e ** 2) - res.objective_final) < 1e-9 * res.objective_final


def test_tiny_margin_is_flagged(plant):
    """A stable loop with too little margin (PD with a slow derivative filter) is flagged by
    the requirements check, and python-control confirms the dip it names."""
    ctrl = C.load_controller({"kind": "pd", "gains": {"kp": 30.0, "kd": 2.5},
                              "options": {"tf": 0.02}})
    real = C.Design(ctrl, plant).realize()
    a = C.assess(plant, real, C.Requirements())
    assert C.closed_loop(plant, real).stable
    assert not a["ok"] and "margin" in a["violations"]
    w = a["w_min_return_difference"] * np.linspace(0.9, 1.1, 201)
    assert _independent_return_difference(plant, real, w).min() < 0.5


@pytest.mark.slow
def test_robust_tuning_two_plants(plant):
    m = flexsym.load("hub_beam", "assumed_modes", 2)
    p2 = C.make_plant(m, zeta=0.01)
    heavy = C.make_plant(m, {"J": 0.416 * 1.5}, zeta=0.01)
    d = C.design("pd_slew", p2, {"sample_time": 0.002})
    res = T.tune(d, [p2, heavy], "ise_tip", T.Slew(0.5, 0.3, 0.3))
    assert res.success and all(c["ok"] for c in res.checks)
    assert all(c["u_peak"] <= 20.0 * (1 + 1e-6) for c in res.checks)
    assert res.objective_final < res.objective_initial


@pytest.mark.parametrize("data, msg", [
    ({"kind": "pdq"}, "kind must be one of"),
    ({"kind": "pd", "gainz": {}}, "unknown key 'gainz'"),
    ({"kind": "pd", "gains": {"ki": 1.0}}, "unknown gain 'ki'"),
    ({"kind": "pd", "sample_time": -1}, "sample_time must be > 0"),
    ({"kind": "pd", "anti_windup": "clamping"}, "anti_windup applies to pid"),
    ({"kind": "pid", "gains": {"kp": "1"}}, "must be a number"),
    ({"kind": "pd", "name": "my ctrl"}, "bad identifier"),
    ({"kind": "pid", "tune": ["kt"]}, "cannot tune 'kt'"),
])
def test_controller_validation(data, msg):
    with pytest.raises(ConfigError, match=msg):
        C.load_controller(data)


def test_controller_files_load(plant):
    for name in ("pd_slew", "pid_continuous", "pd_tip_slew", "lqg_slew"):
        real = C.design(name, plant).realize()
        assert C.closed_loop(plant, real).stable and real.u_max == 20.0


def test_pd_needs_hub_only(plant):
    with pytest.raises(ConfigError, match="hub angle only"):
        C.design({"kind": "pd", "outputs": ["tip"]}, plant)


def test_cli_errors(capsys, tmp_path):
    bad = tmp_path / "c.toml"
    bad.write_text('kind = "pd"\nfoo = 1\n')
    for argv in (["tune", "hub_beam", "--controller", "nope"],
                 ["closed-loop", "hub_beam", "--controller", str(bad)],
                 ["tune", "hub_beam", "--controller", "pd", "--objective", "ise_tip+wobble"],
                 ["export-c", "hub_beam", "--controller", "pd", "--out", str(tmp_path),
                  "--prefix", "bad-prefix"],
                 ["tune", "hub_beam", "--controller", "pd", "--robust", "Q=1"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("flexsym: error:") and "\n" not in err


def test_cli_tune_closed_loop_same_ise(capsys, tmp_path):
    """README sequence: tune --save t.toml -> closed-loop --controller t.toml -> export-c:
    one reference profile (recorded in t.toml), the same tip ISE in tune (ZOH recursion) and
    closed-loop (cvodes, held torque, saturation on): equal to the integrator's accuracy."""
    common = ["hub_beam", "--method", "assumed_modes", "--modes", "2"]
    t = tmp_path / "t.toml"
    rc = main(["tune", *common, "--controller", "pd_slew", "--sample-time", "0.002",
               "--move-time", "0.3", "--horizon", "0.6", "--save", str(t), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["status"] in T.SUCCESS
    assert {"gains", "objective_initial", "objective_final", "iterations", "closed_loop_poles",
            "margins", "on_bounds", "status", "bounds", "requirements"} <= set(out)
    poles = out["closed_loop_poles"]
    assert poles["domain"] == "z" and len(poles["values"]) == 6 + 2 == len(poles["s_plane"])
    assert out["margins"]["min_return_difference"] >= 0.5 and out["margins"]["ok"]
    assert out["objective_final"] < out["objective_initial"]
    tuned = C.load_controller(str(t))
    assert tuned.gains == pytest.approx(out["gains"], rel=1e-15)
    assert tuned.reference == {"profile": "cycloidal", "amplitude": 0.5, "move_time": 0.3,
                               "horizon": 0.6}
    assert main(["closed-loop", *common, "--controller", str(t), "--json"]) == 0
    cl = json.loads(capsys.readouterr().out)
    assert cl["reference"] == tuned.reference
    assert cl["ise_tip"] == pytest.approx(out["ise_tip"], rel=1e-8)
    assert out["ise_tip"] == pytest.approx(out["objective_final"], rel=1e-9)
    assert main(["export-c", *common, "--controller", str(t), "--out", str(tmp_path / "c"),
                 "--json"]) == 0
    capsys.readouterr()
    check = (tmp_path / "c" / "check.c").read_text()
    assert "#define STEPS 300" in check and "cycloidal" in check


def test_cli_tune_failure_saves_nothing(capsys, tmp_path):
    t = tmp_path / "t.toml"
    rc = main(["tune", "hub_beam", "--method", "assumed_modes", "--modes", "2", "--controller",
               "pd_slew", "--sample-time", "0.002", "--move-time", "0.3", "--horizon", "0.6",
               "--max-iter", "1", "--save", str(t)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc != 0 and not t.exists()
    assert err[-1].startswith("flexsym: error: tune: IPOPT did not converge")


@pytest.mark.parametrize("opt, val", [("--min-damping", "nan"), ("--min-margin", "0"),
                                      ("--min-margin", "inf"), ("--min-decay", "-1"),
                                      ("--max-iter", "0"), ("--u-max", "-3"),
                                      ("--sample-time", "nan"), ("--amplitude", "inf"),
                                      ("--move-time", "0"), ("--zeta", "nan")])
def test_cli_numeric_options_checked(capsys, opt, val):
    assert main(["tune", "hub_beam", "--controller", "pd", opt, val]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("flexsym: error:") and "\n" not in err and opt in err


def test_package_imports_neither_sympy_nor_jinja():
    import subprocess
    import sys
    mods = ["flexsym.runtime.control"] + [f"flexsym.runtime.control.{m}" for m in (
        "controllers", "plant", "lqg", "design", "realization", "closed_loop", "simulation",
        "requirements", "constraints", "tuning", "export", "output", "cli", "_args")]
    code = ("import importlib, sys\n"
            f"for m in {mods!r}: importlib.import_module(m)\n"
            "assert 'sympy' not in sys.modules and 'jinja2' not in sys.modules, "
            "[m for m in ('sympy', 'jinja2') if m in sys.modules]\n"
            "assert not any(m.startswith('flexsym.derive') for m in sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_cli_closed_loop_json(capsys):
    assert main(["closed-loop", "hub_beam", "--controller", "pid", "--u-max", "5",
                 "--profile", "step", "--move-time", "0.1", "--horizon", "0.3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] and out["u_peak"] <= 5.0 and out["saturated_fraction"] > 0


@pytest.mark.parametrize("name", sorted(C.PRESETS))
def test_presets_on_a_second_configuration(name):
    """Nothing hub_beam-specific: rotor torque through a torsion shaft (hub angle measured
    non-collocated), SI units, FEM plant. Presets back off their bandwidth until stable."""
    from flexsym.derive.config import find_config
    try:
        find_config("rotor_shaft_hub_beam")
    except ConfigError:
        pytest.skip("configuration rotor_shaft_hub_beam not present")
    m = flexsym.load("rotor_shaft_hub_beam", "fem")
    P = C.make_plant(m, m.params(set_name="lab"), zeta=0.01)
    assert P.inertia > 0 and P.y_ref[P.outputs.index(P.hub)] == 1.0
    assert (m.unit_of("torque"), m.unit_of("length")) == ("N*m", "m")
    real = C.design(name, P).realize()
    assert C.closed_loop(P, real).stable
    assert real.u_max == pytest.approx(10 * P.inertia)
    _t, r = C.slew(0.5, 0.5, 0.5, real.ts)
    tr = C.simulate_discrete(P, real, r)
    assert np.max(np.abs(tr.u)) <= real.u_max


MATRIX = ["pd", "pid", "pd_tip", "lqg", "pd_slew", "pid_continuous", "pd_tip_slew", "lqg_slew"]


@pytest.mark.slow
@pytest.mark.parametrize("config, extra", [("hub_beam", []),
                                           ("rotor_shaft_hub_beam", ["--set", "lab"])])
@pytest.mark.parametrize("name", MATRIX)
def test_tune_matrix(capsys, config, extra, name):
    """Every preset and shipped controller file, on both configurations, from its own start
    and the default reference: tune exits 0 and the loop meets the requirements on an
    independent dense check (python-control)."""
    rc = main(["tune", config, *extra, "--controller", name, "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err.strip().splitlines()[-1]
    out = json.loads(cap.out)
    assert out["status"] in T.SUCCESS
    method = "assumed_modes" if config == "hub_beam" else "fem"
    m = flexsym.load(config, method)
    P = C.make_plant(m, m.params(set_name=extra[1] if extra else None), zeta=0.01)
    d = C.design(C.load_controller(name), P)
    real = d.realize(out["gains"])
    _check_shippable(P, real, C.Requirements())
    m0, m1 = out["margins_initial"], out["margins"]
    print(f"\nMATRIX {config} {name}: {out['status']} it {out['iterations']} "
          f"min|1+L| {m0['min_return_difference']:.3f}->{m1['min_return_difference']:.3f} "
          f"GM {m0['gain_margin_db']}->{m1['gain_margin_db']} dB "
          f"PM {m0['phase_margin_deg']}->{m1['phase_margin_deg']} deg "
          f"zeta_min {m1['zeta_min']:.4f} decay {m1['decay']:.3f} "
          f"J {out['objective_initial']:.4g}->{out['objective_final']:.4g} "
          f"on_bounds {out['on_bounds']} wall {out['wall_time']:.1f}s")


def test_lqg_with_underdamped_observer_is_refused(plant, capsys):
    """The Kalman poles are fixed by the noise options: if one below the bandwidth is damped
    less than ζ_min, tune says so in one line (nothing to tune can fix it)."""
    d = C.design({"kind": "lqg", "u_max": 20.0, "options": {"v_theta": 1e-2, "v_tip": 1e2,
                                                             "w_process": 1e4}}, plant)
    ev = np.linalg.eigvals(d.Am - d.L @ d.Cy)
    s = np.log(ev.astype(complex)) / d.ctrl.sample_time
    s = s[np.abs(s) < 2 * plant.omega1]
    req = C.Requirements(min_damping=float(np.min(-s.real / np.abs(s))) + 0.01)
    with pytest.raises(ConfigError, match="Kalman predictor pole"):
        T.tune(d, [plant], "ise_tip", T.Slew(0.5, 0.3, 0.3), req)
