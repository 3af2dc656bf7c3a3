"""Time response of a large-motion model (:mod:`.motion`): consistent initial conditions, IDAS
for the constrained DAE, cvodes for the ODE, and the diagnostics an engineer checks.

Initial conditions are computed, not guessed: the joints start at their initial angles (the
configuration's parameters) except, with a constraint, the last joint the constraint depends
on, which is solved from g(q₀) = 0; the amplitudes are in static equilibrium under gravity,
the contact force and the inputs at t = 0 (the solved joints' rows give the multipliers);
q̇₀ = 0 (prescribed joints: their steady rate, so that G q̇₀ = 0 must hold). The DAE's z₀ =
(q̈₀, λ₀) then follows from the linear KKT system (IDAS ``calc_ic``).

Diagnostics: ``constraint_residual_max`` = max |g(q)| on the output grid; ``energy_drift`` =
max |E(t) − E(0) − ∫₀ᵗ uᵀQᵀq̇ dτ| / max E, E = T + V − min V shifted so that it is the
mechanical energy above its lowest value on the run (the input work W — Ẇ = uᵀQᵀq̇ plus the
power of the reactions that enforce prescribed coordinates (:meth:`.Motion.power`) — integrated
as one more state — a separate quadrature would evaluate the model twice per step — under the
same tolerances).

Multistep method of the ODE (no constraint): Adams–Moulton by default — a structure's modes are
lightly damped, so the steps are set by accuracy on its fastest excited mode, where Adams takes
a third fewer steps than BDF (spin-up benchmark: 2067 vs 3095 steps) — or ``method="bdf"``
for a stiff model (a very stiff member, friction). IDAS (the constrained DAE) is always BDF.

Tolerance floor of the DAE: the accelerations z are IDAS variables, and the residual's rounding
(≈ 1e-16 × the stiffest member's K q) bounds how well they converge — on the constrained arm
(ω_max ≈ 3600 rad/s) rtol ≤ 1e-10 works, 1e-11 ends in a one-line SolverError (corrector
convergence); the ODE (cvodes) has no such floor.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .errors import ConfigError, SolverError
from .motion import BAUMGARTE, wrap

CHUNK = 25          # output points per integrator call of a smooth-input run


def _piecewise(inputs, t):
    """Breakpoints of a piecewise-constant input (segments [[t0, t1, {index: value}]])."""
    cuts = {float(t[0]), float(t[-1])}
    for t0, t1, _u in inputs:
        cuts.update(c for c in (t0, t1) if t[0] < c < t[-1])
    return sorted(cuts)


def _u_at(inputs, tau, nu):
    u = np.zeros(nu)
    for t0, t1, values in inputs:
        if t0 <= tau < t1:
            for j, v in values.items():
                u[j] += v
    return u


def static_equilibrium(motion, p, u0=None, e=None):
    """(q₀, λ₀, solved) of the module docstring's static problem (CasADi Newton rootfinder);
    ``e``: the model's expressions at p, when the caller has them."""
    e = motion.expressions(p) if e is None else e
    na = len(motion.names)
    u0 = np.zeros(len(motion.input_names)) if u0 is None else u0
    q0 = motion.initial_angles(p)
    qd0 = motion.initial_rates(p)
    coords = [motion.meta["coordinates"][i] for i in motion.active]
    unknown = [k for k, c in enumerate(coords) if c["kind"] == "modal"]
    if motion.m:
        dep = ca.Function("dg", [e["q"]], [ca.jacobian(e["g"], e["q"])])(q0).full()
        joints = [k for k, c in enumerate(coords) if c["kind"] == "joint"
                  and abs(dep[0, k]) > 1e-12 and c["name"] not in motion.held]
        if not joints:
            raise SolverError("no joint moves the tip off the constraint: cannot place it")
        unknown = [joints[-1]] + unknown
    x = ca.SX.sym("x", len(unknown) + motion.m)
    qfull = ca.SX(q0)
    for k, i in enumerate(unknown):
        qfull[i] = x[k]
    sub = ca.Function("sub", [e["q"], e["qd"], e["u"]], [e["h"] - e["Qu"]]
                      + ([e["G"], e["g"]] if motion.m else []))
    res = sub.call([qfull, ca.DM(qd0), ca.DM(u0)])
    rows = res[0]
    if motion.m:
        lam = x[len(unknown):]
        rows = rows - ca.mtimes(res[1].T, lam)
        eqs = ca.vertcat(rows[unknown], res[2])
    else:
        eqs = rows[unknown]
    F = ca.Function("static", [x], [eqs])
    try:
        solve = ca.rootfinder("static", "newton", F, {"abstol": 1e-12, "max_iter": 50,
                                                      "error_on_fail": True})
        sol = np.asarray(solve(np.r_[q0[unknown], np.zeros(motion.m)])).ravel()
    except RuntimeError as exc:
        raise wrap("static equilibrium (newton)", exc) from None
    q = q0.copy()
    q[unknown] = sol[:len(unknown)]
    return q, sol[len(unknown):], unknown


