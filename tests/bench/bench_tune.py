"""IPOPT (exact CasADi derivatives) vs Nelder–Mead (scipy, derivative-free) on the same
constrained tuning problem, 2, 4 and 6 gains: pd_slew (kp, kd), pd_tip_slew (kp, kd, kt, ktd),
and an LQG whose state-feedback row K1..K6 is tuned directly; hub_beam, assumed modes n = 2,
ζ = 0.01, 500 Hz, 0.5 rad cycloidal slew in 0.5 s, 1 s horizon, objective Σ e_tip² T, with the
default requirements of :mod:`flexsym.runtime.control.requirements` (|u| ≤ u_max,
min|1 + L| ≥ 0.5 on the grid, ζ ≥ 0.05 below 2 ω₁, decay ≥ 0.1 1/s, gain bounds).

Nelder–Mead minimizes J/J₀ plus a quadratic penalty (weight 1e4) on the same constraints and
bounds, from the same start in the same scaled coordinates; an evaluation counts as reaching
the constrained optimum when J ≤ J_IPOPT (1 + 1e-3) with every constraint met to 1e-6.
Reported: evaluations and wall time to that point, and their ratios — all in the same run.

    python bench/bench_tune.py [--quick]
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import scipy.optimize

import flexsym
from flexsym.runtime import control as C
from flexsym.runtime.control import tuning as T


def nelder_mead(prob, target, max_fev):
    lb, ub = np.asarray(prob.lbg), np.asarray(prob.ubg)
    state = {"n": 0, "best": np.inf, "hit": None, "t0": time.perf_counter()}

    def f(z):
        state["n"] += 1
        J = prob.objective(z)                     # one objective + one constraint evaluation
        g = np.asarray(prob.G(z)).ravel()
        viol = np.maximum(g - ub, 0) + np.maximum(lb - g, 0)
        viol = np.where(np.isfinite(viol), viol, 1e6)
        zb = np.maximum(prob.lbz - z, 0) + np.maximum(z - prob.ubz, 0)
        Js = J / prob.J0 if np.isfinite(J) else 1e12
        val = Js + 1e4 * (float(np.sum(viol ** 2)) + float(np.sum(zb ** 2)))   # = prob.penalized
        feasible = np.all(viol <= 1e-6) and not np.any(zb > 0)
        if feasible and J < state["best"]:
            state["best"] = J
            if state["hit"] is None and J <= target:
                state["hit"] = (state["n"], time.perf_counter() - state["t0"])
        return val

    scipy.optimize.minimize(f, prob.z0, method="Nelder-Mead",
                            options={"maxfev": max_fev, "xatol": 1e-10, "fatol": 1e-12,
                                     "adaptive": True})
    wall = time.perf_counter() - state["t0"]
    return state, wall


def cases(plant):
    """(label, design) with 2, 4 and 6 tunable gains."""
    lqg = C.design("lqg", plant, {"sample_time": 0.002})
    K = lqg.lqr_gain()
    direct = C.design({"kind": "lqg", "name": "lqg_K", "u_max": 20.0, "sample_time": 0.002,
                       "gains": {f"K{i + 1}": float(k) for i, k in enumerate(K.ravel())}},
                      plant)
    return [("pd_slew", C.design("pd_slew", plant, {"sample_time": 0.002})),
            ("pd_tip_slew", C.design("pd_tip_slew", plant, {"sample_time": 0.002})),
            ("lqg K1..K6", direct)]


def main(argv=None):
    import casadi as ca
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer NM evaluations")
    a = ap.parse_args(argv)
    plant = C.make_plant(flexsym.load("hub_beam", "assumed_modes", 2), zeta=0.01)
    slew = T.Slew(0.5, 0.5, 1.0)
    req = C.Requirements()
    rows = []
    for name, d in cases(plant):
        g, _c, _met = C.back_off(d, [plant], req)
        d.set_gains(g)
        prob = T.TuneProblem(d, [plant], {"ise_tip": 1.0}, slew, req)
        J0 = prob.objective(prob.z0)
        grad = ca.Function("grad", [prob.z], [ca.gradient(prob.J(prob.z), prob.z)])
        t = time.perf_counter()
        for _ in range(20):
            prob.objective(prob.z0)
        t_f = (time.perf_counter() - t) / 20
        t = time.perf_counter()
        for _ in range(20):
            grad(prob.z0)
        t_g = (time.perf_counter() - t) / 20
        z, Jf, st, wall = prob.solve(max_iter=300)
        target = Jf * (1 + 1e-3)
        print(f"[bench] {name}: IPOPT {st['return_status']} J {J0:.6g} -> {Jf:.6g} in "
              f"{st['iter_count']} iterations, {wall:.3f} s", file=sys.stderr)
        nm, nm_wall = nelder_mead(prob, target, 1000 if a.quick else 3000)
        print(f"[bench] {name}: Nelder–Mead best {nm['best']:.6g} after {nm['n']} evaluations, "
              f"{nm_wall:.3f} s; reached target: {nm['hit']}", file=sys.stderr)
        rows.append((name, len(prob.names), J0, Jf, st, wall, t_f, t_g, nm, nm_wall))
    print("\n| controller | gains | J initial | J IPOPT | IPOPT status | iters | f / grad evals | "
          "IPOPT wall [s] | NM evals to J_IPOPT+0.1% | NM wall [s] | NM best J (feasible) | "
          "eval ratio | time ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, ng, J0, Jf, st, wall, t_f, t_g, nm, nm_wall in rows:
        nf, ngr = st["n_call_nlp_f"], st["n_call_nlp_grad_f"]
        hit = nm["hit"]
        ev = f"{hit[0]}" if hit else f">{nm['n']} (not reached)"
        tm = f"{hit[1]:.3f}" if hit else f">{nm_wall:.3f}"
        er = f"{hit[0] / (nf + ngr):.1f}x" if hit else f">{nm['n'] / (nf + ngr):.1f}x"
        tr = f"{hit[1] / wall:.1f}x" if hit else f">{nm_wall / wall:.1f}x"
        print(f"| {name} | {ng} | {J0:.5g} | {Jf:.5g} | {st['return_status']} | "
              f"{st['iter_count']} | {nf} / {ngr} | {wall:.3f} | {ev} | {tm} | "
              f"{nm['best']:.5g} | {er} | {tr} |")
    print("\none objective evaluation (500-sample closed loop): "
          + ", ".join(f"{r[0]} {1e3 * r[6]:.2f} ms (gradient {1e3 * r[7]:.2f} ms)" for r in rows))
    print("eval ratio = NM evaluations / (IPOPT objective + gradient evaluations); "
          "time ratio = NM wall / IPOPT wall (same run)")


if __name__ == "__main__":
    main()
