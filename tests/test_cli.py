"""The CLI contract scripts rely on (JSON shapes, --set/--param/--method/--modes/-k)."""
import json
import subprocess
import sys

import pytest


def run(*argv):
    r = subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", *argv], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_eig_json_contract():
    out = json.loads(run("eig", "hub_beam", "--set", "appendix_a", "--param", "R=5.625",
                         "-k", "3", "--json", "--verify"))
    assert set(out) >= {"config", "method", "params", "lambda", "omega", "hz"}
    assert out["config"] == "hub_beam" and out["method"] == "exact" and out["verified"]
    assert len(out["lambda"]) == 3 and out["params"]["R"] == 5.625
    assert out["hz"][0] == pytest.approx(out["omega"][0] / (2 * 3.141592653589793))


@pytest.mark.parametrize("method, n", [("assumed_modes", "6"), ("fem", "10"), ("system_modes", "4")])
def test_eig_methods_agree(method, n):
    ex = json.loads(run("eig", "hub_beam", "-k", "2", "--json"))["lambda"]
    out = json.loads(run("eig", "hub_beam", "--method", method, "--modes", n, "-k", "2", "--json"))
    assert out["lambda"] == pytest.approx(ex, rel=1e-4)


def test_zeros_and_modes_json():
    z = json.loads(run("zeros", "hub_beam", "--output", "hub", "-k", "2", "--json"))["zeros"]
    assert [round(re, 3) for re, im in z] == [1.875, 4.694] and all(im == 0 for _, im in z)
    modes = json.loads(run("modes", "hub_beam", "-k", "2", "--json"))["modes"]
    assert modes[0]["lambda"] == 0 and len(modes) == 3
    assert set(modes[1]) == {"lambda", "omega", "phi0", "dphi0", "phiL"}


def test_apparatus_set_and_other_verbs(tmp_path):
    out = json.loads(run("eig", "hub_beam", "--set", "apparatus", "-k", "1", "--json"))
    assert out["params"]["J"] == 0.57301 and 7.5 < out["hz"][0] < 9.5
    run("bode", "hub_beam", "--out", str(tmp_path / "b.png"))
    run("simulate", "hub_beam", "--method", "fem", "--modes", "6", "--out", str(tmp_path / "s.png"))
    assert (tmp_path / "b.png").stat().st_size > 1000 and (tmp_path / "s.png").stat().st_size > 1000


def test_every_verb_and_option_has_help_and_examples():
    """Help that teaches: every option has a help text, every verb an epilog with two
    examples that name a committed configuration; --version prints the version."""
    import argparse
    from flexsym.runtime.cli import build_parser, main
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for verb, sp in sub.choices.items():
        bare = [a.dest for a in sp._actions if not a.help and a.dest != "help"]
        assert not bare, f"{verb}: options without help {bare}"
        assert sp.epilog and sp.epilog.count("\n  flexsym ") >= 2, verb
        assert "{" not in sp.epilog, verb
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


def _cli(*argv):
    return subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", *argv],
                          capture_output=True, text=True)


def test_unused_parameter_is_a_one_line_warning_or_with_strict_an_error():
    r = _cli("eig", "hub_beam", "--param", "M_tip=0.01", "-k", "2", "--json")
    assert r.returncode == 0
    lines = [ln for ln in r.stderr.splitlines() if "warning" in ln]
    assert len(lines) == 1 and "'M_tip'" in lines[0] and "tip_mass=true" in lines[0]
    plain = json.loads(run("eig", "hub_beam", "-k", "2", "--json"))
    assert json.loads(r.stdout)["lambda"] == plain["lambda"]          # and it had no effect
    r = _cli("eig", "hub_beam", "--param", "M_tip=0.01", "-k", "2", "--strict")
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "tip_mass=true" in r.stderr
    r = _cli("eig", "hub_beam", "--param", "no_such=1", "-k", "2")     # unknown: always an error
    assert r.returncode == 2


def test_unused_parameter_warns_in_python():
    import flexsym
    from flexsym.runtime.errors import ConfigError, UnusedParameterWarning
    m = flexsym.load("hub_beam")
    with pytest.warns(UnusedParameterWarning, match="tip_mass=true"):
        p = m.params({"M_tip": 1.0})
    assert list(p) == list(m.params())
    with pytest.raises(ConfigError, match="M_tip"):
        m.resolve_parameters(overrides={"M_tip": 1.0}, strict=True)


def test_dimensionless_set_prints_dimensionless_frequencies():
    text = run("eig", "rotor_shaft_hub_beam", "--set", "table2", "-k", "2")
    assert "omega_bar [-]" in text and "Hz" not in text.replace("no Hz", "")
    assert "rad/s" not in text
    out = json.loads(run("eig", "rotor_shaft_hub_beam", "--set", "table2", "-k", "2", "--json"))
    assert "hz" not in out and "omega" not in out
    assert out["omega_bar"] == pytest.approx([lam ** 2 for lam in out["lambda"]], rel=1e-9)
    modes = json.loads(run("modes", "rotor_shaft_hub_beam", "--set", "table2", "-k", "1",
                           "--json"))
    assert "omega_bar" in modes["modes"][1] and "frequency" in modes
    lab = json.loads(run("eig", "rotor_shaft_hub_beam", "--set", "lab", "-k", "1", "--json"))
    assert {"omega", "hz"} <= set(lab)