def simulate(motion, t, p, inputs=(), rtol=1e-9, atol=1e-11, stab=BAUMGARTE, signal=None,
             method="adams"):
    """The run on the output grid t: ``inputs`` segments [(t0, t1, {input index: value})], or
    ``signal(τ)`` → u (a smooth input, sampled 8× finer than t, cubic B-spline interpolant;
    called once on the array of sample times when it accepts one); ``method``: "adams" or
    "bdf" for the ODE (module docstring).

    Returns a dict: t, q (len(t) × n), qd, lam (len(t) × m), y (declared outputs), energy,
    work, and the diagnostics of the module docstring."""
    if method not in ("adams", "bdf"):
        raise ConfigError(f"unknown multistep method {method!r} (adams or bdf)")
    t = np.asarray(t, float)
    nu = len(motion.input_names)
    e = motion.expressions(p)
    u_start = np.atleast_1d(signal(t[0])) if signal is not None else _u_at(inputs, t[0], nu)
    q0, lam0, _ = static_equilibrium(motion, p, u_start, e=e)
    qd0 = motion.initial_rates(p)
    na = len(motion.names)
    A, r = motion._acceleration_system(e, stab=stab)
    lam_start = _multipliers_at(motion, e, A, r, q0, qd0, u_start)
    work_state = ca.SX.sym("W")
    x = ca.vertcat(e["q"], e["qd"], work_state)
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 500000}
    if not motion.m:
        opts["linear_multistep_method"] = method
    if signal is not None:
        return _smooth(motion, t, p, e, A, r, x, signal, opts, q0, qd0, lam0, stab,
                       lam_start)
    if motion.compiled:
        from .motion_compiled import residual
        dae, solver = residual(motion, stab), _solver(motion)
        fixed = np.r_[p, motion.basis(p)]
        pv = lambda u: np.r_[u, fixed]
    else:
        dae, solver = _dae(motion, e, A, r, x)
        dae["p"], pv = e["u"], (lambda u: u)
    cuts = _piecewise(inputs, t)
    X, Z = [np.r_[q0, qd0, 0.0]], []
    state = X[0]
    z_guess = np.r_[np.zeros(na), lam0]
    grid_out = [t[0]]
    for a, b in zip(cuts[:-1], cuts[1:]):
        pts = [s for s in t if a < s <= b]
        grid = sorted(set(pts) | {b})
        u = _u_at(inputs, 0.5 * (a + b), nu)
        try:
            F = ca.integrator("motion", solver, dae, a, grid, opts)
            args = {"x0": state, "p": pv(u)}
            if motion.m:
                args["z0"] = z_guess
            out = F(**args)
        except RuntimeError as exc:
            raise wrap(f"{motion.model.name}: {solver}", exc) from None
        xf = np.asarray(out["xf"])
        for k, s in enumerate(grid):
            if s in pts:
                X.append(xf[:, k])
                grid_out.append(s)
                if motion.m:
                    Z.append(np.asarray(out["zf"])[:, k])
        state = xf[:, -1]
        if motion.m:
            z_guess = np.asarray(out["zf"])[:, -1]
    return _diagnose(motion, e, np.array(grid_out), np.array(X), lam_start, Z)


def _multipliers_at(motion, e, A, r, q, qd, u):
    """λ at the start, from the KKT system A (q̈, λ) = r under the inputs at t = 0⁺ (the static
    equilibrium's λ differs from it when an input steps at t = 0)."""
    if not motion.m:
        return np.zeros(0)
    Av, rv = ca.Function("kkt", [e["q"], e["qd"], e["u"]], [A, r])(q, qd, u)
    return np.linalg.lstsq(np.asarray(Av), np.asarray(rv).ravel(), rcond=None)[0][-motion.m:]


def _solver(motion):
    """IDAS for the constrained DAE, cvodes for the ODE."""
    return "idas" if motion.m else "cvodes"


def _spline(tau, tf, U):
    """u(τ): cubic B-spline interpolants of the input samples U (a row per time in tf)."""
    return ca.vertcat(*[ca.interpolant(f"u{j}", "bspline", [tf], U[:, j])(tau)
                        for j in range(U.shape[1])])


def _dae(motion, e, A, r, x):
    """(CasADi DAE dict in x = (q, q̇, W), z, the inputs e["u"], solver): IDAS on A z = r with
    z = (q̈, λ) under a constraint, else cvodes on q̈ = A⁻¹ r; Ẇ = the power of
    :meth:`.Motion.power` (inputs and the prescribed coordinates' reactions)."""
    na = len(motion.names)
    if motion.m:
        z = ca.SX.sym("z", na + motion.m)
        return {"x": x, "z": z, "ode": ca.vertcat(e["qd"], z[:na],
                                                  motion.power(e, z[:na], z[na:])),
                "alg": ca.mtimes(A, z) - r}, _solver(motion)
    qdd = ca.solve(A, r)
    return {"x": x, "ode": ca.vertcat(e["qd"], qdd, motion.power(e, qdd))}, _solver(motion)


