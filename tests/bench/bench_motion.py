"""Benchmark: the large-motion (nonlinear) simulation against the best of scipy's integrators.

    python tests/bench/bench_motion.py [--quick] [--case spinup|arm|all]

Cases (the galerkin method of each configuration, 4 functions per bending direction):

- ``spinup``: spinup_beam, the hub angle prescribed along Kane, Ryan & Banerjee's spin-up
  (Ω_s = 6 rad/s, T = 15 s), foreshortening kept (the stiffening model), t = 0..30 s, 301
  samples (``--quick``: 15 s, 151); compared on the tip deflection. flexsym: cvodes (Adams).
- ``arm``: constrained_arm, the tip on the surface (one holonomic constraint, Baumgarte
  index-1 DAE), the `paper` maneuver (τ_φ = ±1 N·m for 0.25 s each), t = 0..1 s, 101
  samples (``--quick``: 0.6 s, 61); compared on every coordinate (joint angles and
  amplitudes: max |q − q_ref|). flexsym: IDAS.

- flexsym: :func:`flexsym.runtime.motion_run.simulate` with ``Motion(..., compiled=True)``:
  the generated Lagrange equations assembled for the run and compiled by gcc with their
  CasADi Jacobian (:mod:`flexsym.runtime.motion_compiled`; built once, timed separately),
  rtol 1e-8;
- reference: the same at rtol 1e-12, atol 1e-14 (the DAE: 1e-10, 1e-12 — IDAS's corrector
  does not converge below that: the residual's rounding on the stiff member's accelerations);
- peer: scipy ``solve_ivp`` — RK45, DOP853, LSODA, Radau, BDF — on the same equations
  lambdified from SymPy (the derivation's M(q), h(q, q̇), Q(q) and, with a constraint, g, G,
  γ): the accelerations (and multipliers) from the linear system A(x) z = r(x, u) of the
  module :mod:`flexsym.runtime.motion` — prescribed rows q̈ₖ = u, the Baumgarte rows
  G q̈ + γ + 2αG q̇ + β²g = 0 — solved by ``numpy.linalg.solve`` in the right-hand side; the
  implicit methods get the lambdified Jacobian dz/dx = −A⁻¹ ∂(A z − r)/∂x. The same initial
  state (flexsym's static equilibrium), the same piecewise inputs (the peer restarts at each
  input step as flexsym does). Each method at the loosest rtol in 1e-5 … 1e-11 whose error
  against the reference is within 2× flexsym's (equal accuracy); the best of them the peer.
Times are best of 3 (1 with ``--quick``); the ratio printed is peer / flexsym (goal ≥ 20×).
"""
from __future__ import annotations

import argparse
import time

import casadi as ca
import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from flexsym.derive.config import load_config
from flexsym.derive.motion import lagrange
from flexsym.derive.motion_model import build_chain
from flexsym.runtime.model import Model
from flexsym.runtime.motion import BAUMGARTE, Motion
from flexsym.runtime.motion_run import simulate, static_equilibrium
from flexsym.runtime.varying import spinup_profile

from bench_linear_sim import best_of     # the same best-of-N timer (this folder)


