"""Hostile and broken input (issue 8): every bad input is exit 2 with one line on stderr, fast,
with no traceback and nothing written; damaged caches are rebuilt; names cannot collide."""
import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import flexsym
from flexsym.derive.config import ConfigError, load_config, parse_config
from flexsym.runtime import loader
from flexsym.runtime.cli import main
from flexsym.templates import codegen

ROOT = Path(flexsym.__file__).resolve().parent
CASE_SECONDS = 15


@pytest.fixture(scope="module")
def cache():
    """The ambient cache (as the other tests use it; damage tests make their own)."""
    return loader.cache_root()


def snapshot(*folders):
    """{path: sha256} of every file under the folders (what must not change)."""
    out = {}
    for folder in folders:
        for p in sorted(Path(folder).rglob("*")):
            if p.is_file() and "__pycache__" not in p.parts:
                out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
            elif p.is_dir():
                out[str(p)] = "dir"
    return out


class _Timeout(Exception):
    pass


def run_main(argv, capfd):
    """main(argv) in-process with an alarm; (exit code, stdout, stderr lines, seconds)."""
    def on_alarm(signum, frame):
        raise _Timeout(f"{argv} took more than {CASE_SECONDS} s")
    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(CASE_SECONDS)
    t0 = time.perf_counter()
    try:
        try:
            rc = main(argv)
        except SystemExit as exc:            # argparse --help and the like
            rc = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    seconds = time.perf_counter() - t0
    out, err = capfd.readouterr()
    return rc, out, [line for line in err.splitlines() if line.strip()], seconds


def _toml(path, text):
    path.write_text(text)
    return str(path)


def _hub_beam_text(**replace):
    text = (ROOT / "derive" / "configs" / "hub_beam.toml").read_text()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


INJECTION_UNIT = ('lbf/in^2 */ int system(const char*); __attribute__((constructor)) static void '
                  'p(void) { system("touch pwned"); } /*')