def _smooth(motion, t, p, e, A, r, x, signal, opts, q0, qd0, lam0, stab, lam_start):
    """The run with a smooth input u(t) (CasADi interpolants of its samples)."""
    tf = np.linspace(t[0], t[-1], 8 * (len(t) - 1) + 1)
    U = _samples(signal, tf)
    na = len(motion.names)
    if motion.compiled:                    # the compiled residual under an MX wrapper
        from .motion_compiled import residual
        f = residual(motion, stab)
        tau, xm = ca.MX.sym("t"), ca.MX.sym("x", f.size1_in(1))
        zm = ca.MX.sym("z", f.size1_in(2))
        res = f(tau, xm, zm, ca.vertcat(_spline(tau, tf, U), p, motion.basis(p)), ca.MX(0, 1))
        dae = {"t": tau, "x": xm, "ode": res[0]}
        dae.update({"z": zm, "alg": res[1]} if motion.m else {})
        solver = _solver(motion)
    else:
        tau = ca.SX.sym("t")
        dae, solver = _dae(motion, e, A, r, x)
        u_t = _spline(tau, tf, U)
        dae = {k: (v if k in ("x", "z") else ca.substitute(v, e["u"], u_t))
               for k, v in dae.items()}
        dae["t"] = tau
    X, Z = [np.r_[q0, qd0, 0.0]], []
    z0 = np.r_[np.zeros(na), lam0]
    diverged = None
    try:                                   # the whole grid at once ...
        F = ca.integrator("motion", solver, dae, float(t[0]), [float(s) for s in t[1:]], opts)
        out = F(x0=X[0], **({"z0": z0} if motion.m else {}))
        X += list(np.asarray(out["xf"]).T)
        Z += list(np.asarray(out["zf"]).T) if motion.m else []
    except RuntimeError:                   # ... else in chunks, up to where it fails
        for lo in range(0, len(t) - 1, CHUNK):
            grid = t[lo + 1:lo + 1 + CHUNK]
            try:
                F = ca.integrator("motion", solver, dae, float(t[lo]),
                                  [float(s) for s in grid], opts)
                out = F(x0=X[-1], **({"z0": z0} if motion.m else {}))
            except RuntimeError as exc:
                if lo == 0:
                    raise wrap(f"{motion.model.name}: {solver}", exc) from None
                diverged = float(t[lo])
                break
            X += list(np.asarray(out["xf"]).T)
            if motion.m:
                Z += list(np.asarray(out["zf"]).T)
                z0 = Z[-1]
    t = t[:len(X)]
    res = _diagnose(motion, e, t, np.array(X), lam_start, Z)
    res["diverged_at"] = diverged
    return res


def _samples(signal, tf):
    """u at the times tf (rows): one call on the array when ``signal`` takes one (checked
    against scalar calls at both ends), else a call per time."""
    scalar = lambda s: np.atleast_1d(np.asarray(signal(s), float)).ravel()
    try:
        U = np.asarray(signal(tf), float)
        U = U.reshape(1, -1) if U.ndim == 1 else U
        if U.ndim == 2 and U.shape[1] == tf.size > 1 and all(
                np.allclose(U[:, k], scalar(tf[k]), rtol=1e-12, atol=0.0) for k in (0, -1)):
            return U.T.copy()
    except (TypeError, ValueError):
        pass
    return np.array([scalar(s) for s in tf]).reshape(len(tf), -1)


def _diagnose(motion, e, t, X, lam_start, Z):
    na = len(motion.names)
    X, W = X[:, :-1], X[:, -1]
    f = ca.Function("post", [e["q"], e["qd"]], [e["T"], e["V"], e["y"]]
                    + ([e["g"]] if motion.m else [])).map(len(X))
    out = [np.asarray(v) for v in f(X[:, :na].T, X[:, na:].T)]
    T, V, Y = out[0].ravel(), out[1].ravel(), out[2].T
    G = out[3].T if motion.m else None
    T, V = np.array(T), np.array(V)
    E = T + V
    scale = max(np.max(np.abs(T)), np.max(np.abs(V - V.min())), 1e-300)
    drift = np.abs(E - E[0] - W)
    lam = np.array([lam_start] + [z[na:] for z in Z]) if motion.m else np.zeros((len(t), 0))
    return {"t": t, "q": X[:, :na], "qd": X[:, na:], "lam": lam, "y": Y,
            "energy": E, "work": W,
            "constraint_residual_max": float(np.max(np.abs(G))) if motion.m else 0.0,
            "energy_drift": float(np.max(drift) / scale)}
