"""LQG pieces: LQR weights from the plant's hub/tip rows, Newton–Kleinman (numeric and
differentiable CasADi), the Kalman predictor, and :func:`design_lqg` (python-control's
``dlqr``/``dlqe`` or ``lqr``/``lqe``).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import scipy.linalg as sla

from ..errors import ConfigError
from .controllers import GAINS
from .plant import rate_defaults

def defaults(ctrl: Controller, plant: Plant):
    """Default gains/options from the plant: rigid inertia J and first flexible frequency ω1.

    Hub loop at bandwidth ωc = ω1/4 with damping 0.8: kp = J ωc², kd = 1.6 J ωc, ki = kp ωc/10,
    derivative filter tf = 1/(10 ω1)... bounded below by 2 samples. Torque limit u_max = 10 J
    (10 rad/s² of rigid acceleration) unless given.
    """
    if ctrl.kind == "rate":
        return rate_defaults(ctrl, plant)
    J, w1, ts = plant.inertia, plant.omega1, ctrl.sample_time
    wc = w1 / 4
    g = {"kp": J * wc ** 2, "kd": 1.6 * J * wc}
    o = {"tf": max(1.0 / (10 * w1), 2 * ts)}
    if ctrl.kind == "pid":
        g["ki"] = g["kp"] * wc / 10
        o["tt"] = math.sqrt(g["kd"] / g["kp"] * 1 / (g["ki"] / g["kp"]))
    if ctrl.kind == "pd_tip":
        # tip deflection rate feedback damps the first flexible mode (δ lags the hub)
        g["kt"] = 0.0
        g["ktd"] = -0.5 * g["kd"] / abs(plant.y_ref[plant.outputs.index(plant.tip)])
    if ctrl.kind == "lqg":
        # Bryson-style: 0.01 rad hub error ~ 0.2 (in) tip deflection ~ 0.5 rad/s ~ 10 J torque
        o.update({"q_theta": 1.0 / 0.01 ** 2, "q_tip": 1.0 / 0.2 ** 2, "q_rate": 1.0 / 0.5 ** 2,
                  "q_tip_rate": 0.0, "q_state": 0.0,
                  "r": 1.0 / (10 * J) ** 2, "w_process": (1.0 * J) ** 2,
                  "v_theta": 1e-4 ** 2, "v_tip": 1e-3 ** 2})
        o = {k: v for k, v in o.items() if k != "tf"}
        o["kleinman"] = 12
        g = {k: o.pop(k) for k in GAINS["lqg"]}
    return g, o



def _weight_parts(plant, A, opts):
    """Q = q_theta Qθ + q_tip Qδ + q_rate Qω + fixed (tip-deflection rate, diagonal)."""
    ih = plant.outputs.index(plant.hub)
    Ch = plant.C[ih:ih + 1]
    n = len(A)
    parts = {"q_theta": Ch.T @ Ch, "q_rate": (Ch @ A).T @ (Ch @ A),
             "q_tip": np.zeros((n, n)), "fixed": opts["q_state"] * np.eye(n)}
    if plant.tip is not None:
        it = plant.outputs.index(plant.tip)
        Cd = plant.C[it:it + 1] - plant.y_ref[it] * Ch       # tip deflection
        parts["q_tip"] = Cd.T @ Cd
        parts["fixed"] = parts["fixed"] + opts["q_tip_rate"] * (Cd @ A).T @ (Cd @ A)
    return parts


def _weights_lqg(opts, plant, outs, A):
    parts = _weight_parts(plant, A, opts)
    Q = sum(opts[k] * parts[k] for k in ("q_theta", "q_tip", "q_rate")) + parts["fixed"]
    nm = {plant.hub: opts["v_theta"]}
    if plant.tip:
        nm[plant.tip] = opts["v_tip"]
    RN = np.diag([nm.get(o, opts["v_tip"]) for o in outs])
    return Q, np.array([[opts["r"]]]), RN


def kleinman_numeric(A, B, Q, r, K0, discrete=True, iterations=100, tol=1e-13):
    """Newton–Kleinman with scipy's Lyapunov solvers (O(n³) per step), to convergence."""
    K = np.asarray(K0, float)
    for _ in range(iterations):
        Acl = A - B @ K
        rhs = Q + r * K.T @ K
        if discrete:
            P = sla.solve_discrete_lyapunov(Acl.T, rhs)
            Kn = (B.T @ P @ A) / (r + (B.T @ P @ B).item())
        else:
            P = sla.solve_continuous_lyapunov(Acl.T, -rhs)
            Kn = (B.T @ P) / r
        done = np.max(np.abs(Kn - K)) <= tol * np.max(np.abs(Kn))
        K = Kn
        if done:
            break
    return K


