"""Parameter studies at scale: the same numbers on every engine (this process, local processes,
a Dask cluster of scheduler + worker processes), per-point status, Parquet, Monte Carlo."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from flexsym.runtime.cli import main

CFG = "rotor_shaft_hub_beam"
SWEEP = ["sweep", CFG, "--set", "figures", "--vary", "R_a=0.1:10:12:log", "-k", "3"]
DASK = Path(sys.executable).with_name("dask")


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    """``dask scheduler`` + one ``dask worker`` as local processes on 127.0.0.1 (free ports
    chosen by the scheduler, address read from its scheduler file); torn down afterwards."""
    d = tmp_path_factory.mktemp("dask")
    sf = d / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__LOGGING__DISTRIBUTED="error")
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--dashboard-address", "127.0.0.1:0", "--scheduler-file", str(sf)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        for _ in range(200):
            if sf.is_file() and sf.stat().st_size:
                break
            time.sleep(0.05)
        address = json.loads(sf.read_text())["address"]
        procs.append(subprocess.Popen(
            [str(DASK), "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
             "--local-directory", str(d)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            env=env))
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(3)
            except subprocess.TimeoutExpired:
                p.kill()


def test_dask_cluster_sweep_is_bit_identical_to_the_local_run(tmp_path, dask_cluster):
    """A running cluster (scheduler + worker processes) gives the local run's files exactly,
    and its worker never imports SymPy nor derive/ (jinja2 comes with distributed; it loads the compiled model from generated/)."""
    assert main(SWEEP + ["--scheduler", "local", "--out", str(tmp_path / "local"),
                         "--format", "parquet"]) == 0
    assert main(SWEEP + ["--scheduler", f"dask:{dask_cluster}", "--out", str(tmp_path / "dask"),
                         "--format", "parquet"]) == 0
    local, remote = tmp_path / "local", tmp_path / "dask"
    assert (local / "sweep.csv").read_bytes() == (remote / "sweep.csv").read_bytes()
    import pyarrow.parquet as pq
    a, b = pq.read_table(local / "sweep.parquet"), pq.read_table(remote / "sweep.parquet")
    assert a.equals(b)
    for name in a.column_names[:-1]:            # every float64 bit, not just the printed digits
        assert np.array_equal(a[name].to_numpy().view(np.int64), b[name].to_numpy().view(np.int64))
    from distributed import Client
    with Client(dask_cluster, timeout="5s") as client:
        loaded = client.run(lambda: sorted(k for k in ("sympy", "flexsym.derive",
                                                       "flexsym.templates",
                                                       "flexsym.runtime.model") if k in sys.modules))
    assert list(loaded.values()) == [["flexsym.runtime.model"]]


def test_engines_agree_bit_for_bit_and_chunks_cover_every_point():
    from flexsym.runtime.sweep import chunks, sweep
    base = {"R_a": 1.0, "R_c": 1000.0, "R_d": 1000.0, "R_e": 0.0, "R_f": 0.0, "r_bar": 0.001}
    vals = np.logspace(-2, 2, 9)
    runs = [sweep(CFG, "R_b", vals, base, k=3, jobs=2, progress=False, scheduler=s)
            for s in ("local", "processes")]
    for attr in ("sorted", "tracked", "mac"):
        assert np.array_equal(getattr(runs[0], attr), getattr(runs[1], attr))
    assert list(runs[0].status) == ["converged"] * 9
    P = np.arange(1000.0).reshape(500, 2)
    parts = chunks(P, 2)
    assert 1 < len(parts) < 500 and np.array_equal(np.concatenate(parts), P)


def test_grid_of_two_parameters_tracks_along_the_last(tmp_path):
    assert main(["sweep", CFG, "--set", "figures", "--vary", "R_a=0.1:10:3:log",
                 "--vary", "R_b=0.1:10:4:log", "-k", "2", "--scheduler", "local",
                 "--out", str(tmp_path), "--format", "parquet"]) == 0
    import pyarrow.parquet as pq
    t = pq.read_table(tmp_path / "sweep.parquet").to_pydict()
    assert list(t)[:4] == ["R_a", "R_b", "lambda_1", "lambda_2"] and list(t)[-1] == "status"
    assert len(t["R_a"]) == 12 and t["R_a"][:4] == [t["R_a"][0]] * 4      # R_b fastest
    assert set(t["status"]) == {"converged"}
    assert [t["mac_1"][i] for i in (0, 4, 8)] == [1.0, 1.0, 1.0]           # each line starts anew
    import flexsym
    m = flexsym.load(CFG)
    one = m.eigenvalues(2, m.resolve_parameters("figures", {"R_a": t["R_a"][5], "R_b": t["R_b"][5]}))
    assert np.array_equal(one, [t["lambda_1"][5], t["lambda_2"][5]])


def test_status_says_fewer_roots_instead_of_a_silent_nan():
    import flexsym
    from flexsym.runtime.sweep_tasks import FAILED, FEWER, point_status
    m = flexsym.load("hub_beam")
    P = np.array([m.params(), m.params()])
    roots, found = m.eigenvalues_batch(P, 5, lam_max=6.0, strict=False)   # λ₃ ≈ 7.9 > 6
    assert list(found) == [2, 2]
    assert list(point_status(roots, found, 5)) == [FEWER, FEWER]
    assert point_status(np.array([[np.nan, 1.0]]), np.array([2]), 2)[0] == FAILED
    assert point_status(np.zeros((1, 2)), np.array([-1]), 2)[0] == FAILED


MC = ["sweep", "hub_beam", "--sample", "64", "--dist", "E=normal:3e7:2%,rho=lognormal:7.25e-4:1%",
      "--seed", "7", "-k", "2", "--scheduler", "local"]


def test_monte_carlo_with_a_seed_is_reproducible_and_its_statistics_are_the_samples(tmp_path):
    assert main(MC + ["--out", str(tmp_path / "a")]) == 0
    assert main(MC + ["--out", str(tmp_path / "b"), "--jobs", "2", "--scheduler", "processes"]) == 0
    a, b = tmp_path / "a", tmp_path / "b"
    for f in ("sweep.csv", "summary.json"):
        assert (a / f).read_bytes() == (b / f).read_bytes()
    doc = json.loads((a / "summary.json").read_text())
    rows = np.genfromtxt(a / "sweep.csv", delimiter=",", names=True, dtype=None, encoding=None)
    lam1 = rows["lambda_1"]
    s = doc["statistics"]["lambda"]["lambda_1"]
    assert s["n"] == 64 and s["mean"] == pytest.approx(lam1.mean(), rel=1e-11)
    assert s["q50"] == pytest.approx(np.median(lam1), rel=1e-11)
    # f₁ = √(EI/ρA) λ₁²/(2π L²) ≈ 8.9 Hz at the set's values; ±2 % in E moves it ±1 %
    f1 = doc["statistics"]["frequency_hz"]["f_1"]
    assert 8.0 < f1["q05"] < f1["q50"] < f1["q95"] < 10.0
    assert (a / "sweep.png").stat().st_size > 5000
    from flexsym.runtime.montecarlo import parse_dists, sample
    d = parse_dists([MC[5]])
    assert np.allclose(sample(d, 64, seed=7)[:, 0], rows["E"], rtol=1e-9)
    assert not np.allclose(sample(d, 64, seed=8)[:, 0], rows["E"], rtol=1e-3)


def test_distributions_and_latin_hypercube():
    from flexsym.runtime.montecarlo import parse_dists, sample
    d = parse_dists(["E=normal:3e7:2%", "x=uniform:10:5%,y=lognormal:2:0.1"])
    assert (d[0].a, d[0].b) == (3e7, 6e5) and (d[1].a, d[1].b) == (9.5, 10.5)
    X = sample(d, 4000, seed=1)
    assert X[:, 0].std() == pytest.approx(6e5, rel=0.05)
    assert 9.5 <= X[:, 1].min() and X[:, 1].max() <= 10.5
    assert np.median(X[:, 2]) == pytest.approx(2.0, rel=0.02)
    L = sample(d[1:2], 10, seed=1, lhs=True)[:, 0]
    # Latin hypercube: exactly one sample in each of the 10 equal-probability strata
    assert sorted(np.floor((L - 9.5) / 0.1).astype(int)) == list(range(10))
    assert np.array_equal(sample(d, 5, seed=2, lhs=True), sample(d, 5, seed=2, lhs=True))


@pytest.mark.parametrize("extra", [
    ["--sample", "0", "--dist", "E=normal:3e7:2%"],
    ["--sample", "-3", "--dist", "E=normal:3e7:2%"],
    ["--sample", "10", "--dist", "E=gauss:3e7:2%"],
    ["--sample", "10", "--dist", "E=normal:3e7"],
    ["--sample", "10", "--dist", "E=normal:3e7:-1"],
    ["--sample", "10", "--dist", "Q=normal:1:1"],
    ["--sample", "10"],
    ["--vary", "J=1:2:3", "--scheduler", "dask:tcp://127.0.0.1:9"],
    ["--vary", "J=1:2:3", "--scheduler", "spark"],
    ["--vary", "J=1:2:3", "--sample", "4", "--dist", "E=normal:3e7:2%"],
])
def test_bad_study_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, extra):
    out = tmp_path / "out"
    t0 = time.perf_counter()
    assert main(["sweep", "hub_beam", "--out", str(out)] + extra) == 2
    assert time.perf_counter() - t0 < 8.0
    err = capsys.readouterr().err.strip()
    assert err.startswith("flexsym: error:") and "\n" not in err
    assert not out.exists()


def test_monte_carlo_of_closed_loop_damping_under_a_fixed_controller(capsys):
    """pd gains designed at the nominal point and held: a stiffer beam (E +10 %) raises ω₁
    while the rate gain stays, so the first mode's closed-loop damping changes; every sample
    is stable and the nominal-point damping lies inside the sample's range."""
    assert main(["sweep", "hub_beam", "--sample", "6", "--dist", "E=uniform:3e7:10%",
                 "--controller", "pd", "-k", "2", "--scheduler", "local", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["stable"] == 6 and set(doc["gains"]) == {"kp", "kd"}
    z = doc["statistics"]["closed_loop_damping"]
    assert 0 < z["zeta_cl_2"]["min"] < z["zeta_cl_2"]["max"] < 1
    import flexsym
    from flexsym.runtime.control import closed_loop, design, flexible_damping, load_controller
    from flexsym.runtime.control import make_plant
    m = flexsym.load("hub_beam", "assumed_modes")
    ctrl = load_controller("pd", {})
    plant = make_plant(m, m.params(), 0.01, ctrl.input, ctrl.regulator)
    real = design(ctrl, plant).realize()
    z0 = flexible_damping(plant, closed_loop(plant, real), 1)[0]
    assert z["zeta_cl_1"]["min"] < z0 < z["zeta_cl_1"]["max"]
    # the margins of every sample (loop broken at the plant input) bracket the nominal ones
    from flexsym.runtime.control.closed_loop import margins
    m0 = margins(plant, real)
    mg = doc["statistics"]["margins"]
    assert mg["min_return_difference"]["n"] == 6
    assert (mg["min_return_difference"]["min"] <= m0["min_return_difference"]
            <= mg["min_return_difference"]["max"])
    assert 0 < mg["phase_margin_deg"]["min"] <= mg["phase_margin_deg"]["max"] < 180
