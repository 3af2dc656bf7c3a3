"""Benchmark: the large-motion (nonlinear) simulation against the best of scipy's integrators.

    python tests/bench/bench_motion.py [--quick]

Model: spinup_beam by the galerkin method (4 clamped–free functions, the foreshortening kept),
the hub angle prescribed along Kane, Ryan & Banerjee's spin-up (Ω_s = 6 rad/s, T = 15 s),
t = 0..30 s, 301 samples (``--quick``: 0..15 s, 151).

- flexsym: :func:`flexsym.runtime.motion_run.simulate` (CasADi cvodes, Adams, on the generated
  Lagrange equations, Jacobian by algorithmic differentiation), rtol 1e-8;
- reference: the same at rtol 1e-12, atol 1e-14;
- peer: scipy ``solve_ivp`` — RK45, DOP853, LSODA, Radau, BDF — on the same equations
  lambdified from SymPy (the derivation's M(q), h(q, q̇); q̈ = M⁻¹(Q u − h)), the implicit
  methods given the lambdified Jacobian; each at the loosest rtol in 1e-5 … 1e-11 whose error
  against the reference is within 2× flexsym's (equal accuracy), the best of them the peer.
Times are best of 3 (1 with ``--quick``); the ratio printed is peer / flexsym.
"""
from __future__ import annotations

import argparse

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from flexsym.derive.config import load_config
from flexsym.derive.motion import lagrange
from flexsym.derive.motion_model import build_chain
from flexsym.runtime.model import Model
from flexsym.runtime.motion import Motion
from flexsym.runtime.motion_run import simulate
from flexsym.runtime.varying import spinup_profile

from bench_linear_sim import best_of     # the same best-of-N timer (this folder)

CONFIG = "spinup_beam"


def lambdified(model, motion, p):
    """q̈(t, x) and its Jacobian from the derivation, numpy (the honest scalar peer)."""
    cfg = load_config(CONFIG)
    chain, _symbols = build_chain(cfg)
    M, h, _Q, *_ = lagrange(chain)
    q = [c.q for c in chain.coords]
    qd = [c.qd for c in chain.coords]
    psyms = [sp.Symbol(n, real=True) for n in model.parameter_names]
    byname = {s.name: s for s in M.free_symbols | h.free_symbols}
    values = {byname[n]: v for n, v in zip(model.parameter_names, p) if n in byname}
    basis = {s: v for s, v in zip(chain.basis, motion.basis(p))}
    M, h = (A.xreplace(values).xreplace(basis) for A in (M, h))
    x = q + qd
    dh = h.jacobian(x)
    dM = [M.diff(v) for v in q]
    f_M = sp.lambdify([x], M, "numpy")
    f_h = sp.lambdify([x], h, "numpy")
    f_dh = sp.lambdify([x], dh, "numpy")
    f_dM = [sp.lambdify([x], d, "numpy") for d in dM]
    n = len(q)
    k = motion.index("theta")
    _rate, acc = spinup_profile(6.0, 15.0)

    def accel(t, xv):
        Mv = np.array(f_M(xv), float)
        r = -np.array(f_h(xv), float).ravel()
        Mv[k, :] = 0.0
        Mv[k, k] = 1.0
        r[k] = acc(t)
        return Mv, r

    def rhs(t, xv):
        Mv, r = accel(t, xv)
        return np.r_[xv[n:], np.linalg.solve(Mv, r)]

    def jac(t, xv):
        Mv, r = accel(t, xv)
        a = np.linalg.solve(Mv, r)
        dr = -np.array(f_dh(xv), float)
        for i in range(n):
            dr[:, i] -= np.array(f_dM[i](xv), float) @ a
        dr[k, :] = 0.0
        J = np.zeros((2 * n, 2 * n))
        J[:n, n:] = np.eye(n)
        J[n:, :] = np.linalg.solve(Mv, dr)
        return J

    return rhs, jac, n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    horizon, repeat = (15.0, 1) if a.quick else (30.0, 3)
    t = np.linspace(0.0, horizon, int(10 * horizon) + 1)
    model = Model(CONFIG, "galerkin", backend="casadi")
    motion = Motion(model)
    p = model.params()
    _rate, acc = spinup_profile(6.0, 15.0)
    names = [o["name"] for o in model.meta["motion"]["outputs"]]
    iy = names.index("tip_deflection")
    run = lambda rtol, atol: simulate(motion, t, p, signal=lambda s: [acc(s)], rtol=rtol,
                                      atol=atol)["y"][:, iy]
    ref = run(1e-12, 1e-14)
    t_fs, y_fs = best_of(lambda: run(1e-8, 1e-10), repeat)
    err_fs = np.abs(y_fs - ref).max()
    print(f"flexsym cvodes rtol 1e-8: {t_fs * 1e3:9.1f} ms, max error {err_fs:.2e} m "
          f"(peak |w(L)| {np.abs(ref).max():.3f} m)")
    rhs, jac, n = lambdified(model, motion, p)
    b = motion.basis(p)
    tipw = np.array([b[[e["name"] for e in model.meta["motion"]["basis"]].index(
        f"b_w_tip_{i + 1}")] for i in range(n - 1)])
    best = (np.inf, None)
    for method in ("RK45", "DOP853", "LSODA", "Radau", "BDF"):
        kw = {"jac": jac} if method in ("Radau", "BDF", "LSODA") else {}
        chosen = None
        for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
            go = lambda: solve_ivp(rhs, (0.0, horizon), np.zeros(2 * n), method=method,
                                   t_eval=t, rtol=rtol, atol=rtol * 1e-2, **kw)
            tt, sol = best_of(go, 1)
            if not sol.success:
                continue
            y = tipw @ sol.y[1:n]
            err = np.abs(y - ref).max()
            if err <= 2 * err_fs:
                tt, _ = best_of(go, repeat)
                chosen = (tt, rtol, err)
                break
            if tt > 60:
                break
        if chosen is None:
            print(f"{method:>7}: no tolerance reached flexsym's accuracy within the budget")
            continue
        print(f"{method:>7}: {chosen[0] * 1e3:9.1f} ms at rtol {chosen[1]:.0e}, max error "
              f"{chosen[2]:.2e} m  -> {chosen[0] / t_fs:6.1f}x flexsym")
        best = min(best, (chosen[0], method))
    if best[1]:
        print(f"best scipy peer: {best[1]}, ratio {best[0] / t_fs:.1f}x")


if __name__ == "__main__":
    main()
