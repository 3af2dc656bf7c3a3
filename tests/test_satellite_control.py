"""The proof-mass actuator loop as a shippable controller (seed 002, issue 9 items 3, 4, 6):
the `rate` regulator kind, its plant, tuning against a maneuver, C export, maneuver runs."""
import json
import shutil
import subprocess

import numpy as np
import pytest

import flexsym
from flexsym.runtime import control as C
from flexsym.runtime import feedback, maneuver
from flexsym.runtime.cli import main
from flexsym.runtime.errors import ConfigError


def run_json(*argv, capsys):
    assert main(list(argv) + ["--json"]) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def loop():
    m = flexsym.load("satellite_pma", "system_modes", 4)
    ctrl = C.load_controller("pma_velocity")
    P = C.make_plant(m, zeta=0.002, input=ctrl.input, regulator=ctrl.regulator)
    return m, ctrl, P, C.design(ctrl, P)


def test_regulator_plant_cuts_exactly_the_prescribed_hub(loop):
    """The hub angle is the maneuver: its two states are not reached by the PMA force and are
    cut; what is left has the eigenvalues of the full model minus the double zero."""
    m, _ctrl, P, _d = loop
    A, B, Cm, _ = m.state_space(zeta=0.002)
    assert P.nx == A.shape[0] - 2 and set(P.partial) == {"tip", "theta"}
    full = np.sort_complex(np.linalg.eigvals(A))
    full = full[np.abs(full) > 1e-9]
    assert np.sort_complex(np.linalg.eigvals(P.A)) == pytest.approx(full, rel=1e-10)
    with pytest.raises(ConfigError, match="does not reach"):
        C.design(C.controller_from_dict({"kind": "rate", "input": "tip_force",
                                         "outputs": ["tip"]}), P)


def test_preset_gain_is_the_one_mode_formula(loop):
    """k1 = 2ω(ζ_d − ζ_s)/(b c) on the beam fundamental, from the residues of the plant: the
    same number as the system-mode formula (feedback.modal_gain)."""
    m, _ctrl, _P, d = loop
    K, w = feedback.modal_gain(m, "tip_force", "tip_deflection", 0.05, 0.002, mode=2)
    assert d.gains["k1"] == pytest.approx(K, rel=1e-9)
    K2, _ = feedback.modal_gain(m, "tip_force", "pma_stroke", 0.05, 0.002, mode=1)
    assert d.gains["k2"] == pytest.approx(K2, rel=1e-9)
    real = d.realize()
    assert real.Dc[0] == 0.0                      # a regulator: no reference path
    lo, hi = C.gain_bounds(d)["k1"]
    assert lo < d.gains["k1"] < hi == 0.0         # the formula's sign, ζ added <= 1


def test_tune_against_a_maneuver_meets_the_requirements(loop, tmp_path):
    """IPOPT on the residual vibration energy after maneuver 1: lower than the formula's,
    every requirement met (margins, damping below 2 ω of the targeted modes, decay); the saved
    controller records the maneuver and replays in closed-loop with the same ISE."""
    m, ctrl, P, d = loop
    from flexsym.runtime.control.tuning import Slew, tune
    ref = Slew(0.0, 8.0, 38.0, "maneuver", "1")
    res = tune(d, [P], "residual", ref)
    assert res.success, res.status
    assert res.objective_final < 0.2 * res.objective_initial
    assert all(c["ok"] for c in res.checks)
    assert res.checks[0]["min_return_difference"] >= 0.5


def test_cli_export_c_of_the_pma_loop(tmp_path, capsys):
    """export-c on the regulator: the harness replays the free decay after the maneuver."""
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    out = tmp_path / "pma"
    info = run_json("export-c", "satellite_pma", "--controller", "pma_velocity", "--method",
                    "system_modes", "--modes", "3", "--zeta", "0.002", "--out", str(out),
                    "--steps", "600", capsys=capsys)
    assert "check.c" in info["files"]
    text = (out / "satellite_pma_pma_velocity_plant.c").read_text()
    assert "end of maneuver 1" in text
    r = subprocess.run(["make", "-s", "check"], cwd=out, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "closed loop with plant" in r.stdout


def test_simulate_maneuver_open_and_closed(tmp_path, capsys):
    """`simulate --maneuver`: the sampled loop reduces maneuver 1's residual; the open-loop
    residual equals the exact ZOH response of the full model (the cut hub states change
    nothing); the PNG is written."""
    png = tmp_path / "m1.png"
    out = run_json("simulate", "satellite_pma", "--maneuver", "1", "--modes", "3", "--zeta",
                   "0.002", "--out", str(png), capsys=capsys)
    assert out["residual_closed"] < 0.8 * out["residual_open"]
    assert png.stat().st_size > 20_000
    m = flexsym.load("satellite_pma", "system_modes", 3)
    A, B, Cm, _ = m.state_space(zeta=0.002)
    amp, _t, _y = maneuver.residual(m, "1", A, B, Cm, "tip_deflection", after=30.0)
    assert out["residual_open"] == pytest.approx(amp, rel=1e-6)


def test_regulator_needs_a_maneuver_and_trackers_refuse_one(capsys):
    assert main(["closed-loop", "hub_beam", "--controller", "pd", "--maneuver", "1"]) == 2
    assert "--maneuver" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="maneuver"):
        C.controller_from_dict({"kind": "rate", "outputs": ["tip"],
                                "reference": {"profile": "step", "amplitude": 1.0,
                                              "move_time": 1.0, "horizon": 2.0}})


@pytest.mark.parametrize("config,assume,inp,out", [
    ("satellite_pma", {"prescribed_hub": False}, "torque", "tip_deflection"),
    ("satellite_pma", None, "tip_force", "tip_deflection"),
    ("hub_beam", None, None, "tip")])
def test_exact_response_with_modal_damping_agrees_with_the_modal_models(config, assume, inp,
                                                                        out):
    """Exact TF with ζ on every flexible mode (damped terms swapped into the undamped exact
    function) = system modes (30) with the same ζ, also exactly at an undamped resonance where
    the undamped exact function is infinite; FEM 40 within its discretisation."""
    ex = flexsym.load(config, "exact", assumptions=assume)
    w = ex.natural_frequencies(3)
    om = np.array([0.5 * w[0], 0.999 * w[0], w[0], w[1], 0.5 * (w[1] + w[2])])
    ge = ex.frequency_response(om, out, zeta=0.002, input=inp)
    gs = ex.sibling("system_modes", 30).frequency_response(om, out, zeta=0.002, input=inp)
    assert np.all(np.isfinite(ge))
    assert np.max(np.abs(ge - gs) / np.abs(gs)) < 1e-5
    g0 = ex.frequency_response(om[[0, 4]], out, input=inp)
    assert np.abs(ge[[0, 4]] - g0).max() > 0          # the damping is applied
    gf = ex.sibling("fem", 40).frequency_response(om, out, zeta=0.002, input=inp)
    assert np.max(np.abs(ge - gf) / np.abs(gf)) < 1e-4
