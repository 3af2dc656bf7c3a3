"""Linearisation of a large-motion model (:mod:`.motion`) about an equilibrium or a steady
motion, and its modes.

Reference motion: the static equilibrium of :func:`.motion_run.static_equilibrium` — the
joints held by the constant torques that balance gravity (their angles the configuration's),
amplitudes and contact force in equilibrium — or, with ``prescribed_joints``, the steady
rotation (joints at their rates, amplitudes in equilibrium in the rotating arm). About it,

    M δq̈ + C δq̇ + K δq = 0,   M = M(q₀), C = ∂h/∂q̇, K = ∂(h − Q u₀ − Gᵀλ₀)/∂q,

over the coordinates that are not prescribed; with constraints δq = Z δξ, Z a basis of the
null space of G(q₀) (orthonormal, from the SVD), so that Zᵀ M Z etc. act on the motions the
constraint allows. Frequencies are the imaginary parts of the eigenvalues of the first-order
form (gyroscopic C included); zero eigenvalues (a free base: a cyclic joint) are counted
apart.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.linalg import eig, null_space

from .motion_run import static_equilibrium


def linearize(motion, p, u0=None):
    """(M, C, K, info) about the reference motion of the module docstring; ``info`` holds q₀,
    q̇₀, λ₀, the coordinate names kept and, with constraints, the null-space basis Z."""
    q0, lam0, _ = static_equilibrium(motion, p, u0)
    qd0 = motion.initial_rates(p)
    e = motion.expressions(p)
    u0 = np.zeros(len(motion.input_names)) if u0 is None else np.asarray(u0, float)
    force = e["h"] - e["Qu"]
    if motion.m:
        force = force - ca.mtimes(e["G"].T, ca.DM(lam0))
    f = ca.Function("lin", [e["q"], e["qd"], e["u"]],
                    [e["M"], ca.jacobian(force, e["qd"]), ca.jacobian(force, e["q"])]
                    + ([e["G"]] if motion.m else []))
    out = [np.asarray(v) for v in f(q0, qd0, u0)]
    keep = [k for k, n in enumerate(motion.names) if n not in motion.given]
    M, C, K = (a[np.ix_(keep, keep)] for a in out[:3])
    info = {"q0": q0, "qd0": qd0, "lam0": lam0, "names": [motion.names[k] for k in keep]}
    if motion.m:
        Z = null_space(out[3][:, keep])
        M, C, K = (Z.T @ a @ Z for a in (M, C, K))
        info["Z"] = Z
    return M, C, K, info


def modes(M, C, K, rigid_tol=1e-6):
    """Natural frequencies ω [rad/s] (ascending), damping ratios, and the counts of zero and
    divergent eigenvalues of M ẍ + C ẋ + K x = 0."""
    n = M.shape[0]
    Minv = np.linalg.solve(M, np.eye(n))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    s = eig(A, right=False)
    scale = max(np.abs(s).max(), 1.0)
    zero = np.abs(s) < rigid_tol * scale
    osc = (~zero) & (s.imag > rigid_tol * scale)
    div = (~zero) & (np.abs(s.imag) <= rigid_tol * scale) & (s.real > 0)
    order = np.argsort(np.abs(s[osc]))
    w = np.abs(s[osc])[order]
    zeta = (-s[osc].real / np.abs(s[osc]))[order]
    return {"omega": w, "zeta": zeta, "zero": int(zero.sum()), "divergent": int(div.sum()),
            "divergent_rates": np.sort(s[div].real)}


def ritz(model, p):
    """(M, K, B, C) of the linearised galerkin model in the coordinates the constraint allows
    (δq = Z δξ): B = Zᵀ Q, C the rows ∂y/∂q Z of the declared outputs about the reference; a
    multiplier output (the contact force) has a feedthrough from the inputs in the linear
    model and is left out (a zero row)."""
    import casadi as ca
    from .motion import Motion
    motion = Motion(model, modes=model.n)
    M, C, K, info = linearize(motion, p)
    e = motion.expressions(p)
    f = ca.Function("rows", [e["q"], e["qd"]], [ca.jacobian(e["y"], e["q"]), e["Q"]])
    dy, Q = (np.asarray(a) for a in f(info["q0"], info["qd0"]))
    keep = [motion.names.index(n) for n in info["names"]]
    Z = info.get("Z", np.eye(len(keep)))
    B = Z.T @ Q[keep, :]
    rows, k = [], 0
    for o in model.meta["motion"]["outputs"]:
        if o["multiplier"] is not None:
            rows.append(np.zeros(Z.shape[1]))
        else:
            rows.append(dy[k, keep] @ Z)
            k += 1
    return M, K, B, np.array(rows)
