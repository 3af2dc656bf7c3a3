"""Benchmark: a 2-D (R_a, R_b) eigenvalue grid of the rotor–shaft–hub–beam driveline.

    python bench/bench_sweep.py [--quick] [--baseline-points N] [--no-generate]

Grid: R_a, R_b = logspace(-2, 2, 200) each (``--quick``: 20 each), R_c = R_d = 1000,
r̄ = 0.001, R_e = R_f = 0; first 5 eigenvalues λ at every point.

Compiled path: ``grid_sweep`` → ``Model.eigenvalues_batch`` (generated C root finder).

Baseline: ``sympy.lambdify`` of the same 6×6 boundary matrix M(λ) (``derive_configuration``),
``numpy.linalg.det`` and ``scipy.optimize.brentq`` on every sign change, marching the same grid
rule as the C path: from λ_min = 1e-4, step h = min(0.05, (π/8)/rate(λ), 0.25 λ) with
rate = max(1, 2√β λ) (the shaft wavenumber η = √β λ² advances at most π/8 per step; geometric
steps near 0), stopping at the 5th root. The baseline is timed on a subset of points
(spread over the grid) and extrapolated to the full grid; its roots are compared with the
compiled ones on that subset (relative 1e-10).

Continuation (``grid_sweep(..., continuation=True)``, :mod:`flexsym.runtime.continuation`):
along each line of R_b the roots of a point seed Newton at the next, with a root-count
certificate per point; its roots are compared with the cold sweep's (relative 1e-12) and its
time with the cold sweep and the vectorised baseline of the same run.

Vectorised baseline (the honest peer): the same lambdified M(λ) evaluated on the whole marching
grid of a point at once (numpy broadcasting, batched ``numpy.linalg.det`` of the row-equilibrated
matrices), then ``brentq`` on each sign change (first 5). Timed on the same subset of points.

Engines (``--engines``): ``flexsym.runtime.sweep.solve_points`` of the grid on ``local`` (one
process), ``processes`` with 1 and 2 workers and a Dask ``LocalCluster`` of 2 workers; the
roots must be identical bit for bit; cost and peak memory (tracemalloc: Python and numpy
allocations) per point at two grid sizes (linear scaling).

Also timed: ``flexsym.templates.codegen.generate`` of the configuration (derive → C).
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np
import sympy as sp
from scipy.optimize import brentq

import flexsym
from flexsym.derive.config import load_config
from flexsym.runtime.sweep import grid_sweep

CFG = "rotor_shaft_hub_beam"
BASE = {"R_c": 1000.0, "R_d": 1000.0, "R_e": 0.0, "R_f": 0.0, "r_bar": 0.001}
K = 5
LAM_MIN, STEP, MAX_PHASE = 1e-4, 0.05, math.pi / 8


def baseline_roots(D, p, sqrt_beta, k=K, lam_max=200.0):
    """First k roots of D(λ, p) by the marching grid + brentq."""
    roots = []
    a = LAM_MIN
    Da = D(a, p)
    while len(roots) < k and a < lam_max:
        rate = max(1.0, 2.0 * sqrt_beta * a)
        h = min(STEP, MAX_PHASE / rate, 0.25 * a)
        b = a + h
        Db = D(b, p)
        if Da == 0.0:
            roots.append(a)
        elif (Da < 0) != (Db < 0) and Db != 0.0:
            roots.append(brentq(D, a, b, args=(p,), xtol=1e-14, rtol=4 * np.finfo(float).eps))
        a, Da = b, Db
    return np.array(roots)


def marching_grid(sqrt_beta, hi):
    """The baseline's λ nodes from LAM_MIN to hi (same rule as the scalar march)."""
    nodes = [LAM_MIN]
    a = LAM_MIN
    while a < hi:
        h = min(STEP, MAX_PHASE / max(1.0, 2.0 * sqrt_beta * a), 0.25 * a)
        a += h
        nodes.append(a)
    return np.array(nodes)


def vectorised_roots(Mflat, D, p, sqrt_beta, k=K, hi=16.0):
    """First k roots: D on the whole grid at once (broadcast lambdify + batched det), brentq
    on each sign change; the grid is extended (×2) until k roots are bracketed."""
    lo = LAM_MIN
    while True:
        grid = marching_grid(sqrt_beta, hi)
        entries = np.broadcast_arrays(*Mflat(grid, *p))
        M = np.stack(entries, axis=-1).reshape(len(grid), 6, 6)
        M = M / np.max(np.abs(M), axis=-1, keepdims=True)
        d = np.linalg.det(M)
        idx = np.nonzero(np.signbit(d[:-1]) != np.signbit(d[1:]))[0]
        if len(idx) >= k or hi > 200:
            break
        hi *= 2
    del lo
    return np.array([brentq(D, grid[i], grid[i + 1], args=(p,), xtol=1e-14,
                            rtol=4 * np.finfo(float).eps) for i in idx[:k]])