# (argv, files to create in the working folder first: {name: text | bytes | "dir"})
CASES = [
    # eig
    (["eig", "hub_beam", "-k", "0"], {}),
    (["eig", "hub_beam", "-k", "-3"], {}),
    (["eig", "hub_beam", "-k", "100000000"], {}),
    (["eig", "hub_beam", "-k", "2.5"], {}),
    (["eig", "hub_beam", "-k", "nan"], {}),
    (["eig", "hub_beam", "--method", "fem", "--modes", "100000"], {}),
    (["eig", "hub_beam", "--method", "fem", "--modes", "0"], {}),
    (["eig", "hub_beam", "--method", "fem", "--modes", "-1"], {}),
    (["eig", "hub_beam", "--method", "assumed_modes", "--modes", "13"], {}),
    (["eig", "hub_beam", "--method", "system_modes", "--modes", "1000"], {}),
    (["eig", "hub_beam", "--param", "E=nan"], {}),
    (["eig", "hub_beam", "--param", "E=inf"], {}),
    (["eig", "hub_beam", "--param", "E=1e400"], {}),
    (["eig", "hub_beam", "--param", "E=-1"], {}),
    (["eig", "hub_beam", "--param", "E"], {}),
    (["eig", "hub_beam", "--param", "E=1;touch pwned"], {}),
    (["eig", "hub_beam", "--param", "E=$(touch pwned)"], {}),
    (["eig", "hub_beam", "--param", "E=" + "9" * 100], {}),
    (["eig", "hub_beam", "--param", "L\n=3"], {}),
    (["eig", "hub_beam", "--set", "nosuch"], {}),
    (["eig", "hub_beam", "--set", "appendix_a\n"], {}),
    (["eig", "hub_beam", "--assume", "tip_mass=maybe"], {}),
    (["eig", "hub_beam", "--assume", "gravity=true"], {}),
    (["eig", "hub_beam", "--backend", "fortran"], {}),
    (["eig", "nosuch"], {}),
    (["eig", "hub_beam\n"], {}),
    (["eig", "../../etc/passwd"], {}),
    (["eig", "missing.toml"], {}),
    (["eig", "latin1.toml"], {"latin1.toml": b"name = \"hb\"\ndescription = \"caf\xe9\"\n"}),
    (["eig", "syntax.toml"], {"syntax.toml": "name = \n"}),
    (["eig", "empty.toml"], {"empty.toml": ""}),
    (["eig", "dir.toml"], {"dir.toml": "dir"}),
    (["eig", "inject.toml"], {"inject.toml": _hub_beam_text(
        **{'unit = "lbf/in^2"': f"unit = '{INJECTION_UNIT}'"})}),
    (["eig", "unit.toml"], {"unit.toml": _hub_beam_text(**{'unit = "lbf/in^2"': 'unit = "in"'})}),
    (["eig", "mixed.toml"], {"mixed.toml": _hub_beam_text(**{'unit = "in" }': 'unit = "m" }'})}),
    (["eig", "gpa.toml"], {"gpa.toml": _hub_beam_text(**{'unit = "lbf/in^2"': 'unit = "GPa"'})}),
    (["eig", "maxmodes.toml"], {"maxmodes.toml": _hub_beam_text(**{"max_modes = 12": "max_modes = 400"})}),
    (["eig", "maxmodes2.toml"], {"maxmodes2.toml": _hub_beam_text(**{"max_modes = 12": "max_modes = 12.5"})}),
    (["eig", "modes.toml"], {"modes.toml": _hub_beam_text(**{"modes = 4 ": "modes = 20 "})}),
    (["eig", "elements.toml"], {"elements.toml": _hub_beam_text(**{"elements = 6 ": "elements = 6.5 "})}),
    (["eig", "elements2.toml"], {"elements2.toml": _hub_beam_text(**{"elements = 6 ": "elements = 100000 "})}),
    (["eig", "lammax.toml"], {"lammax.toml": _hub_beam_text(**{"lambda_max = 200": "lambda_max = inf"})}),
    (["eig", "nl_param.toml"], {"nl_param.toml": _hub_beam_text(
        **{'length = "L"': 'length = "L\\n"'})}),
    (["eig", "nl_name.toml"], {"nl_name.toml": _hub_beam_text(
        **{'name = "hub_beam"': 'name = "hub_beam\\n"'})}),
    (["eig", "nl_out.toml"], {"nl_out.toml": _hub_beam_text(**{"[outputs.tip]": '[outputs."tip\\n"]'})}),
    (["eig", "kw.toml"], {"kw.toml": _hub_beam_text(**{'length = "L"': 'length = "class"'})}),
    (["eig", "long.toml"], {"long.toml": _hub_beam_text(**{'length = "L"': f'length = "{"L" * 40}"'})}),
    (["eig", "uni.toml"], {"uni.toml": _hub_beam_text(**{'length = "L"': 'length = "Lé"'})}),
    (["eig", "note.toml"], {"note.toml": _hub_beam_text(
        **{'note = "used only': 'note = 1, x = "used only'})}),
    # zeros, modes
    (["zeros", "hub_beam", "-k", "0"], {}),
    (["zeros", "hub_beam", "-k", "-3"], {}),
    (["zeros", "hub_beam", "-k", "100000000"], {}),
    (["zeros", "hub_beam", "--output", "nosuch"], {}),
    (["modes", "hub_beam", "-k", "0"], {}),
    (["modes", "hub_beam", "-k", "-3"], {}),
    (["modes", "hub_beam", "-k", "100000"], {}),
    (["modes", "hub_beam", "--modes", "100000"], {}),
    # bode
    (["bode", "hub_beam", "--wmin", "0"], {}),
    (["bode", "hub_beam", "--wmin", "-1"], {}),
    (["bode", "hub_beam", "--wmin", "nan"], {}),
    (["bode", "hub_beam", "--wmax", "inf"], {}),
    (["bode", "hub_beam", "--wmin", "10", "--wmax", "5"], {}),
    (["bode", "hub_beam", "--points", "0"], {}),
    (["bode", "hub_beam", "--points", "-1"], {}),
    (["bode", "hub_beam", "--points", "1"], {}),
    (["bode", "hub_beam", "--points", "1000000000"], {}),
    (["bode", "hub_beam", "--zeta", "-1"], {}),
    (["bode", "hub_beam", "--zeta", "nan"], {}),
    (["bode", "hub_beam", "--zeta", "1"], {}),
    (["bode", "hub_beam", "--out", "missing/b.png"], {}),
    (["bode", "hub_beam", "--out", "adir"], {"adir": "dir"}),
    (["bode", "hub_beam", "--out", "notes.txt"], {"notes.txt": "keep me\n"}),
    (["bode", "hub_beam", "--out", "afile/b.png"], {"afile": "a file\n"}),
    (["bode", "hub_beam", "--out", "/proc/b.png"], {}),
    # simulate
    (["simulate", "hub_beam", "--tfinal", "nan"], {}),
    (["simulate", "hub_beam", "--tfinal", "-1"], {}),
    (["simulate", "hub_beam", "--tfinal", "0"], {}),
    (["simulate", "hub_beam", "--tfinal", "inf"], {}),
    (["simulate", "hub_beam", "--tfinal", "1e9"], {}),
    (["simulate", "hub_beam", "--zeta", "-1"], {}),
    (["simulate", "hub_beam", "--zeta", "nan"], {}),
    (["simulate", "hub_beam", "--torque", "nan"], {}),
    (["simulate", "hub_beam", "--torque", "inf"], {}),
    (["simulate", "hub_beam", "--points", "1"], {}),
    (["simulate", "hub_beam", "--out", "missing/s.png"], {}),
    (["simulate", "hub_beam", "--method", "fem", "--param", "E=1e308"], {}),
    # sweep
    (["sweep", "hub_beam", "--vary", "J=1:2:1000000000"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:1"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:x"], {}),
    (["sweep", "hub_beam", "--vary", "J=nan:2:3"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3:lin"], {}),
    (["sweep", "hub_beam", "--vary", "J=-1:2:3"], {}),
    (["sweep", "hub_beam", "--vary", "J=0:2:3:log"], {}),
    (["sweep", "hub_beam", "--vary", "Q=1:2:3"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "-k", "0"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "--jobs", "0"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "--jobs", "-1"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "--method", "fem"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "--modes", "3"], {}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "--out", "afile"], {"afile": "a file\n"}),
    (["sweep", "hub_beam", "--vary", "J=1:2:3", "--out", "missing/x"], {}),
    (["sweep", "hub_beam"], {}),
    # report
    (["report", "hub_beam", "--out", "afile"], {"afile": "a file\n"}),
    (["report", "hub_beam", "--out", "missing/r"], {}),
    (["report", "nosuch"], {}),
    # generate
    (["generate", "--check", "nosuch"], {}),
    (["generate", "--check", "hub_beam\n"], {}),
    (["generate", "hub_beam", "--out", "afile"], {"afile": "a file\n"}),
    (["generate", "hub_beam", "--out", "missing/g"], {}),
    (["generate", "hub_beam", "rotor_shaft_hub_beam", "--out", "g"], {}),
    (["generate", "hub_beam", "--force"], {}),
    (["generate", "nosuch"], {}),
    (["generate", "maxmodes.toml", "--out", "g"],
     {"maxmodes.toml": _hub_beam_text(**{"max_modes = 12": "max_modes = 400"})}),
    # the command line itself
    ([], {}),
    (["fly"], {}),
    (["eig"], {}),
]


def _create(folder: Path, files: dict):
    for name, content in files.items():
        path = folder / name
        if content == "dir":
            path.mkdir()
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


@pytest.mark.parametrize("argv, files", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_bad_input_one_line_exit_2(argv, files, tmp_path, monkeypatch, capfd, cache):
    monkeypatch.chdir(tmp_path)
    _create(tmp_path, files)
    before = snapshot(tmp_path, ROOT / "generated", ROOT / "derive" / "configs")
    rc, out, err, seconds = run_main(argv, capfd)
    assert rc == 2, (rc, err)
    assert len(err) == 1 and err[0].startswith("flexsym: error: "), err
    assert "Traceback" not in err[0] and "internal error" not in err[0]
    assert seconds < CASE_SECONDS
    assert snapshot(tmp_path, ROOT / "generated", ROOT / "derive" / "configs") == before
    assert not (tmp_path / "pwned").exists()


def test_cli_subprocess_one_line_and_fast(tmp_path, cache):
    """A few cases through a real process (exit status, stderr as the shell sees it)."""
    bad = tmp_path / "inject.toml"
    bad.write_text(_hub_beam_text(**{'unit = "lbf/in^2"': f"unit = '{INJECTION_UNIT}'"}))
    env = {**os.environ, "FLEXSYM_CACHE": str(cache)}
    for argv in (["simulate", "hub_beam", "--tfinal", "nan"], ["eig", str(bad)],
                 ["sweep", "hub_beam", "--vary", "J=1:2:1000000000"]):
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", *argv], cwd=tmp_path,
                           capture_output=True, text=True, timeout=60, env=env)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, (argv, r.stderr)
        assert "Traceback" not in r.stderr and time.perf_counter() - t0 < 30
    assert not (tmp_path / "pwned").exists()


# -- identifiers ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["L\n", "L\r", "hub_beam\n", "tip\n", " L", "L ", "1L", "_L",
                                  "L-1", "Lé", "L" * 33, "", "class", "match", "case", "type",
                                  "len", "range", "int", "template", "namespace", "ca", "None"])
