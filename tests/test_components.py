"""Components attached through the engine: the proof-mass actuator, method availability, the
C header's index names."""
import subprocess

import numpy as np
import pytest

import flexsym
from flexsym.runtime.errors import ConfigError


@pytest.fixture(scope="module")
def pma():
    return flexsym.load("hub_beam", "exact", assumptions={"pma": True})


def test_proof_mass_adds_a_coordinate_an_input_and_an_output(pma):
    assert pma.inputs == ["u", "f_a"] and pma.outputs == ["theta", "tip", "stroke"]
    assert [c["name"] for c in pma.meta["coordinates"]] == ["theta", "v_actuator"]
    assert pma.input_kind("f_a") == "force" and pma.output_kind("stroke") == "stroke"
    assert set(pma.meta["methods"]) == {"exact", "system_modes", "fem", "assumed_modes"}


def test_stiff_suspension_is_a_tip_mass(pma):
    """k_a → ∞ locks the proof mass to the tip: the tip_mass component with M_tip = m_a."""
    m_a = 2e-4
    locked = pma.eigenvalues(4, {"m_a": m_a, "k_a": 1e9})
    tip = flexsym.load("hub_beam", assumptions={"tip_mass": True})
    assert locked == pytest.approx(tip.eigenvalues(4, {"M_tip": m_a, "J_tip": 0.0}), rel=1e-7)


def test_soft_suspension_adds_one_mode_and_reciprocity(pma):
    """A soft spring adds one root near √(k/m) and leaves the beam's; Maxwell–Betti: the stroke
    per hub torque equals the hub angle per actuator force."""
    p = pma.params({"m_a": 1e-6, "k_a": 1e-6 * 30.0 ** 2})
    lam = pma.eigenvalues(5, p)
    w = pma.omega(lam, p)
    assert np.min(np.abs(w - 30.0)) < 0.1
    base = flexsym.load("hub_beam").eigenvalues(4)
    assert np.delete(lam, np.argmin(np.abs(w - 30.0))) == pytest.approx(base, rel=1e-3)
    om = np.array([5.0, 80.0, 500.0])
    a = pma.frequency_response(om, "stroke", input="u")
    b = pma.frequency_response(om, "theta", input="f_a")
    assert a == pytest.approx(b, rel=1e-9)


def test_a_method_that_does_not_apply_is_a_one_line_error():
    with pytest.raises(ConfigError, match=r"assumed_modes does not apply .*available: exact, "
                                          r"fem, system_modes"):
        flexsym.load("rotor_shaft_hub_beam", "assumed_modes")


def test_header_names_every_index(tmp_path):
    """Every parameter, input, output and coordinate has a #define, in metadata order, and a C
    program can use them."""
    m = flexsym.load("rotor_shaft_hub_beam")
    folder = m.folder
    header = (folder / f"{m.name}.h").read_text()
    P = m.name.upper()
    for i, name in enumerate(m.parameter_names):
        assert f"#define {P}_P_{name} {i}\n" in header
    for i, name in enumerate(m.outputs):
        assert f"#define {P}_Y_{name} {i}\n" in header
    for i, name in enumerate(m.inputs):
        assert f"#define {P}_U_{name} {i}\n" in header
    src = tmp_path / "use.c"
    src.write_text(f'#include "{m.name}.h"\nint main(void) {{ double p[{P}_N_PARAMS]; '
                   f'p[{P}_P_{m.parameter_names[-1]}] = 1.0; return (int)p[{P}_N_PARAMS - 1] '
                   f'- 1 + {P}_Y_{m.outputs[0]}; }}\n')
    r = subprocess.run(["gcc", "-std=c99", "-Wall", "-Werror", "-fsyntax-only", "-I",
                        str(folder), str(src)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.fixture(scope="module")
def sensor_beam(tmp_path_factory):
    """hub_beam with two interior sensors: y at x = L/2 and w at x = 0.3 L."""
    from flexsym.derive.config import CONFIG_DIR
    src = (CONFIG_DIR / "hub_beam.toml").read_text()
    src = src.replace('name = "hub_beam"', 'name = "sensor_beam"')
    src = "\n".join(line for line in src.splitlines() if not line.startswith("reference ="))
    src += ('\n[outputs.mid]\nkind = "position"\nat = 0.5\n'
            '\n[outputs.w03]\nkind = "deflection"\nat = 0.3\n')
    path = tmp_path_factory.mktemp("sensor") / "sensor_beam.toml"
    path.write_text(src)
    return flexsym.load(str(path))


def test_interior_sensors_agree_across_methods(sensor_beam):
    exact = sensor_beam
    p = exact.params()
    w = np.array([7.0, 90.0, 400.0])
    for out in ("mid", "w03"):
        ref = exact.frequency_response(w, out, p)
        for method, n, tol in (("fem", 40, 2e-6), ("fem", 33, 5e-6), ("system_modes", 14, 5e-4),
                               ("assumed_modes", 12, 2e-3)):
            got = exact.sibling(method, n).frequency_response(w, out, p)
            err = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
            assert err < tol, (out, method, n, err)
    # in the rigid-body mode the midpoint moves by (R + L/2) per unit hub angle
    rigid = exact.mode_shapes(1, p)[0]
    P = exact.resolve_parameters()
    assert rigid.outputs["mid"] / rigid.outputs["theta"] == pytest.approx(P["R"] + P["L"] / 2)
    assert rigid.outputs["w03"] == pytest.approx(0.0, abs=1e-14)


def test_interior_sensor_position_is_checked(tmp_path):
    from flexsym.derive.config import CONFIG_DIR, load_config
    src = (CONFIG_DIR / "hub_beam.toml").read_text().replace('name = "hub_beam"', 'name = "bad"')
    src = "\n".join(line for line in src.splitlines() if not line.startswith("reference ="))
    path = tmp_path / "bad.toml"
    path.write_text(src + '\n[outputs.mid]\nkind = "position"\nat = 1.5\n')
    with pytest.raises(ConfigError, match=r"at must be a number in \(0, 1\)"):
        load_config(str(path))
