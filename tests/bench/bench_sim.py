"""Benchmark: step response of the n-mode assumed-modes hub-beam model.

    python bench/bench_sim.py [--quick] [--modes 4] [--tf 10]

Compiled path: ``ms.simulate(1.0, t)`` (CasADi cvodes on the compiled ODE external function).
Baseline: sympy.lambdify of the symbolic mass M, stiffness K, input B (leading
(n+1)×(n+1) blocks of the 12-mode derivation) and tip output row, evaluated with numpy at the
parameter point; the RHS solves M q̈ = -K q + B u with np.linalg.solve at every call, integrated
by scipy.integrate.solve_ivp (RK45, DOP853, LSODA) with the same rtol/atol and t_eval = t.
Times are best of --repeat runs (1 with --quick); the lambdify/setup is not in the baseline
time (it is printed separately), the compiled path's first call (integrator creation,
library load) likewise.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

import flexsym
from flexsym.derive.config import load_config
from flexsym.derive.model import derive_configuration


def best_of(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tf = 2 s, 201 points, single run")
    ap.add_argument("--modes", type=int, default=4)
    ap.add_argument("--tf", type=float, default=None)
    ap.add_argument("--points", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--atol", type=float, default=1e-12)
    ap.add_argument("--methods", default="RK45,DOP853,LSODA")
    args = ap.parse_args()
    tf = args.tf or (2.0 if args.quick else 10.0)
    npts = args.points or (201 if args.quick else 1001)
    repeat = 1 if args.quick else args.repeat
    n = args.modes
    t = np.linspace(0.0, tf, npts)

    ms = flexsym.load("hub_beam", "assumed_modes", n)
    p = ms.params()
    tip = ms.outputs.index("tip")
    ms.simulate(1.0, t[:3])  # warm-up: library load
    t_c, (_, y_c, _) = best_of(lambda: ms.simulate(1.0, t, rtol=args.rtol, atol=args.atol),
                               repeat)

    t0 = time.perf_counter()
    der = derive_configuration(load_config("hub_beam"))
    t_derive = time.perf_counter() - t0
    t0 = time.perf_counter()
    a, syms, k = der.assumed, list(der.param_symbols), n + 1
    fM = sp.lambdify(syms, a.mass[:k, :k], "numpy")
    fK = sp.lambdify(syms, a.stiffness[:k, :k], "numpy")
    fB = sp.lambdify(syms, a.input[:k, :], "numpy")
    fC = sp.lambdify(syms, a.outputs[list(der.system.outputs).index("tip"), :k], "numpy")
    M, K = np.asarray(fM(*p), float), np.asarray(fK(*p), float)
    B, Ct = np.asarray(fB(*p), float).ravel(), np.asarray(fC(*p), float).ravel()
    t_lamb = time.perf_counter() - t0

    def rhs(_t, x, u=1.0):
        q, qd = x[:k], x[k:]
        return np.concatenate([qd, np.linalg.solve(M, -K @ q + B * u)])

    rows = [("flexsym simulate (cvodes, linear ODE)", t_c, 0, None)]
    for meth in [m.strip() for m in args.methods.split(",") if m.strip()]:
        def run():
            return solve_ivp(rhs, (0.0, tf), np.zeros(2 * k), method=meth, t_eval=t,
                             rtol=args.rtol, atol=args.atol)
        t_b, sol = best_of(run, repeat)
        if not sol.success:
            print(f"{meth}: {sol.message}")
        y_b = Ct @ sol.y[:k]
        rows.append((f"solve_ivp {meth} (lambdified M,K,B)", t_b, sol.nfev,
                     np.max(np.abs(y_b - y_c[:, tip]))))

    print(f"hub_beam assumed_modes n={n}: unit step torque, t = 0..{tf:g} s, {npts} output "
          f"points, rtol {args.rtol:g}, atol {args.atol:g}, best of {repeat}")
    print(f"baseline setup (not timed below): derive {t_derive:.2f} s, lambdify+eval {t_lamb:.3f} s")
    print(f"{'path':<44}{'time [s]':>10}{'rhs evals':>11}{'ratio':>9}{'max|tip - compiled|':>22}")
    for name, tt, nfev, err in rows:
        print(f"{name:<44}{tt:>10.4f}{(nfev or '-'):>11}{tt / t_c:>8.1f}x"
              f"{('-' if err is None else f'{err:.2e}'):>22}")
    print(f"max |tip| of the compiled response: {np.max(np.abs(y_c[:, tip])):.4e}")


if __name__ == "__main__":
    main()