def peer_equations(config, model, motion, p):
    """(accel(x, u) → z, jac(x, u) → ∂ẋ/∂x, n) from the derivation, numpy (the module
    docstring's peer); z = (q̈, λ)."""
    chain, _symbols = build_chain(load_config(config))
    M, h, Q, g, G, gamma, _T, _V = lagrange(chain)
    q = [c.q for c in chain.coords]
    qd = [c.qd for c in chain.coords]
    n, m = len(q), (g.shape[0] if motion.m else 0)
    byname = {s.name: s for A in (M, h, Q, g, G, gamma) for s in A.free_symbols}
    values = {byname[k]: v for k, v in zip(model.parameter_names, p) if k in byname}
    values.update(zip(chain.basis, motion.basis(p)))
    us = sp.symbols(f"u0:{Q.shape[1]}", real=True)
    zs = sp.symbols(f"z0:{n + m}", real=True)
    acc, lam = sp.Matrix(zs[:n]), sp.Matrix(zs[n:])
    F = M * acc + h - Q * sp.Matrix(us)
    if m:
        F -= G.T * lam
    rows = list(F)
    for name in motion.given:                   # prescribed rows: q̈ₖ = u (or 0, held)
        k = motion.names.index(name)
        j = motion.prescribed_by.get(name)
        rows[k] = zs[k] - (us[j] if j is not None else 0)
    F = sp.Matrix(rows)
    if m:
        alpha, beta = BAUMGARTE
        F = F.col_join(G * acc + gamma + 2 * alpha * G * sp.Matrix(qd) + beta ** 2 * g)
    F = F.xreplace(values)
    x = q + qd
    A = F.jacobian(zs)
    F0 = F.xreplace({z: 0 for z in zs})
    dF = F.jacobian(x)
    f_A = sp.lambdify([x, us], A, "numpy")
    f_F0 = sp.lambdify([x, us], F0, "numpy")
    f_dF = sp.lambdify([x, zs, us], dF, "numpy")

    def accel(xv, u):
        return np.linalg.solve(np.array(f_A(xv, u), float),
                               -np.array(f_F0(xv, u), float).ravel())

    def jac(xv, u):
        Av = np.array(f_A(xv, u), float)
        z = np.linalg.solve(Av, -np.array(f_F0(xv, u), float).ravel())
        J = np.zeros((2 * n, 2 * n))
        J[:n, n:] = np.eye(n)
        J[n:, :] = -np.linalg.solve(Av, np.array(f_dF(xv, z, u), float))[:n]
        return J

    return accel, jac, n


def case_spinup(quick):
    horizon = 15.0 if quick else 30.0
    model = Model("spinup_beam", "galerkin", backend="casadi")
    motion = Motion(model, compiled=True)
    _rate, acc = spinup_profile(6.0, 15.0)
    return dict(config="spinup_beam", model=model, motion=motion, horizon=horizon,
                t=np.linspace(0.0, horizon, int(10 * horizon) + 1), output="tip_deflection",
                unit="m", run=dict(signal=lambda s: [acc(s)]), cuts=[0.0, horizon],
                u=lambda s: [acc(s)], reference=(1e-12, 1e-14))


def case_arm(quick):
    horizon = 0.6 if quick else 1.0
    model = Model("constrained_arm", "galerkin", backend="casadi")
    motion = Motion(model, compiled=True)
    man = model.meta["maneuvers"]["paper"]
    names = [i["name"] for i in model.meta["motion"]["inputs"]]
    j = names.index(man["input"])
    segs = [(a, b, {j: u}) for a, b, u in man["segments"]]

    def u(s):
        out = np.zeros(len(names))
        for a, b, vals in segs:
            if a <= s < b:
                out[j] += vals[j]
        return out
    cuts = sorted({0.0, horizon} | {c for a, b, _ in segs for c in (a, b) if c < horizon})
    return dict(config="constrained_arm", model=model, motion=motion, horizon=horizon,
                t=np.linspace(0.0, horizon, int(100 * horizon) + 1), output="q",
                unit="(rad, 1)", run=dict(inputs=segs), cuts=cuts, u=u,
                reference=(1e-10, 1e-12))