def bench_engines(m, P, k=K):
    """solve_points on every engine: identical roots, time per point."""
    from flexsym.runtime.sweep import solve_points
    runs = [("local", 1), ("processes", 1), ("processes", 2), ("dask", 2)]
    times, ref, identical = {}, None, True
    for sched, jobs in runs:
        t0 = time.perf_counter()
        roots, status, _ = solve_points(m.folder, P, k, scheduler=sched, jobs=jobs,
                                        progress=False)
        times[(sched, jobs)] = time.perf_counter() - t0
        ref = roots if ref is None else ref
        same = np.array_equal(roots, ref) and set(status) == {"converged"}
        identical &= same
        print(f"  engine {sched:>9} × {jobs}: {times[(sched, jobs)]:.2f} s "
              f"({times[(sched, jobs)] / len(P) * 1e6:.1f} µs/point, start-up included) "
              f"{'identical' if same else 'DIFFERENT'}")
    # a cluster that is already running (the case of a long study): start-up not counted,
    # the workers' first task (loading the compiled model) warmed up on a few points
    from distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        address = f"dask:{cluster.scheduler_address}"
        solve_points(m.folder, P[:64], k, scheduler=address, progress=False)
        t0 = time.perf_counter()
        roots, status, _ = solve_points(m.folder, P, k, scheduler=address, progress=False)
        dt = time.perf_counter() - t0
    times[("running dask cluster", 2)] = dt
    same = np.array_equal(roots, ref) and set(status) == {"converged"}
    identical &= same
    print(f"  engine running Dask cluster × 2: {dt:.2f} s ({dt / len(P) * 1e6:.1f} µs/point) "
          f"{'identical' if same else 'DIFFERENT'}")
    base = times[("local", 1)]
    print("  ratios vs local: " + ", ".join(f"{s} × {j}: {base / t:.2f}×" for (s, j), t in
                                            times.items()))
    return identical


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="20×20 grid")
    ap.add_argument("--baseline-points", type=int, default=100)
    ap.add_argument("--no-generate", action="store_true", help="skip the codegen timing")
    ap.add_argument("--repeat", type=int, default=3, help="best of N (cold and continued)")
    ap.add_argument("--engines", action="store_true",
                    help="also time local / processes / Dask LocalCluster")
    args = ap.parse_args(argv)
    n = 20 if args.quick else 200
    va = vb = np.logspace(-2, 2, n)

    m = flexsym.load(CFG)
    grid_sweep(m, "R_a", va[:2], "R_b", vb[:2], dict(BASE, R_a=1.0, R_b=1.0), k=K)  # warm-up
    grid_sweep(m, "R_a", va[:2], "R_b", vb[:3], dict(BASE, R_a=1.0, R_b=1.0), k=K,
               continuation=True)                      # warm-up (builds the helper)
    # cold and continued sweeps alternately, best of --repeat each (a shared machine's load
    # changes within seconds; alternating keeps the ratio honest)
    t_c = t_k = np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        lam = grid_sweep(m, "R_a", va, "R_b", vb, dict(BASE, R_a=1.0, R_b=1.0), k=K)
        t_c = min(t_c, time.perf_counter() - t0)
        t0 = time.perf_counter()
        lam_k = grid_sweep(m, "R_a", va, "R_b", vb, dict(BASE, R_a=1.0, R_b=1.0), k=K,
                           continuation=True)
        t_k = min(t_k, time.perf_counter() - t0)
    print(f"grid {n}×{n} = {n * n} points, first {K} λ")
    print(f"compiled cold sweep (grid_sweep → eigenvalues_batch, C, best of {args.repeat}): {t_c:.3f} s "
          f"({t_c / (n * n) * 1e6:.1f} µs/point)")
    t0 = time.perf_counter()
    P_all = np.array([m.params(dict(BASE, R_a=float(a), R_b=float(b))) for a in va for b in vb])
    t_p = time.perf_counter() - t0
    t0 = time.perf_counter()
    lam_b = m.eigenvalues_batch(P_all, K).reshape(n, n, K)
    t_cb = time.perf_counter() - t0
    assert np.array_equal(lam_b, lam)
    print(f"  eigenvalues_batch (C) alone {t_cb:.3f} s ({t_cb / (n * n) * 1e6:.1f} µs/point); "
          f"a per-point m.params loop would add {t_p:.3f} s (grid_sweep builds the separable "
          f"grid's vectors in O(n))")

    # continuation along the lines of R_b, certificate per point
    from flexsym.runtime.continuation import continue_grid
    _, st = continue_grid(m, P_all, K, n)
    rel_k = float(np.max(np.abs(lam_k - lam) / lam))
    print(f"continuation (grid_sweep continuation=True, best of {args.repeat}): {t_k:.3f} s "
          f"({t_k / (n * n) * 1e6:.1f} µs/point); {int(np.sum(st == 0))} points continued and "
          f"certified, {int(np.sum(st == 1))} by the cold walk; max relative difference to "
          f"the cold sweep {rel_k:.1e} {'(OK)' if rel_k <= 1e-12 else '(MISMATCH)'}")
    print(f"speed-up continuation vs cold sweep: {t_c / t_k:.2f}× (goal ≥ 5×: "
          f"{'met' if t_c / t_k >= 5 else 'NOT met'})")

    # baseline: sympy.lambdify of the same M(λ)
    from flexsym.derive.model import derive_configuration
    t0 = time.perf_counter()
    der = derive_configuration(load_config(CFG))
    from flexsym.derive.exact import lam as lam_s
    Mexpr = der.exact.matrix
    Mf = sp.lambdify((lam_s, *der.param_symbols), Mexpr, "numpy")
    t_derive = time.perf_counter() - t0
    assert list(der.parameters) == list(m.parameter_names), "parameter order differs"

    def D(x, p):
        return float(np.linalg.det(np.array(Mf(x, *p), dtype=float)))
    Mflat = sp.lambdify((lam_s, *der.param_symbols), list(Mexpr), "numpy")

    nb = min(args.baseline_points, n * n)
    idx = np.unique(np.linspace(0, n * n - 1, nb).round().astype(int))
    ia, ib = np.unravel_index(idx, (n, n))
    P = [m.params(dict(BASE, R_a=float(va[i]), R_b=float(vb[j]))) for i, j in zip(ia, ib)]
    sb = [math.sqrt(vb[j] / (3 * BASE["R_c"])) for j in ib]
    t0 = time.perf_counter()
    base = [baseline_roots(D, p, s) for p, s in zip(P, sb)]
    t_b = time.perf_counter() - t0
    per_b = t_b / len(idx)
    t_b_full = per_b * n * n
    worst, bad = 0.0, 0
    for r, i, j in zip(base, ia, ib):
        c = lam[i, j]
        if len(r) < K:
            bad += 1
            continue
        rel = float(np.max(np.abs(r[:K] - c) / np.abs(c)))
        worst = max(worst, rel)
        bad += rel > 1e-10
    print(f"baseline (sympy.lambdify + numpy det + brentq, marching grid): {t_b:.2f} s on "
          f"{len(idx)} points ({per_b * 1e3:.2f} ms/point) → {t_b_full:.1f} s extrapolated "
          f"to {n * n} points (lambdify/derive setup {t_derive:.1f} s, not counted)")
    print(f"roots on the subset: max relative difference {worst:.2e}; "
          f"{bad} point(s) off by > 1e-10 {'(OK)' if bad == 0 else '(MISMATCH)'}")
    t0 = time.perf_counter()
    vec = [vectorised_roots(Mflat, D, p, s) for p, s in zip(P, sb)]
    t_v = time.perf_counter() - t0
    t_v_full = t_v / len(idx) * n * n
    worst_v = max(float(np.max(np.abs(r[:K] - lam[i, j]) / lam[i, j])) if len(r) >= K else 1.0
                  for r, i, j in zip(vec, ia, ib))
    bad += worst_v > 1e-10
    print(f"vectorised baseline (lambdify on the whole grid + batched det + brentq): {t_v:.2f} s "
          f"on {len(idx)} points ({t_v / len(idx) * 1e3:.2f} ms/point) → {t_v_full:.1f} s "
          f"extrapolated; roots vs compiled: max relative difference {worst_v:.2e}")
    print(f"speed-up vs the vectorised baseline: cold sweep {t_v_full / t_c:.0f}×, continuation "
          f"{t_v_full / t_k:.0f}× (goal ≥ 100×: {'met' if t_v_full / t_k >= 100 else 'NOT met'})")
    if args.engines:
        print("engines (solve_points, no mode shapes):")
        bad += not bench_engines(m, P_all)
        import tracemalloc
        from flexsym.runtime.sweep import solve_points
        small = P_all[:: max(1, (n * n) // 400)]
        for PP in (small, P_all):
            t0 = time.perf_counter()
            m.eigenvalues_batch(PP, K)
            dt = time.perf_counter() - t0
            tracemalloc.start()                 # Python and numpy allocations of the sweep
            solve_points(m.folder, PP, K, scheduler="local", jobs=1, progress=False)
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            print(f"  cost per point at {len(PP)} points: {dt / len(PP) * 1e6:.1f} µs; "
                  f"peak memory of solve_points {peak / 1e6:.2f} MB = "
                  f"{peak / len(PP):.0f} B/point")
    ratio = t_b_full / t_c
    print(f"speed-up compiled vs baseline: {ratio:.0f}× for grid_sweep, "
          f"{t_b_full / t_cb:.0f}× for eigenvalues_batch alone (goal ≥ 100×: "
          f"{'met' if ratio >= 100 else 'NOT met'} / {'met' if t_b_full / t_cb >= 100 else 'NOT met'})")
    print(f"full grid: compiled {t_c:.3f} s, baseline {t_b_full:.1f} s (extrapolated)")

    if not args.no_generate:
        from flexsym.templates import codegen
        t0 = time.perf_counter()
        files = codegen.generate(load_config(CFG))
        t_g = time.perf_counter() - t0
        print(f"codegen.generate({CFG}): {t_g:.1f} s, {len(files)} files (goal < 60 s: "
              f"{'met' if t_g < 60 else 'NOT met'})")
    return 0 if bad == 0 and rel_k <= 1e-12 else 1


if __name__ == "__main__":
    raise SystemExit(main())