def kleinman(A, B, Q, r, K0, iterations, discrete=True):
    """LQR gain by Newton–Kleinman iteration from a stabilizing K0 (CasADi, differentiable):
    P from the Lyapunov equation of A - B K (Kronecker form), then K = (r + BᵀPB)⁻¹BᵀPA
    (continuous: K = BᵀP / r). Converges quadratically to the Riccati solution."""
    n = A.shape[0]
    K = K0
    I = ca.DM.eye(n)
    for _ in range(iterations):
        Acl = A - ca.mtimes(B, K)
        rhs = Q + r * ca.mtimes(K.T, K)
        if discrete:
            M = ca.DM.eye(n * n) - ca.kron(Acl.T, Acl.T)
        else:
            M = -(ca.kron(I, Acl.T) + ca.kron(Acl.T, I))
        P = ca.reshape(ca.solve(M, ca.vec(rhs), "lapackqr", {}), n, n)
        P = 0.5 * (P + P.T)
        if discrete:
            K = ca.mtimes(B.T, ca.mtimes(P, A)) / (r + ca.mtimes(B.T, ca.mtimes(P, B)))
        else:
            K = ca.mtimes(B.T, P) / r
    return K


def _process_noise(B, opts):
    """Torque disturbance of variance w_process through B (plus a 1e-12 floor), symmetric."""
    Q = opts["w_process"] * (B @ B.T)
    Q = 0.5 * (Q + Q.T) + 1e-12 * np.max(np.abs(Q)) * np.eye(len(Q))
    return Q


def design_lqg(ctrl, plant, outs, opts, kalman=True):
    """(K, L, model A/B, Cy) of the LQG controller: discrete (ZOH plant) or continuous.
    ``kalman=False``: L is None (the predictor does not depend on the LQR weights)."""
    import control
    Cy = plant.output_rows(outs)
    disc = ctrl.time_domain == "discrete"
    A, B = plant.discrete(ctrl.sample_time) if disc else (plant.A, plant.B)
    lqr, lqe = (control.dlqr, control.dlqe) if disc else (control.lqr, control.lqe)
    Q, R, RN = _weights_lqg(opts, plant, outs, plant.A)
    try:
        K = np.asarray(lqr(A, B, Q, R)[0], float)
    except (ValueError, np.linalg.LinAlgError):
        # the Schur-vector Riccati solver gives up on some weightings: start from the default
        # weights and follow Newton–Kleinman (monotone from any stabilizing gain)
        g0, _ = defaults(ctrl, plant)
        Q0, R0, _ = _weights_lqg({**opts, **g0}, plant, outs, plant.A)
        K0 = np.asarray(lqr(A, B, Q0, R0)[0], float)
        K = kleinman_numeric(A, B, Q, float(R[0, 0]), K0, disc)
        if not np.all(np.isfinite(K)) or (np.max(np.abs(np.linalg.eigvals(A - B @ K))) >= 1
                                          if disc else np.linalg.eigvals(A - B @ K).real.max() >= 0):
            raise ConfigError("lqg: the LQR Riccati equation has no stabilizing solution for "
                              "these weights") from None
    if not kalman:
        return K, None, A, B, Cy
    try:
        L = np.asarray(lqe(A, np.eye(len(A)), Cy, _process_noise(B, opts), RN)[0], float)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ConfigError(f"lqg: Kalman filter design failed ({exc}); check the noise "
                          f"variances") from None
    return K, L, A, B, Cy




KLEINMAN_MAX_STATES = 16   # above: the Kronecker-form Lyapunov solve (n² unknowns) is too big


class LqrGain(ca.Callback):
    """K(q_theta, q_tip, q_rate, r) of the LQR (``control.dlqr``/``lqr``) as a CasADi
    function, for plants too large for the differentiable Kleinman graph; its derivatives are
    CasADi's central finite differences (4 weights: 8 Riccati solves per Jacobian)."""

    def __init__(self, name, A, B, parts, discrete):
        ca.Callback.__init__(self)
        self.A, self.B, self.parts, self.discrete = A, B, parts, discrete
        self.construct(name, {"enable_fd": True, "fd_method": "central"})

    def get_n_in(self): return 1
    def get_n_out(self): return 1
    def get_sparsity_in(self, i): return ca.Sparsity.dense(4)
    def get_sparsity_out(self, i): return ca.Sparsity.dense(1, self.A.shape[0])

    def eval(self, arg):
        import control
        q = np.asarray(arg[0], float).ravel()
        cache = self.__dict__.setdefault("_cache", {})
        if q.tobytes() in cache:    # f, g and their derivatives ask for the same points
            return [ca.DM(cache[q.tobytes()])]
        if len(cache) > 256:
            cache.clear()
        Q = sum(q[i] * self.parts[k] for i, k in enumerate(("q_theta", "q_tip", "q_rate"))) \
            + self.parts["fixed"]
        lqr = control.dlqr if self.discrete else control.lqr
        try:
            K = np.asarray(lqr(self.A, self.B, Q, np.array([[q[3]]]))[0], float)
        except (ValueError, np.linalg.LinAlgError):
            K = np.full((1, self.A.shape[0]), np.nan)   # IPOPT backs off a NaN trial point
        cache[q.tobytes()] = K
        return [ca.DM(K)]
