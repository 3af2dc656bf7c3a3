"""Time response of a Ritz model whose parameters vary in time (a hub spinning up).

    M(p(t)) q̈ + K(p(t)) q = B(p(t)) u(t),   y = C q,

with M, K, B, C from the generated functions (``Model.ritz``, prescribed coordinates imposed):
e.g. the beam of a hub that spins up, whose centrifugal stiffening and softening follow the
rate θ̇(t) (parameter ``Omega`` of a stiffened model; the hub's angular acceleration θ̈(t) its
prescribed input). The energies are quadratic in a rate, so each matrix is a polynomial of
degree ≤ 2 in the varying parameter v: A(v) = A₀ + v A₁ + v² A₂, read from the generated
functions at v = 0, 1, 2 and checked at a fourth value (a parameter that enters otherwise is a
one-line error). v(t) and u(t) are sampled on a grid 8× finer than the output and interpolated
linearly (CasADi interpolants), and the ODE is integrated by CasADi's cvodes.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .errors import ConfigError, SolverError

REFINE = 8


def _polynomial(model, base, name):
    """(M, K, B) coefficient triples [(A₀, A₁, A₂)] in parameter ``name`` and C."""
    mats = [model.ritz(model.params({**base, name: v}))[:3] for v in (0.0, 1.0, 2.0, 3.0)]
    C = model.ritz(model.params({**base, name: 0.0}))[3]
    out = []
    for i in range(3):
        a0, a1, a2, a3 = (np.asarray(m[i], float) for m in mats)
        c2 = (a2 - 2 * a1 + a0) / 2.0
        c1 = a1 - a0 - c2
        pred = a0 + 3 * c1 + 9 * c2
        if np.abs(pred - a3).max() > 1e-9 * max(np.abs(a3).max(), 1e-300):
            raise ConfigError(f"{model.name}: parameter {name} does not enter the model as a "
                              "polynomial of degree <= 2; cannot vary it in time")
        out.append((a0, c1, c2))
    return out, C


def simulate_varying(model, t, params, inputs, rtol=1e-8, atol=1e-10):
    """(t, y) of a Ritz model: ``params(τ)`` → {name: value} (one parameter varies; the others
    are held at their values at t[0]), ``inputs(τ)`` → input vector u(τ); y has one column
    per output (``model.outputs`` order). Zero initial state; cvodes (module docstring)."""
    t = np.asarray(t, float)
    p0 = params(t[0])
    varying = [k for k in p0 if any(params(tau)[k] != p0[k] for tau in t[:: max(1, len(t) // 50)])]
    if len(varying) > 1:
        raise ConfigError(f"only one parameter can vary in time, got {', '.join(varying)}")
    name = varying[0] if varying else next(iter(p0))
    base = {k: v for k, v in p0.items() if k != name}
    (Mc, Kc, Bc), C = _polynomial(model, base, name)
    tf = np.linspace(t[0], t[-1], REFINE * (len(t) - 1) + 1)
    v_of = ca.interpolant("v", "linear", [tf], np.array([params(s)[name] for s in tf], float))
    U = np.array([np.atleast_1d(inputs(s)) for s in tf], float)
    n, m = Mc[0].shape[0], U.shape[1]
    u_of = [ca.interpolant(f"u{j}", "linear", [tf], U[:, j]) for j in range(m)]
    tau, x = ca.SX.sym("t"), ca.SX.sym("x", 2 * n)
    v = v_of(tau)
    u = ca.vertcat(*[f(tau) for f in u_of])
    M, K, B = (ca.DM(a0) + v * ca.DM(a1) + v ** 2 * ca.DM(a2) for a0, a1, a2 in (Mc, Kc, Bc))
    q, qd = x[:n], x[n:]
    ode = ca.vertcat(qd, ca.solve(M, ca.mtimes(B, u) - ca.mtimes(K, q)))
    try:
        F = ca.integrator("varying", "cvodes", {"t": tau, "x": x, "ode": ode}, float(t[0]),
                          [float(s) for s in t[1:]], {"abstol": atol, "reltol": rtol,
                                                       "max_num_steps": 200000})
        X = np.asarray(F(x0=np.zeros(2 * n))["xf"])
    except RuntimeError as exc:
        raise SolverError(f"{model.name} ({model.method}): cvodes: "
                          f"{str(exc).splitlines()[0]}") from None
    Q = np.hstack([np.zeros((n, 1)), X[:n]])
    return t, (C @ Q).T


def _scalar(a):
    """A float for a 0-d result, the array otherwise."""
    return float(a) if a.ndim == 0 else a


def spinup_profile(rate, period):
    """θ̇(t) = (Ω_s/T)(t − (T/2π) sin(2πt/T)) for t < T, Ω_s after, and θ̈(t) (Kane, Ryan &
    Banerjee 1987): a smooth spin-up from rest to Ω_s in T (both take a time or an array
    of times)."""
    def theta_dot(tau):
        tau = np.asarray(tau, float)
        ramp = rate / period * (tau - period / (2 * np.pi) * np.sin(2 * np.pi * tau / period))
        return _scalar(np.where(tau >= period, rate, ramp))

    def theta_ddot(tau):
        tau = np.asarray(tau, float)
        ramp = rate / period * (1 - np.cos(2 * np.pi * tau / period))
        return _scalar(np.where(tau >= period, 0.0, ramp))
    return theta_dot, theta_ddot
