"""The laboratory rig of seed 000 App. F: DC motors with amplifiers on the disk, Coulomb
friction, voltage-input runs, reduced-order transfer functions."""
import json

import numpy as np
import pytest

import flexsym
from flexsym.runtime import reduced_order as ro
from flexsym.runtime.errors import ConfigError
from flexsym.runtime.friction_study import convergence
from flexsym.runtime.openloop import drive
from flexsym.runtime.waveforms import parse

RIG = {"motors": True, "friction": True}


@pytest.fixture(scope="module")
def rig():
    m = flexsym.load("hub_beam", "system_modes", 4, assumptions=RIG)
    return m, m.params(set_name="apparatus")


def test_motors_add_armature_currents_and_voltage_inputs(rig):
    m, p = rig
    assert m.inputs == ["u", "e_1", "e_2"] and m.outputs == ["theta", "tip"]
    assert m.electrical_states == ["i_motor1", "i_motor2"]
    A, B, C, D = m.state_space(p, 0.01)
    assert A.shape == (2 * 5 + 2,) * 2 and B.shape == (12, 3) and C.shape == (2, 12)
    ev = np.linalg.eigvals(A)
    # the current poles sit near -R/L of each armature (2/0.0125 = 160, 5.5/0.025 = 220 1/s)
    real = np.sort(ev[np.abs(ev.imag) < 1e-9].real)
    assert np.isclose(real[0], -219.03, rtol=1e-3) and np.isclose(real[1], -158.43, rtol=1e-3)
    # the back-emf damps the rigid rotation: one pole at 0 (angle), one real pole < 0 (rate)
    assert np.sum(np.abs(ev) < 1e-8) == 1


def test_motor_velocity_gain_is_ka_kt_over_r_over_back_emf_damping(rig):
    """θ̇/e₁ at low frequency: (K_a1 K_t1/R_1) / Σ K_t K_b/R (torque per volt against the
    back-emf damping of both armatures)."""
    m, p = rig
    v = m.resolve_parameters("apparatus")
    w = 1e-6                       # far below the back-emf pole (≈ 1.2 rad/s)
    H = m.frequency_response([w], "theta", p, input="e_1")[0] * 1j * w
    damping = v["K_t1"] * v["K_b1"] / v["R_m1"] + v["K_t2"] * v["K_b2"] / v["R_m2"]
    assert abs(H - v["K_a1"] * v["K_t1"] / v["R_m1"] / damping) < 1e-5 * abs(H)


def test_motor_impedance_in_exact_tf_matches_truncated_models(rig):
    """The exact TF closed by the motor impedance K_t(K_a E − K_b s Θ)/(L s + R) agrees with
    the state space of 8 system modes and of 12-element FEM (currents as states)."""
    m, p = rig
    w = np.array([2.0, 20.0, 53.0, 150.0, 400.0])
    ex = m.sibling("exact").frequency_response(w, "tip", p, input="e_2")
    sm = m.sibling("system_modes", 8).frequency_response(w, "tip", p, input="e_2")
    fem = m.sibling("fem", 12).frequency_response(w, "tip", p, input="e_2")
    assert np.max(np.abs(sm / ex - 1)) < 2e-3
    assert np.max(np.abs(fem / ex - 1)) < 2e-3


def test_rig_fundamental_is_8_5_hz_and_modes_unit_mass(rig):
    """App. F drives the rig at 8.5 Hz, 'the fundamental frequency of the mechanical system';
    the motors add no energy, so the system modes are App. D's."""
    m, p = rig
    modes = m.mode_shapes(3, p)
    assert abs(modes[1].omega / (2 * np.pi) - 8.5) < 0.01
    v = m.resolve_parameters("apparatus")
    rhoA = v["rho"] * np.pi * v["d"] ** 2 / 4
    J_total = v["J"] + rhoA * ((v["R"] + v["L"]) ** 3 - v["R"] ** 3) / 3
    assert np.isclose(modes[0].dphi0, 1 / np.sqrt(J_total), rtol=1e-9)
    assert np.isclose(modes[0].phiL, (v["R"] + v["L"]) / np.sqrt(J_total), rtol=1e-9)


def test_friction_is_omitted_in_linear_analysis_and_stated(rig):
    m, p = rig
    plain = flexsym.load("hub_beam", "system_modes", 4, assumptions={"motors": True})
    for a, b in zip(m.state_space(p, 0.01),
                    plain.state_space(plain.params(set_name="apparatus"), 0.01)):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12)
    note = m.meta["electromechanical"]["linear_analysis"]
    assert "omitted" in note and "T_c" in note


