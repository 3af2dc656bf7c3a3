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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="20×20 grid")
    ap.add_argument("--baseline-points", type=int, default=100)
    ap.add_argument("--no-generate", action="store_true", help="skip the codegen timing")
    args = ap.parse_args(argv)
    n = 20 if args.quick else 200
    va = vb = np.logspace(-2, 2, n)

    m = flexsym.load(CFG)
    grid_sweep(m, "R_a", va[:2], "R_b", vb[:2], dict(BASE, R_a=1.0, R_b=1.0), k=K)  # warm-up
    t0 = time.perf_counter()
    lam = grid_sweep(m, "R_a", va, "R_b", vb, dict(BASE, R_a=1.0, R_b=1.0), k=K)
    t_c = time.perf_counter() - t0
    print(f"grid {n}×{n} = {n * n} points, first {K} λ")
    print(f"compiled (grid_sweep → eigenvalues_batch, C): {t_c:.3f} s "
          f"({t_c / (n * n) * 1e6:.1f} µs/point)")
    t0 = time.perf_counter()
    P_all = np.array([m.params(dict(BASE, R_a=float(a), R_b=float(b))) for a in va for b in vb])
    t_p = time.perf_counter() - t0
    t0 = time.perf_counter()
    lam_b = m.eigenvalues_batch(P_all, K).reshape(n, n, K)
    t_cb = time.perf_counter() - t0
    assert np.array_equal(lam_b, lam)
    print(f"  of which: parameter vectors (Python m.params) ≈ {t_p:.3f} s, "
          f"eigenvalues_batch (C) alone {t_cb:.3f} s ({t_cb / (n * n) * 1e6:.1f} µs/point)")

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
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
