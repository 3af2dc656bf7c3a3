"""C export: strict C99 build, harness replay to 1e-10, sanitizers, determinism, Cortex-M4F."""
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

import flexsym
from flexsym.runtime.errors import ConfigError
from flexsym.runtime import control as C
from flexsym.runtime.control import export as E
from flexsym.runtime.cli import main

STRICT = "-std=c99 -O2 -Wall -Wextra -Werror -pedantic"
ARM = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-O2", "-c"]


@pytest.fixture(scope="module")
def plant():
    return C.make_plant(flexsym.load("hub_beam", "assumed_modes", 4), zeta=0.01)


@pytest.fixture(scope="module")
def exported(plant, tmp_path_factory):
    """lqg (4 modes, observer) and a saturating pid with clamping, with the HIL plant."""
    out = {}
    for name, ov in (("lqg", {"u_max": 20.0}), ("pid", {"u_max": 5.0})):
        d = C.design(name, plant, ov)
        out[name] = E.export(d, tmp_path_factory.mktemp(name), steps=300)
    return out


def _make(folder, *targets, **env):
    r = subprocess.run(["make", "-s", *targets, *[f"{k}={v}" for k, v in env.items()]],
                       cwd=folder, capture_output=True, text=True)
    return r


@pytest.mark.parametrize("name", ["lqg", "pid"])
def test_make_check_strict(exported, name):
    res = exported[name]
    r = _make(res["dir"], "check", CFLAGS=STRICT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "OK" in r.stdout and "closed loop with plant" in r.stdout
    assert os.path.isfile(os.path.join(res["dir"], f"lib{res['prefix']}.a"))
    errs = [float(x) for x in re.findall(r"max relative error ([0-9.e+-]+)", r.stdout)]
    assert len(errs) == 2 and max(errs) <= 1e-10


def test_pid_harness_exercises_saturation_and_clamping(exported):
    traj = exported["pid"]["trajectory"]
    assert np.mean(traj.u != traj.v) > 0.1
    src = open(os.path.join(exported["pid"]["dir"], f"{exported['pid']['prefix']}_controller.c")).read()
    assert "clamping anti-windup" in src and "U_MAX" in src


def test_harness_detects_mismatch(exported, tmp_path):
    """Perturb one recorded torque by 1e-9 (relative): the harness must fail."""
    src = exported["lqg"]["dir"]
    dst = tmp_path / "tampered"
    shutil.copytree(src, dst)
    check = (dst / "check.c").read_text()
    marker = re.search(r"static const \w+ ref_u\[STEPS\] = \{\n", check)
    head, tail = check[:marker.end()], check[marker.end():]
    first, rest = tail.split(",", 1)
    v = float(first.strip())
    tail = f"    {v * (1 + 1e-9) + 1e-9!r}," + rest
    (dst / "check.c").write_text(head + tail)
    r = _make(dst, "check", CFLAGS=STRICT)
    assert r.returncode != 0 and "MISMATCH" in r.stdout


def test_sanitizers(exported, tmp_path):
    cc = shutil.which("gcc") or shutil.which("cc")
    res = exported["lqg"]
    d = res["dir"]
    exe = tmp_path / "check_asan"
    flags = STRICT.replace("-O2", "-O1").split() + ["-g", "-fsanitize=address,undefined",
                                                     "-fno-omit-frame-pointer",
                                                     "-fno-sanitize-recover=all"]
    srcs = [os.path.join(d, f) for f in os.listdir(d) if f.endswith(".c")]
    r = subprocess.run([cc, *flags, "-o", str(exe), *sorted(srcs), "-lm"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(exe)], capture_output=True, text=True,
                       env={**os.environ, "ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
                            "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"})
    assert r.returncode == 0, r.stdout + r.stderr
    assert "runtime error" not in r.stderr and "OK" in r.stdout


def test_deterministic_and_self_contained(plant, exported, tmp_path):
    d = C.design("lqg", plant, {"u_max": 20.0})
    again = E.export(d, tmp_path / "again", steps=300)
    for f in exported["lqg"]["files"]:
        a = open(os.path.join(exported["lqg"]["dir"], f), "rb").read()
        b = open(os.path.join(again["dir"], f), "rb").read()
        assert a == b, f
    res = exported["lqg"]
    p = res["prefix"]
    assert set(res["files"]) == {f"{p}_controller.h", f"{p}_controller.c", f"{p}_plant.h",
                                 f"{p}_plant.c", "check.c", "Makefile", "CMakeLists.txt",
                                 "README.md"}
    lib_src = "".join(open(os.path.join(res["dir"], f)).read()
                      for f in res["files"] if f.endswith(".c") and f != "check.c")
    assert "malloc" not in lib_src and "#include <" not in lib_src
    hdr = open(os.path.join(res["dir"], f"{p}_controller.h")).read()
    assert f"#define {p.upper()}_NX 10" in hdr and f"#define {p.upper()}_TS 0.001" in hdr
    assert "[rad]" in hdr and "[in]" in hdr and "lbf*in" in hdr
    # every external symbol of the library is prefixed
    r = subprocess.run(["nm", "-g", "--defined-only", os.path.join(res["dir"], f"lib{p}.a")],
                       capture_output=True, text=True)
    syms = [ln.split()[-1] for ln in r.stdout.splitlines() if len(ln.split()) == 3]
    assert syms and all(s.startswith(p + "_") for s in syms), syms


def test_arm_cortex_m4f_cross_compile(exported, tmp_path):
    gcc = shutil.which("arm-none-eabi-gcc")
    if gcc is None:
        msg = ("arm-none-eabi-gcc not found: apt-get install -y gcc-arm-none-eabi "
               "(.ci/run installs it)")
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    res = exported["lqg"]
    p = res["prefix"]
    obj = tmp_path / "ctrl.o"
    r = subprocess.run([gcc, *STRICT.split(), *ARM, "-o", str(obj),
                        os.path.join(res["dir"], f"{p}_controller.c")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run(["arm-none-eabi-size", str(obj)], capture_output=True, text=True)
    text, data, bss = (int(v) for v in r.stdout.splitlines()[1].split()[:3])
    print(f"cortex-m4f {p}_controller.o: text {text} B, data {data} B, bss {bss} B")
    assert data == 0 and bss == 0                     # no mutable globals: state is the caller's
    assert 10 * 10 * 8 < text < 16384                 # holds Ac (10x10 doubles), small code


def test_cmake_build(exported, tmp_path):
    if shutil.which("cmake") is None:
        pytest.skip("cmake not installed")
    src = exported["pid"]["dir"]
    b = tmp_path / "build"
    for cmd in (["cmake", "-S", src, "-B", str(b), "-DCMAKE_BUILD_TYPE=Release"],
                ["cmake", "--build", str(b)],
                ["ctest", "--test-dir", str(b), "--output-on-failure"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr


def test_bad_prefix(plant, tmp_path):
    d = C.design("pd", plant)
    for bad in ("1abc", "a-b", "int", "x" * 40):
        with pytest.raises(ConfigError, match="bad identifier"):
            E.export(d, tmp_path, prefix=bad)


def test_cli_export_c(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["export-c", "hub_beam", "--controller", "pd_tip", "--out", str(out),
                 "--prefix", "hb", "--no-plant", "--steps", "50"]) == 0
    assert "prefix hb" in capsys.readouterr().out
    assert (out / "hb_controller.c").is_file()
    assert not (out / "hb_plant.c").exists()
    r = _make(out, "check", CFLAGS=STRICT)
    assert r.returncode == 0 and "closed loop" not in r.stdout, r.stdout + r.stderr


def test_single_precision_export(plant, tmp_path):
    """float arithmetic: the harness replays a float32 emulation bit for bit; on the Cortex-M4F
    no soft-float double routine is referenced."""
    d = C.design("pid", plant, {"u_max": 5.0})
    res = E.export(d, tmp_path / "s", prefix="hbs", steps=300, precision="single")
    r = _make(res["dir"], "check", CFLAGS=STRICT + " -Wdouble-promotion")
    assert r.returncode == 0, r.stdout + r.stderr
    replay = float(re.findall(r"max relative error ([0-9.e+-]+)", r.stdout)[0])
    assert replay == 0.0
    assert "typedef float hbs_real;" in open(os.path.join(res["dir"], "hbs_controller.h")).read()
    traj = res["trajectory"]
    assert np.mean(traj.u != traj.v) > 0.1             # saturation and clamping exercised
    ref = C.simulate_discrete(plant, d.realize(), traj.r, exact_order=True)
    assert np.max(np.abs(traj.u - ref.u)) < 1e-4 * np.max(np.abs(ref.u))   # float vs double
    gcc = shutil.which("arm-none-eabi-gcc")
    if gcc is None:
        if os.environ.get("CI"):
            pytest.fail("arm-none-eabi-gcc not found (apt-get install -y gcc-arm-none-eabi)")
        pytest.skip("arm-none-eabi-gcc not found")
    obj = tmp_path / "s.o"
    r = subprocess.run([gcc, *STRICT.split(), "-Wdouble-promotion", *ARM, "-o", str(obj),
                        os.path.join(res["dir"], "hbs_controller.c")], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    und = subprocess.run(["arm-none-eabi-nm", "-u", str(obj)], capture_output=True,
                         text=True).stdout
    assert "__aeabi_d" not in und, und


def test_harness_closed_loop_half_detects_mismatch(exported, tmp_path):
    """Perturb one recorded closed-loop *output* (ref_y, compared only by the plant-in-the-loop
    half against TOL_CL): the harness must fail there, with the replay half still passing."""
    dst = tmp_path / "tampered_y"
    shutil.copytree(exported["lqg"]["dir"], dst)
    check = (dst / "check.c").read_text()
    marker = re.search(r"static const double ref_y\[STEPS\]\[\d+\] = \{\n", check)
    head, tail = check[:marker.end()], check[marker.end():]
    rows = tail.split("\n")
    k = 150                          # mid-trajectory: the tip is moving
    vals = rows[k].strip().strip("{},").split(", ")
    vals[-1] = repr(float(vals[-1]) * (1 + 1e-8) + 1e-9)
    rows[k] = "    { " + ", ".join(vals) + " },"
    (dst / "check.c").write_text(head + "\n".join(rows))
    r = _make(dst, "check", CFLAGS=STRICT)
    assert r.returncode != 0 and "MISMATCH" in r.stdout
    replay = re.search(r"controller replay: .* max relative error ([0-9.e+-]+)", r.stdout)
    closed = re.search(r"closed loop with plant: .* max relative error ([0-9.e+-]+)", r.stdout)
    assert float(replay.group(1)) <= 1e-10 < float(closed.group(1))


@pytest.mark.slow       # a variant generated for this case alone (≈ 12 s); exports: above
@pytest.mark.parametrize("method,n,controller", [("fem", 6, "pd"), ("assumed_modes", 4, "lqg")])
def test_export_c_on_a_stiffened_free_hub_plant(tmp_path, capsys, method, n, controller):
    """Issue 10: a controller preset exported on spinup_beam with centrifugal stiffening and the
    hub free under the torque (prescribed_hub = false): strict C99 build, the controller replay
    and the closed loop with the exported (stiffened) plant to 1e-10."""
    out = tmp_path / "c"
    assert main(["export-c", "spinup_beam", "--assume", "prescribed_hub=false", "--assume",
                 "centrifugal_stiffening=true", "--method", method, "--modes", str(n),
                 "--controller", controller, "--out", str(out), "--prefix", "sb",
                 "--steps", "200"]) == 0
    capsys.readouterr()
    r = _make(out, "check", CFLAGS=STRICT)
    assert r.returncode == 0, r.stdout + r.stderr
    errs = [float(x) for x in re.findall(r"max relative error ([0-9.e+-]+)", r.stdout)]
    assert "closed loop with plant" in r.stdout and len(errs) == 2 and max(errs) <= 1e-10