def test_friction_response_converges_as_regularisation_sharpens(rig):
    m, p = rig
    w, cols = drive(m, "triangle:0.125V@0.5Hz", "apparatus")
    t = np.linspace(0.0, 1.5, 751)
    st = convergence(m, w, cols, t, p, 0.01, "theta", eps=(1e-1, 1e-2, 1e-3, 1e-5))
    dev = st["deviation"][:-1]
    assert np.all(np.diff(dev) < 0) and dev[-1] < 3e-3 * st["scale"]
    # friction slows the disk: the friction-free run turns further
    free = m.simulate(lambda tt: [0, w(tt), w(tt)], t, p, 0.01, rtol=1e-9, atol=1e-7,
                      nonlinear=False)[1][:, 0]
    assert np.max(free) > np.max(st["runs"][-1].y[:, 0]) + 0.01


def test_amplifier_saturates_beyond_its_linear_range(rig):
    m, p = rig
    t = np.linspace(0.0, 0.2, 101)
    kw = dict(rtol=1e-9, atol=1e-7, nonlinear=False)
    y1 = m.simulate(lambda _t: [0, 1.0, 1.0], t, p, **kw)[1]
    y3 = m.simulate(lambda _t: [0, 3.0, 3.0], t, p, **kw)[1]
    y3lin = m.simulate(lambda _t: [0, 3.0, 3.0], t, p, saturate=False, **kw)[1]
    assert np.allclose(y1, y3, rtol=1e-9, atol=1e-12)
    assert np.allclose(y3lin, 3 * y1, rtol=1e-4, atol=1e-6)


def test_waveforms_and_drive():
    w = parse("triangle:0.125V@0.5Hz")
    assert np.isclose(w(0.5), 0.125) and np.isclose(w(1.0), 0.0, atol=1e-15)
    assert np.isclose(parse("sine:0.5V@8.5Hz")(1 / 34.0), 0.5)
    for bad in ("sine:0.5V", "triangle:x@1Hz", "step:1@2Hz", "sine:1@-3Hz"):
        with pytest.raises(ConfigError):
            parse(bad)
    m = flexsym.load("hub_beam", "system_modes", 4, assumptions=RIG)
    assert drive(m, "sine:0.5V@8.5Hz", "apparatus")[1] == [1, 2]     # both motors
    with pytest.raises(ConfigError):
        drive(m, "sine:0.5A@8.5Hz", "apparatus")


def test_reduced_order_taylor_pade_finds_the_first_poles_and_gain(exact):
    """Taylor coefficient c₀ = lim s²θ/u = 1/J_total; the [3/3] Padé of the series at s = 0
    recovers the first two exact poles; the pole-zero product converges to the exact TF."""
    p = exact.params()
    c, k, w1 = ro.taylor_coefficients(exact, "theta", p, 4)
    assert k == 2 and np.isclose(c[0], exact.mode_shapes(1, p)[0].dphi0 ** 2, rtol=1e-9)
    _, info = ro.pade_form(exact, "theta", 3, p)
    w = exact.omega(exact.exact_roots(2, p), p)
    assert np.allclose(sorted(np.real(info["poles_rad_s"]))[:2], w, rtol=1e-4)
    om = np.logspace(np.log10(w1 / 10), np.log10(3 * w1), 200)
    H = exact.frequency_response(om, "tip", p)
    zs = exact.zeros("tip", 3, p)
    errs = [ro.error(ro.product_form(exact, "tip", n, p, lam_zeros=zs)[0](om), H)
            for n in (1, 2, 3)]
    assert errs[0] > errs[1] > errs[2] and errs[0] > 10 * errs[2] and errs[2] < 0.2


def _cli(*argv):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", *argv], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


RIG_ARGS = ("hub_beam", "--set", "apparatus", "--assume", "motors=true", "--assume",
            "friction=true")


def test_cli_simulate_sine_drives_both_motors(tmp_path):
    out = _cli("simulate", *RIG_ARGS, "--input", "sine:0.5V@8.5Hz", "--tfinal", "0.2",
               "--points", "201", "--zeta", "0.01", "--json")
    assert set(out["inputs"]) == {"e_1", "e_2"}
    assert max(out["inputs"]["e_1"]) == pytest.approx(0.5, rel=1e-3)
    assert 0.0 < max(out["theta"]) < 0.2


@pytest.mark.slow
def test_cli_reduced_error_falls_with_order():
    red = _cli("reduced", "hub_beam", "--output", "theta", "--max-order", "2", "--band-modes",
               "1", "--plot-order", "2", "--points", "60", "--json")
    e = red["errors_db"]["pole-zero product"]
    assert e["2"] < e["1"]


@pytest.mark.slow
def test_cli_tune_rig_with_voltage_input_meets_requirements(tmp_path):
    out = _cli("tune", *RIG_ARGS, "--controller", "pd", "--json")
    assert out["success"] and out["margins"]["ok"]
    assert out["margins"]["min_return_difference"] >= 0.5
    assert out["u_max"] == 1.0 if "u_max" in out else True
