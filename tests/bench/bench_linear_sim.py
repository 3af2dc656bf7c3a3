"""Benchmark: linear models advanced exactly for held inputs (ZOH) against the honest peers.

    python tests/bench/bench_linear_sim.py [--quick] [--modes 4] [--runs 200]

Model: hub_beam, assumed modes (n modes, ζ = 0.01), step torque u = 1 N·m (held: exact for
every method that holds it), t = 0..10 s, 1001 samples (``--quick``: 2 s, 201).

- flexsym ZOH: :func:`flexsym.runtime.linear_response.held_response` (expm of the augmented
  matrix once, one matrix product per step) — exact up to rounding, the reference;
- python-control ``forced_response`` (the tool a user of a linear model reaches for: it also
  discretizes by the matrix exponential);
- flexsym ``simulate`` (CasADi cvodes, rtol 1e-10, atol 1e-12);
- scipy ``solve_ivp`` on x' = A x + B u: RK45, DOP853, LSODA, Radau, BDF (the implicit ones
  given the Jacobian A), same tolerances; the best of them is the peer.

Many runs (Monte Carlo over initial states and step amplitudes): ``--runs`` runs; the ZOH
advances all runs together, forced_response is called once per run. (forced_response
interpolates the input linearly between samples, the ZOH holds it: the runs use inputs
constant per run, on which both are exact.)
Times are best of 3 (1 with ``--quick``); every time is printed with its error against ZOH.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

import flexsym
from flexsym.runtime.linear_response import held_response, held_runs


def best_of(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None):
    import control
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--modes", type=int, default=4)
    ap.add_argument("--runs", type=int, default=200)
    args = ap.parse_args(argv)
    tf, npts = (2.0, 201) if args.quick else (10.0, 1001)
    repeat = 1 if args.quick else 3
    t = np.linspace(0.0, tf, npts)
    m = flexsym.load("hub_beam", "assumed_modes", args.modes)
    p = m.params()
    A, B, C, D = m.state_space(p, 0.01)
    ni = B.shape[1]
    u = np.zeros(ni)
    u[0] = 1.0
    m.simulate(lambda _t: u, t[:3], zeta=0.01)                     # warm-up
    t_zm, (_, y_z, _) = best_of(lambda: held_response(m, lambda _t: u, t, p, 0.01), repeat)
    scale = np.max(np.abs(y_z))
    sys = control.ss(A, B, C, D)
    U = np.tile(u[:, None], (1, npts))
    h = t[1] - t[0]
    t_z, _ = best_of(lambda: held_runs(A, B, C, D, h, U.T[None]), repeat)
    t_f, r = best_of(lambda: control.forced_response(sys, T=t, U=U), repeat)
    t_c, (_, y_c, _) = best_of(lambda: m.simulate(lambda _t: u, t, zeta=0.01), repeat)
    rows = [("flexsym ZOH (held_runs, given A, B, C, D)", t_z, 0.0),
            ("flexsym ZOH (held_response: + state space)", t_zm, 0.0),
            ("python-control forced_response", t_f, np.max(np.abs(r.outputs.T - y_z)) / scale),
            ("flexsym simulate (cvodes)", t_c, np.max(np.abs(y_c - y_z)) / scale)]
    best_ivp = (np.inf, None)
    for meth in ("RK45", "DOP853", "LSODA", "Radau", "BDF"):
        kw = {"jac": lambda _t, _x: A} if meth in ("Radau", "BDF", "LSODA") else {}
        tt, sol = best_of(lambda: solve_ivp(lambda _t, x: A @ x + B @ u, (0.0, tf),
                                            np.zeros(len(A)), method=meth, t_eval=t,
                                            rtol=1e-10, atol=1e-12, **kw), 1)
        err = np.max(np.abs((C @ sol.y).T - y_z)) / scale if sol.success else np.inf
        rows.append((f"scipy solve_ivp {meth}", tt, err))
        best_ivp = min(best_ivp, (tt, meth))
    print(f"hub_beam assumed_modes n = {args.modes}: step response, {npts} samples to {tf:g} s")
    for name, tt, err in rows:
        print(f"  {name:<40} {tt * 1e3:9.2f} ms   error vs ZOH {err:.1e}   "
              f"ZOH is {tt / t_z:6.1f}× faster")
    print(f"ZOH vs forced_response: {t_f / t_z:.1f}× (goal: on par or better: "
          f"{'met' if t_f / t_z >= 0.9 else 'NOT met'}); vs cvodes {t_c / t_z:.1f}×; vs the best "
          f"solve_ivp ({best_ivp[1]}) {best_ivp[0] / t_z:.0f}×")

    # many runs of one model (Monte Carlo over initial states and step amplitudes: inputs
    # constant per run, which forced_response's interpolation and the ZOH treat alike)
    rng = np.random.default_rng(0)
    runs = args.runs if not args.quick else min(args.runs, 40)
    Us = np.zeros((runs, npts, ni))
    Us[:, :, 0] = rng.normal(0.0, 1.0, (runs, 1))
    X0 = rng.normal(0.0, 1e-3, (runs, len(A)))
    t_zb, (Yb, _) = best_of(lambda: held_runs(A, B, C, D, h, Us, X0), repeat)
    t0 = time.perf_counter()
    Yf = [control.forced_response(sys, T=t, U=Us[i].T, X0=X0[i]).outputs.T for i in range(runs)]
    t_fb = time.perf_counter() - t0
    err = max(np.max(np.abs(Yf[i] - Yb[i])) / max(np.max(np.abs(Yb[i])), 1e-300)
              for i in range(runs))
    print(f"{runs} runs: ZOH all at once {t_zb * 1e3:.1f} ms, forced_response one by one "
          f"{t_fb * 1e3:.1f} ms → {t_fb / t_zb:.0f}× (goal ≥ 10×: "
          f"{'met' if t_fb / t_zb >= 10 else 'NOT met'}); max relative difference {err:.1e}")
    return 0 if err < 1e-9 else 1


if __name__ == "__main__":
    raise SystemExit(main())
