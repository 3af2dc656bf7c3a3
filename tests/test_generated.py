"""generated/ is current, deterministic, and the compiled library is guarded by its hash."""
import ctypes
import json

import numpy as np
import pytest

import flexsym
from flexsym.derive.config import CONFIG_DIR, load_config
from flexsym.runtime import loader
from flexsym.templates import codegen


@pytest.fixture(scope="module")
def generated():
    """Every configuration generated once for this module: {name: {file: text}}."""
    names = sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))
    return {n: codegen.generate(load_config(n)) for n in names}


@pytest.fixture(scope="module")
def fresh(generated):
    return generated["hub_beam"]


def _reuse(generated):
    return lambda cfg, progress=None: generated[cfg.name]


def test_generate_check_passes(generated, monkeypatch):
    """Every configuration under derive/configs/ has a current generated/<name>/."""
    monkeypatch.setattr(codegen, "generate", _reuse(generated))
    assert codegen.check() == []


def test_generate_check_cli_names_the_configuration(capsys):
    from flexsym.runtime.cli import main
    assert main(["generate", "--check", "no_such_configuration"]) == 2
    assert "unknown configuration" in capsys.readouterr().err


def test_byte_identical_regeneration(generated):
    """Regenerated now, in this process, byte for byte what another process committed."""
    for cfg, files in generated.items():
        on_disk = sorted(p.name for p in (codegen.GENERATED_DIR / cfg).iterdir())
        assert on_disk == sorted(files)
        for name, text in files.items():
            assert (codegen.GENERATED_DIR / cfg / name).read_text() == text, (cfg, name)


def test_provenance_headers(fresh):
    digest = codegen.input_hash(load_config("hub_beam"))
    for name, text in fresh.items():
        if name.endswith(".toml"):          # published data, shipped verbatim
            continue
        if name.endswith(".json"):
            assert json.loads(text)["input_hash"] == digest
            continue
        head = text[:600]
        assert "DO NOT EDIT" in head and digest in head and "operation count" in head, name


def test_manifest_records_inputs():
    entry = codegen.read_manifest()["hub_beam"]
    assert entry["input_hash"] == codegen.input_hash(load_config("hub_beam"))
    assert "derive/variational.py" in entry["sources"]
    assert "templates/casadi_module.py.j2" in entry["sources"]


def test_check_detects_drift(tmp_path, monkeypatch, generated):
    gen = tmp_path / "generated"
    import shutil
    shutil.copytree(codegen.GENERATED_DIR, gen)
    path = gen / "hub_beam" / "hub_beam.h"
    path.write_text(path.read_text().replace("N_EXACT 5", "N_EXACT 6"))
    (gen / "rotor_shaft_hub_beam" / "stray.txt").write_text("x")
    monkeypatch.setattr(codegen, "GENERATED_DIR", gen)
    monkeypatch.setattr(codegen, "MANIFEST", gen / "manifest.json")
    monkeypatch.setattr(codegen, "generate", _reuse(generated))
    problems = codegen.check()
    assert any("hub_beam.h: stale" in p for p in problems)
    assert any("stray.txt: not produced" in p for p in problems)


def test_copied_configuration_cannot_overwrite_another(tmp_path):
    """A copy keeps its name = stem (one-line error otherwise), so it can never land on the
    committed generated/<name>/."""
    from flexsym.runtime.errors import ConfigError
    src = (CONFIG_DIR / "hub_beam.toml").read_text()
    src = "\n".join(line for line in src.splitlines() if not line.startswith("reference ="))
    copy = tmp_path / "my_beam.toml"
    copy.write_text(src.replace("tip_mass = false", "tip_mass = true"))
    with pytest.raises(ConfigError, match="must equal the file stem"):
        load_config(str(copy))
    copy.write_text(src.replace('name = "hub_beam"', 'name = "my_beam"'))
    assert load_config(str(copy)).name == "my_beam"


def test_assumption_change_goes_to_cache():
    m = flexsym.load("hub_beam", "exact", assumptions={"tip_mass": True})
    assert m.folder != codegen.GENERATED_DIR / "hub_beam"
    assert loader.cache_root() in m.folder.parents
    # a tip body lowers every frequency; exact and FEM (same energies) agree
    base = flexsym.load("hub_beam").eigenvalues(3)
    heavy = m.eigenvalues(3, {"M_tip": 1e-4, "J_tip": 0.0})
    assert np.all(heavy < base)
    fem = flexsym.load("hub_beam", "fem", 24, assumptions={"tip_mass": True})
    assert np.allclose(fem.eigenvalues(3, {"M_tip": 1e-4, "J_tip": 0.0}), heavy, rtol=1e-5)


def test_library_from_other_inputs_is_refused(tmp_path, monkeypatch):
    m = flexsym.load("hub_beam")
    m.function("characteristic")
    monkeypatch.setenv("FLEXSYM_CACHE", str(tmp_path))
    lib = loader.library(m.folder, "hub_beam", m.digest)
    fake = "0" * 64
    target = tmp_path / "lib" / f"hub_beam-{fake[:16]}"
    target.mkdir(parents=True)
    (target / "libhub_beam.so").write_bytes(lib.read_bytes())
    with pytest.raises(loader.BuildError, match="different inputs"):
        loader.library(m.folder, "hub_beam", fake)
    handle = ctypes.CDLL(str(lib))
    D, dD = ctypes.c_double(), ctypes.c_double()
    handle.hub_beam_characteristic_D.argtypes = [ctypes.c_double, ctypes.POINTER(ctypes.c_double),
                                                 ctypes.POINTER(ctypes.c_double),
                                                 ctypes.POINTER(ctypes.c_double)]
    p = (ctypes.c_double * 6)(*m.params())
    root = m.eigenvalues(1)[0]
    assert handle.hub_beam_characteristic_D(root, p, ctypes.byref(D), ctypes.byref(dD)) == 0
    D1 = np.linalg.det(m.characteristic(root + 0.1, m.params())[0][0])
    assert abs(D.value) < 1e-10 * abs(D1) / 0.1 * 10 and dD.value != 0


def test_hub_radius_assumption():
    """R removed by the assumption equals R → 0 with it."""
    m0 = flexsym.load("hub_beam", assumptions={"hub_radius": False})
    assert "R" not in m0.parameter_names
    tiny = flexsym.load("hub_beam").eigenvalues(3, {"R": 1e-9})
    assert np.allclose(m0.eigenvalues(3), tiny, rtol=1e-9)


def test_write_atomic_keeps_old_folder_on_failure(tmp_path):
    target = tmp_path / "cfg"
    codegen.write_atomic(target, {"a.txt": "old\n"})

    class Boom(dict):
        def items(self):
            yield "a.txt", "new\n"
            raise RuntimeError("generator failed half-way")
    with pytest.raises(RuntimeError):
        codegen.write_atomic(target, Boom())
    assert (target / "a.txt").read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg"]   # no half-written temp left


def test_every_generated_configuration_is_packaged():
    """pip installs generated/<name>/ only when pyproject.toml lists it (no setuptools
    'package would be ignored' warnings either)."""
    import tomllib
    root = codegen.PACKAGE_ROOT
    tool = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    for name in sorted(p.stem for p in CONFIG_DIR.glob("*.toml")):
        assert f"flexsym.generated.{name}" in tool["packages"], name
        assert tool["package-data"][f"flexsym.generated.{name}"] == ["*"], name