def run_case(c, repeat):
    model, motion, t = c["model"], c["motion"], c["t"]
    p = model.params()
    names = [o["name"] for o in model.meta["motion"]["outputs"]]
    iy = names.index(c["output"]) if c["output"] in names else None
    run = lambda rtol, atol: simulate(motion, t, p, rtol=rtol, atol=atol, **c["run"])
    t0 = time.perf_counter()
    run(1e-6, 1e-8)                                          # builds the compiled residual
    print(f"[{c['config']}] compiled residual ready in {time.perf_counter() - t0:.1f} s "
          f"(gcc once per model structure, then from the cache)")
    ref_run = run(*c["reference"])
    by_state = c["output"] == "q"          # every coordinate (joint angles, amplitudes)
    pick = (lambda r: r["q"]) if by_state else (lambda r: r["y"][:, iy])
    ref = pick(ref_run)
    t_fs, r_fs = best_of(lambda: run(1e-8, 1e-10), repeat)
    err_fs = np.abs(pick(r_fs) - ref).max()
    print(f"[{c['config']}] flexsym {'idas' if motion.m else 'cvodes'} (compiled) rtol 1e-8: "
          f"{t_fs * 1e3:9.1f} ms, max error {err_fs:.2e} {c['unit']} "
          f"(peak |{c['output']}| {np.abs(ref).max():.3g} {c['unit']})"
          + (f"; contact force error {np.abs(r_fs['lam'] - ref_run['lam']).max():.2e} N"
             if motion.m else ""))
    t0 = time.perf_counter()
    accel, jac, n = peer_equations(c["config"], model, motion, p)
    print(f"  peer: lambdified in {time.perf_counter() - t0:.1f} s (not timed)")
    q0, _lam0, _ = static_equilibrium(motion, p, np.asarray(c["u"](0.0), float))
    x0 = np.r_[q0, motion.initial_rates(p)]
    e = motion.expressions(p)
    post = ca.Function("post", [e["q"], e["qd"]], [e["y"]])
    def measure(sol_y):
        if by_state:
            return sol_y[:n].T
        return np.asarray(post(sol_y[:n], sol_y[n:])).reshape(-1, len(t))[iy]

    smooth = "signal" in c["run"]

    def peer(method, rtol):
        Y, state = [], x0
        for a, b in zip(c["cuts"][:-1], c["cuts"][1:]):
            held = np.asarray(c["u"](0.5 * (a + b)), float)
            u_of = c["u"] if smooth else (lambda tt, held=held: held)
            kw = ({"jac": lambda tt, xv: jac(xv, u_of(tt))}
                  if method in ("Radau", "BDF", "LSODA") else {})
            sol = solve_ivp(lambda tt, xv: np.r_[xv[n:], accel(xv, u_of(tt))[:n]], (a, b),
                            state, method=method, t_eval=[s for s in t if a <= s <= b],
                            rtol=rtol, atol=rtol * 1e-2, **kw)
            if not sol.success:
                return False, None
            Y.append(sol.y if not Y else sol.y[:, 1:])
            state = sol.y[:, -1]
        return True, np.hstack(Y)

    best = (np.inf, None)
    for method in ("RK45", "DOP853", "LSODA", "Radau", "BDF"):
        chosen = None
        for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
            go = lambda: peer(method, rtol)
            tt, (ok, Y) = best_of(go, 1)
            if not ok:
                continue
            err = np.abs(measure(Y) - ref).max()
            if err <= 2 * err_fs:
                tt, _ = best_of(go, repeat)
                chosen = (tt, rtol, err)
                break
            if tt > 60:
                break
        if chosen is None:
            print(f"  {method:>7}: no tolerance reached flexsym's accuracy within the budget")
            continue
        print(f"  {method:>7}: {chosen[0] * 1e3:9.1f} ms at rtol {chosen[1]:.0e}, max error "
              f"{chosen[2]:.2e} {c['unit']}  -> {chosen[0] / t_fs:6.1f}x flexsym")
        best = min(best, (chosen[0], method))
    if best[1]:
        ratio = best[0] / t_fs
        print(f"  best scipy peer: {best[1]}, ratio {ratio:.1f}x (goal >= 20x: "
              f"{'met' if ratio >= 20 else 'NOT met'})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--case", choices=("spinup", "arm", "all"), default="all")
    a = ap.parse_args()
    repeat = 1 if a.quick else 3
    for name, build in (("spinup", case_spinup), ("arm", case_arm)):
        if a.case in (name, "all"):
            run_case(build(a.quick), repeat)


if __name__ == "__main__":
    main()