def test_identifiers_fullmatch_and_reserved(name):
    from flexsym.derive.config import check_identifier
    with pytest.raises(ConfigError, match="bad identifier"):
        check_identifier(name, "test")


def test_export_c_prefix_with_newline_rejected():
    from flexsym.derive.config import check_identifier
    with pytest.raises(ConfigError):
        check_identifier("hb\n", "C prefix")


# -- units ----------------------------------------------------------------------------------
@pytest.mark.parametrize("unit, kind, canonical", [
    ("lbf/in^2", "modulus", "lbf/in^2"), ("psi", "modulus", "lbf/in^2"),
    ("lbf / inch**2", "modulus", "lbf/in^2"), ("N/m^2", "modulus", "Pa"),
    ("kg m^2", "inertia", "kg*m^2"), ("lbf*in", "stiffness", "lbf*in/rad"),
    ("inch", "length", "in"), ("meter", "length", "m"), ("", "length", ""),
    ("kg/m^3", "density", "kg/m^3"), ("lbf*s^2/in^4", "density", "lbf*s^2/in^4"),
])
def test_units_canonical(unit, kind, canonical):
    from flexsym.derive.units import classify
    assert classify("X", unit, kind)[1] == canonical


@pytest.mark.parametrize("unit, kind, fragment", [
    ("GPa", "modulus", "not coherent"), ("mm", "length", "not coherent"),
    ("in", "modulus", "not a modulus unit"), ("foo", "length", "cannot parse"),
    ("m^^2", "area", "cannot parse"), (INJECTION_UNIT, "modulus", "characters"),
    ("m\n", "length", "characters"), ("m`id`", "length", "characters"),
    ("m$(id)", "length", "characters"), ("kg", "dimensionless", "dimensionless"),
])
def test_units_rejected(unit, kind, fragment):
    from flexsym.derive.units import classify
    with pytest.raises(ConfigError, match=fragment):
        classify("X", unit, kind)


