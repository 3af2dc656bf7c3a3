"""Exact time response of a linear model to inputs held over each step (ZOH), many runs at once.

For x' = A x + B u, y = C x + D u with u constant on [t_k, t_k + h), the state advances
exactly by the matrix exponential of the augmented matrix (Van Loan):

    expm([[A, B], [0, 0]] h) = [[A_d, B_d], [0, I]],   x_{k+1} = A_d x_k + B_d u_k,

so there is no integration error at all for held inputs (steps, sampled controllers, Monte
Carlo over input amplitudes or initial states); only rounding. One discretization serves every
run, and the runs advance together as one matrix product per step — this is what makes many
runs of one model cheap. Nonlinear models keep cvodes (:mod:`.simulation`).

    t, Y, X = held_response(model, u, t, p)            # like Model.simulate, y (len(t), outputs)
    Y = held_runs(A, B, C, D, h, U, X0)                # U (runs, steps, inputs) → (runs, steps, outputs)
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from .errors import ConfigError


def zoh(A, B, h):
    """(A_d, B_d) of the exact zero-order-hold discretization with step h [s]."""
    n, m = B.shape
    E = np.zeros((n + m, n + m))
    E[:n, :n], E[:n, n:] = A * h, B * h
    F = sla.expm(E)
    return F[:n, :n], F[:n, n:]


def uniform_step(t) -> float:
    """The step of a uniform, increasing time grid t (s), else ConfigError."""
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2:
        raise ConfigError("t needs at least 2 times")
    h = np.diff(t)
    if np.any(h <= 0) or np.max(np.abs(h - h[0])) > 1e-9 * abs(h[0]) * t.size:
        raise ConfigError("the exact held-input response needs a uniform, increasing t")
    return float(h[0])


def held_runs(A, B, C, D, h, U, X0=None):
    """Outputs (runs, steps, outputs) of runs with inputs U (runs, steps, inputs), input k held
    over [t_k, t_k + h); X0 (runs, states) initial states (default 0). Also the states
    (runs, steps, states)."""
    U = np.asarray(U, float)
    runs, steps, _ = U.shape
    Ad, Bd = zoh(np.asarray(A, float), np.asarray(B, float), h)
    X = np.empty((steps, A.shape[0], runs))
    X[0] = 0.0 if X0 is None else np.asarray(X0, float).T
    Ut = U.transpose(1, 2, 0)                       # (steps, inputs, runs)
    for k in range(steps - 1):
        X[k + 1] = Ad @ X[k] + Bd @ Ut[k]
    Y = np.einsum("oi,kir->rko", C, X) + np.einsum("oi,kir->rko", D, Ut)
    return Y, X.transpose(2, 0, 1)


def held_response(model, u, t, p, zeta=0.0, x0=None):
    """``Model.simulate`` for a truncated linear model, exactly for held inputs: u a callable
    of t (sampled at t_k and held) or samples (len(t), inputs). Returns (t, y, x)."""
    from .simulation import input_samples
    t = np.asarray(t, float)
    h = uniform_step(t)
    A, B, C, D = model.state_space(p, zeta)
    uk = input_samples(u, t, B.shape[1])
    uk = np.vstack([uk, uk[-1:]])                   # the last sample is held at t[-1] too
    Y, X = held_runs(A, B, C, D, h, uk[None], None if x0 is None else np.asarray(x0)[None])
    return t, Y[0], X[0]
