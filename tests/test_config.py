"""Strict validation: one-line errors, exit status 2, nothing eval'd."""
import subprocess
import sys

import pytest

from flexsym.derive.config import load_config, parse_config
from flexsym.runtime.errors import ConfigError
from flexsym.runtime.cli import main


@pytest.mark.parametrize("argv, fragment", [
    (["eig", "hub_beam", "--param", "d=-1"], "must be > 0"),
    (["eig", "hub_beam", "--param", "E=0"], "must be > 0"),
    (["eig", "hub_beam", "--param", "L=nan"], "finite"),
    (["eig", "hub_beam", "--param", "rho=inf"], "finite"),
    (["eig", "hub_beam", "--param", "Q=1"], "unknown parameter"),
    (["eig", "hub_beam", "--param", "d=__import__('os')"], "not a number"),
    (["eig", "hub_beam", "--set", "nope"], "unknown parameter set"),
    (["eig", "no_such_config"], "unknown configuration"),
    (["eig", "hub_beam", "--assume", "levitation=true"], "unknown assumption"),
    # an assumption of the beam whose parameter role hub_beam does not name
    (["eig", "hub_beam", "--assume", "gravity=true"], "parameter role 'gravity'"),
    (["eig", "hub_beam", "--method", "magic"], "invalid choice"),
    (["eig", "hub_beam", "--assume", "tip_mass=true", "--param", "M_tip=-2"], "must be >= 0"),
])
def test_bad_input_exits_2_with_one_line(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err


def test_console_script_exit_code():
    r = subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", "eig", "hub_beam",
                        "--param", "J=-3"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def _minimal(**changes):
    data = {"name": "hb", "components": {"hub": {"type": "hub", "radius": "R", "inertia": "J"},
                                         "beam": {"type": "euler_bernoulli_beam", "modulus": "E",
                                                  "density": "rho", "diameter": "d",
                                                  "length": "L"}},
            "inputs": {"u": {"kind": "torque", "component": "hub"}},
            "outputs": {"theta": {"kind": "hub_angle"}},
            "parameter_sets": {"a": {"R": 1.0, "J": 1.0, "E": 1.0, "rho": 1.0, "d": 0.1,
                                     "L": 1.0}}}
    data.update(changes)
    return data


def test_minimal_config_parses():
    cfg = parse_config(_minimal())
    assert cfg.parameters == ["R", "J", "E", "rho", "d", "L"]


@pytest.mark.parametrize("changes, fragment", [
    ({"colour": "red"}, "unknown key"),
    ({"name": "bad name"}, "bad identifier"),
    ({"name": "import"}, "bad identifier"),
    ({"components": {"hub": {"type": "hub", "radius": "R;system()", "inertia": "J"}}},
     "bad identifier"),
    ({"components": {"hub": {"type": "warp_drive"}}}, "unknown type"),
    ({"parameter_sets": {"a": {"R": 1.0}}}, "missing parameter"),
    ({"outputs": {"theta": {"kind": "colour"}}}, "must be offered by exactly one"),
])
def test_config_errors(changes, fragment):
    with pytest.raises(ConfigError, match=fragment):
        parse_config(_minimal(**changes))


def test_builtin_sets_complete():
    cfg = load_config("hub_beam")
    assert set(cfg.parameter_sets) == {"appendix_a", "apparatus"}
    assert cfg.resolve_parameters("apparatus")["J"] == pytest.approx(0.57301)