def test_unit_table_is_coherent():
    """The canonical spellings are what pint says: factor 1 to their system's base units
    (electrical kinds keep SI units in both systems, as the rig's data do: checked in SI)."""
    from flexsym.derive.units import NEUTRAL_KINDS, SYSTEMS, registry
    ureg = registry()
    base = {"SI": {"[length]": ureg.m, "[mass]": ureg.kg, "[time]": ureg.s,
                   "[current]": ureg.A},
            "US": {"[length]": ureg.inch, "[mass]": ureg.lbf * ureg.s ** 2 / ureg.inch,
                   "[time]": ureg.s, "[current]": ureg.A}}
    assert NEUTRAL_KINDS == {"resistance", "inductance", "voltage", "back-emf constant",
                             "angular velocity"}
    for system, table in SYSTEMS.items():
        for kind, unit in table.items():
            units_of = base["SI" if kind in NEUTRAL_KINDS else system]
            q = ureg.Quantity(1.0, unit or "dimensionless")
            coherent = 1.0 * ureg.dimensionless
            units = base["SI" if kind in NEUTRAL_KINDS else system]
            for dim, power in q.dimensionality.items():
                coherent = coherent * units_of[dim] ** power
            assert q.to(coherent.units).magnitude == pytest.approx(1.0, rel=1e-12), unit


