"""Time response of a Ritz model whose parameters vary in time (a hub spinning up).

    M(p(t)) q̈ + K(p(t)) q = B(p(t)) u(t),   y = C q,

with M, K, B, C from the generated functions at p(t) (``Model.ritz``, prescribed coordinates
imposed) on the output grid, interpolated linearly in time: e.g. the beam of a hub that spins up, whose centrifugal stiffening and
softening follow the rate θ̇(t) (parameter ``Omega`` of a stiffened model; the hub's angular
acceleration θ̈(t) its prescribed input). Integrated by scipy's LSODA (stiff/non-stiff
switching); not cvodes: the matrices are numeric at each step, not one CasADi expression.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .errors import SolverError


def simulate_varying(model, t, params, inputs, rtol=1e-6, atol=1e-9):
    """(t, y) of a Ritz model: ``params(τ)`` → {name: value} overrides, ``inputs(τ)`` → input
    vector u(τ); y has one column per output (``model.outputs`` order). Zero initial state.

    M, K, B are evaluated at the output times ``t`` and interpolated linearly in between
    (error O(Δt² d²K/dt²): take t fine enough for the parameters' variation)."""
    t = np.asarray(t, float)
    mats = [model.ritz(model.params(params(tau))) for tau in t]
    Ms, Ks, Bs = (np.array([m[i] for m in mats]) for i in range(3))
    C = mats[0][3]
    n = Ms.shape[1]

    def at(tau):
        k = int(np.clip(np.searchsorted(t, tau) - 1, 0, len(t) - 2))
        w = (tau - t[k]) / (t[k + 1] - t[k])
        return [(1 - w) * A[k] + w * A[k + 1] for A in (Ms, Ks, Bs)]

    def rhs(tau, x):
        M, K, B = at(tau)
        q, v = x[:n], x[n:]
        a = np.linalg.solve(M, B @ np.atleast_1d(inputs(tau)) - K @ q)
        return np.concatenate([v, a])

    sol = solve_ivp(rhs, (t[0], t[-1]), np.zeros(2 * n), t_eval=t, method="LSODA",
                    rtol=rtol, atol=atol)
    if not sol.success:
        raise SolverError(f"{model.name} ({model.method}): {sol.message}")
    return sol.t, (C @ sol.y[:n]).T


def spinup_profile(rate, period):
    """θ̇(t) = (Ω_s/T)(t − (T/2π) sin(2πt/T)) for t < T, Ω_s after, and θ̈(t) (Kane, Ryan &
    Banerjee 1987): a smooth spin-up from rest to Ω_s in T."""
    def theta_dot(tau):
        if tau >= period:
            return rate
        return rate / period * (tau - period / (2 * np.pi) * np.sin(2 * np.pi * tau / period))

    def theta_ddot(tau):
        return 0.0 if tau >= period else rate / period * (1 - np.cos(2 * np.pi * tau / period))
    return theta_dot, theta_ddot