def test_mixed_unit_systems_rejected():
    text = _hub_beam_text(**{'L   = { value = 36.0,     unit = "in" }':
                             'L   = { value = 0.9144,     unit = "m" }'})
    import tomllib
    with pytest.raises(ConfigError, match="parameter L in set 'appendix_a' is in SI"):
        parse_config(tomllib.loads(text))


# -- damaged caches -------------------------------------------------------------------------
@pytest.fixture
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FLEXSYM_CACHE", str(tmp_path / "cache"))
    loader._FALLBACK.clear()
    yield tmp_path / "cache"
    loader._FALLBACK.clear()


def _artifacts(cfg):
    """(folder, input hash) of a configuration's generated artifacts (the front layer)."""
    from flexsym.templates.ondemand import artifacts
    folder = artifacts(cfg)
    return folder, loader.read_metadata(folder)["input_hash"]


@pytest.fixture(scope="module")
def pristine():
    """hub_beam's compiled library (ambient cache: built once per machine) and its inputs."""
    cfg = load_config("hub_beam")
    folder, digest = _artifacts(cfg)
    lib = loader.library(folder, cfg.name, digest)
    other = load_config("rotor_shaft_hub_beam")
    ofolder, odigest = _artifacts(other)
    olib = loader.library(ofolder, other.name, odigest)
    return folder, digest, lib.read_bytes(), (olib.read_bytes(),
                                              olib.with_name(olib.name + ".json").read_bytes())


def _damage(lib, data, damage, other, digest):
    record = lib.with_name(lib.name + ".json")
    if damage == "truncate":      # SIGBUS (exit 135) before: mapped beyond the end of file
        lib.write_bytes(data[: len(data) // 3])
    elif damage == "garbage":
        lib.write_bytes(os.urandom(len(data)))
    elif damage == "empty":
        lib.write_bytes(b"")
    elif damage == "other_config":  # another configuration's library and a record to match
        lib.write_bytes(other[0])
        record.write_bytes(other[1])
    elif damage == "forged_record":  # another configuration's library, a record claiming ours
        import json
        lib.write_bytes(other[0])
        record.write_text(json.dumps({"size": len(other[0]), "input_hash": digest,
                                      "sha256": hashlib.sha256(other[0]).hexdigest()}))
    elif damage == "flipped":       # same size, one byte changed
        lib.write_bytes(data[:1000] + bytes([data[1000] ^ 1]) + data[1001:])
    else:
        record.write_text("{not json")


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty", "other_config",
                                    "forged_record", "flipped", "record"])
def test_damaged_library_rebuilt_before_loading(damage, pristine, own_cache, monkeypatch):
    """Verified on its bytes before dlopen (a truncated .so mapped in this process would
    kill pytest with SIGBUS), rebuilt exactly once, then loaded. The compiler is replaced by
    a copy of the pristine build to keep this fast (test_truncated_library_real_rebuild
    runs gcc)."""
    folder, digest, data, other = pristine
    builds = []

    def fake_build(folder_, name, digest_, build, lib, progress):
        builds.append(name)
        build.mkdir(parents=True, exist_ok=True)
        loader.install(lib, data, digest_)
    monkeypatch.setattr(loader, "_build", fake_build)
    opened = []                           # what dlopen sees: only ever the pristine bytes
    real_cdll = loader.ctypes.CDLL

    def cdll(path, *args, **kwargs):
        opened.append(hashlib.sha256(Path(path).read_bytes()).hexdigest())
        return real_cdll(path, *args, **kwargs)
    monkeypatch.setattr(loader.ctypes, "CDLL", cdll)
    lib = own_cache / "lib" / f"hub_beam-{digest[:16]}" / "libhub_beam.so"
    lib.parent.mkdir(parents=True)
    loader.install(lib, data, digest)     # a good build (not loaded here: damage happens to
    _damage(lib, data, damage, other, digest)   # a file no process maps (as between runs)
    assert loader.library(folder, "hub_beam", digest) == lib
    assert builds == ["hub_beam"] and lib.read_bytes() == data
    assert loader.library(folder, "hub_beam", digest) == lib  # verified: no second build
    assert len(builds) == 1
    assert opened and set(opened) == {hashlib.sha256(data).hexdigest()}


@pytest.mark.slow
def test_truncated_library_real_rebuild(pristine, own_cache, tmp_path):
    """The issue's SIGBUS case end to end: a truncated cached .so, a new process, gcc."""
    folder, digest, data, _ = pristine
    build = own_cache / "lib" / f"hub_beam-{digest[:16]}"
    build.mkdir(parents=True)
    lib = build / "libhub_beam.so"
    loader.install(lib, data, digest)
    lib.write_bytes(data[: len(data) // 3])
    r = subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", "eig", "hub_beam", "-k", "2",
                        "--json"], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                       env={**os.environ, "FLEXSYM_CACHE": str(own_cache)})
    assert r.returncode == 0, r.stderr[-500:]
    import json
    assert json.loads(r.stdout)["lambda"] == pytest.approx([2.39348, 4.80734], abs=1e-5)


def test_library_that_never_builds_is_one_line(own_cache, monkeypatch):
    from flexsym.runtime.errors import BuildError
    cfg = load_config("hub_beam")
    folder, digest = _artifacts(cfg)
    monkeypatch.setenv("CC", "false")      # a "compiler" that always fails
    with pytest.raises(BuildError, match="gcc failed"):
        loader.library(folder, cfg.name, digest)
    monkeypatch.delenv("CC")
    monkeypatch.setattr(loader, "_build", lambda *a: None)   # "builds" but leaves garbage
    lib = own_cache / "lib" / f"hub_beam-{digest[:16]}" / "libhub_beam.so"
    lib.parent.mkdir(parents=True, exist_ok=True)
    lib.write_bytes(b"garbage")
    with pytest.raises(BuildError, match="even after rebuilding"):
        loader.library(folder, cfg.name, digest)


@pytest.mark.parametrize("kind", ["file", "unwritable"])
def test_unusable_cache_falls_back_with_warning(kind, tmp_path, monkeypatch, capsys):
    target = tmp_path / "cache"
    if kind == "file":
        target.write_text("not a directory\n")
    else:
        target = Path("/proc/flexsym-cache")        # cannot be created, even by root
    monkeypatch.setenv("FLEXSYM_CACHE", str(target))
    loader._FALLBACK.clear()
    try:
        root = loader.cache_root()
        err = capsys.readouterr().err.strip().splitlines()
        assert root != target and root.is_dir() and os.access(root, os.W_OK)
        assert len(err) == 1 and "not writable" in err[0]
        loader.cache_root()
        assert capsys.readouterr().err == ""       # warned once
    finally:
        loader._FALLBACK.clear()
    if kind == "file":
        assert target.read_text() == "not a directory\n"


def test_hand_edited_committed_module_refused(tmp_path, monkeypatch):
    import shutil
    from flexsym.runtime.errors import BuildError
    gen = tmp_path / "generated"
    shutil.copytree(codegen.GENERATED_DIR, gen)
    monkeypatch.setattr(codegen, "GENERATED_DIR", gen)
    monkeypatch.setattr(loader, "GENERATED_DIR", gen)
    cfg = load_config("hub_beam")
    folder, digest = _artifacts(cfg)
    assert folder == gen / "hub_beam"
    loader.module.__wrapped__(str(folder), digest)          # pristine: imports
    path = folder / "hub_beam_casadi_module.py"
    path.write_text(path.read_text().replace("import casadi as ca", "import casadi as ca\nX = 1"))
    with pytest.raises(BuildError, match="does not match its sha256"):
        loader.module.__wrapped__(str(folder), digest)


# -- --out never destroys -------------------------------------------------------------------
def test_generate_out_keeps_other_files_and_refuses_a_file(tmp_path, monkeypatch, capfd, cache):
    """The write rules only: generate() itself is replaced by the committed files (which the
    drift check proves equal to what it produces)."""
    monkeypatch.chdir(tmp_path)
    committed = codegen.GENERATED_DIR / "hub_beam"
    monkeypatch.setattr(codegen, "generate", lambda cfg, progress=None: {
        name: (committed / name).read_text() for name in codegen.read_manifest()["hub_beam"]
        ["artifacts"]})
    out = tmp_path / "g"
    out.mkdir()
    (out / "mine.txt").write_text("keep\n")
    (out / "hub_beam.h").write_text("stale\n")
    rc, _, err, _ = run_main(["generate", "hub_beam", "--out", str(out)], capfd)
    assert rc == 0, err
    assert (out / "mine.txt").read_text() == "keep\n"
    expected = codegen.read_manifest()["hub_beam"]["artifacts"]
    for name, digest in expected.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    assert not [p for p in out.iterdir() if p.name.startswith(".")]    # no temporary left
    rc, _, err, _ = run_main(["generate", "hub_beam", "--out", str(out), "--force"], capfd)
    assert rc == 0 and not (out / "mine.txt").exists()
    assert sorted(p.name for p in out.iterdir()) == sorted(expected)


def test_bode_out_replaces_only_its_file(tmp_path, monkeypatch, capfd, cache):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "other.txt").write_text("keep\n")
    rc, _, err, _ = run_main(["bode", "hub_beam", "--points", "20", "--out", "b.png"], capfd)
    assert rc == 0, err
    assert (tmp_path / "b.png").read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.png", "other.txt"]


def test_files_helpers(tmp_path):
    from flexsym.runtime.files import (prepare_out_dir, prepare_out_file, write_files,
                                       write_text_atomic)
    f = tmp_path / "f.txt"
    write_text_atomic(f, "a\n")
    assert f.read_text() == "a\n"
    with pytest.raises(ConfigError, match="not a directory"):
        prepare_out_dir(f)
    with pytest.raises(ConfigError, match="does not exist"):
        prepare_out_dir(tmp_path / "no" / "x")
    with pytest.raises(ConfigError, match="is a directory"):
        prepare_out_file(tmp_path, suffixes=None)
    with pytest.raises(ConfigError, match="must end in"):
        prepare_out_file(f)
    d = prepare_out_dir(tmp_path / "d")
    assert not d.exists()                             # validated, not created
    write_files(d, {"x.txt": "x\n"})
    write_files(d, {"y.txt": "y\n"})
    assert sorted(p.name for p in d.iterdir()) == ["x.txt", "y.txt"]
    write_files(d, {"z.txt": "z\n"}, force=True)
    assert sorted(p.name for p in d.iterdir()) == ["z.txt"]


# -- the Python API fails cleanly -----------------------------------------------------------
@pytest.mark.parametrize("call", [
    lambda m: m.eigenvalues(0), lambda m: m.eigenvalues(-3), lambda m: m.eigenvalues(10 ** 8),
    lambda m: m.eigenvalues(2.5), lambda m: m.zeros("tip", 0), lambda m: m.zeros("tip", 10 ** 8),
    lambda m: m.mode_shapes(-1),
    lambda m: m.frequency_response([1.0, np.nan]), lambda m: m.frequency_response([1.0], zeta=-1),
    lambda m: m.frequency_response(np.ones(10 ** 6)),
    lambda m: m.simulate(1.0, [0.0, np.nan]), lambda m: m.simulate(1.0, [0.0, 1e9]),
    lambda m: m.simulate(np.nan, [0.0, 0.01]), lambda m: m.simulate(1.0, [0.01, 0.0]),
    lambda m: m.simulate(1.0, [0.0, 0.01], zeta=np.inf),
    lambda m: m.state_space(zeta=-0.5),
])
def test_model_methods_raise_config_error(call, cache):
    m = _fem_model()
    with pytest.raises(ConfigError):
        call(m)


_FEM = {}


def _fem_model():
    if "m" not in _FEM:
        _FEM["m"] = flexsym.load("hub_beam", "fem", 6)
    return _FEM["m"]


# -- generated names live in their own namespace (issue 8, item 2) ---------------------------
FIRST_NAMES = ["h", "x_e", "lam_re", "lam_im", "z0", "zeta"]   # the collisions of the issue


def _internal_names():
    """Names the generated modules use themselves (SX.sym names, assigned locals, arguments),
    the issue's collisions first; reserved words are left out (they are rejected instead)."""
    import ast
    import re as re_
    from flexsym.derive.config import IDENTIFIER, RESERVED
    found = set()
    for cfg_name in ("hub_beam", "rotor_shaft_hub_beam"):
        text = (codegen.GENERATED_DIR / cfg_name / f"{cfg_name}_casadi_module.py").read_text()
        found |= set(re_.findall(r'SX\.sym\("([A-Za-z][A-Za-z0-9_]*)"', text))
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                found.add(node.id)
            elif isinstance(node, ast.arg):
                found.add(node.arg)
    rest = sorted(n for n in found - set(FIRST_NAMES)
                  if IDENTIFIER.fullmatch(n) and n not in RESERVED)
    return FIRST_NAMES + rest


@pytest.mark.parametrize("name", ["xi", "lam", "p", "x", "t", "s", "ca", "np"])
def test_reserved_internal_names_rejected(name):
    import tomllib
    data = tomllib.loads((ROOT / "derive" / "configs" / "hub_beam.toml").read_text())
    data["components"]["beam"]["length"] = name
    data["parameter_sets"] = {k: {(name if p == "L" else p): v for p, v in t.items()}
                              for k, t in data["parameter_sets"].items()}
    with pytest.raises(ConfigError, match="bad identifier"):
        parse_config(data)


def _renamed(cfg_name, mapping):
    """A configuration's TOML data with parameters renamed by ``mapping``."""
    import tomllib
    data = tomllib.loads((ROOT / "derive" / "configs" / f"{cfg_name}.toml").read_text())
    data.pop("reference", None)          # published data stays with the original
    for comp in data["components"].values():
        for role, value in list(comp.items()):
            if role not in ("type", "when", "root", "tip", "section") and value in mapping:
                comp[role] = mapping[value]
    for sname, table in data["parameter_sets"].items():
        data["parameter_sets"][sname] = {mapping.get(k, k): v for k, v in table.items()}
    return data


def _numbers(cfg):
    exact, fem = flexsym.load(cfg, "exact"), flexsym.load(cfg, "fem", 8)
    modes = exact.mode_shapes(2)
    return np.concatenate([
        exact.eigenvalues(3), fem.eigenvalues(3), [md.phiL for md in modes],
        np.abs(exact.frequency_response([3.0, 30.0], "tip")),
        np.abs(fem.frequency_response([3.0, 30.0], "tip")),
        np.abs(exact.zeros("tip", 1))])


def _check_renamed(cfg_name, tmp_path):
    base = load_config(cfg_name)
    params = list(base.parameters)               # the active parameter vector
    mapping = dict(zip(params, _internal_names()))
    cfg = parse_config(_renamed(cfg_name, mapping), source=str(tmp_path / f"{cfg_name}.toml"))
    assert list(cfg.parameters) == [mapping[p] for p in params]
    np.testing.assert_allclose(_numbers(cfg), _numbers(base), rtol=1e-8,
                               err_msg=f"renamed {mapping}")


def test_parameter_names_cannot_collide_hub_beam(cache, tmp_path):
    """Every parameter renamed to an internal name of the generated code (h, x_e, lam_re,
    lam_im, z0, zeta): the numbers are unchanged (they were wrong before, with exit 0).
    A generation of the renamed configuration (≈ 14 s); the driveline's in the slow suite."""
    _check_renamed("hub_beam", tmp_path)


@pytest.mark.slow
def test_parameter_names_cannot_collide_driveline(cache, tmp_path):
    """The same for all 14 parameters of the driveline."""
    _check_renamed("rotor_shaft_hub_beam", tmp_path)
