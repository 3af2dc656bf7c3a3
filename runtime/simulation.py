"""Time response of a truncated model by CasADi's cvodes (inputs held over each interval)."""
from __future__ import annotations

import casadi as ca
import numpy as np

from .errors import ConfigError, SolverError


def ode_function(model, params=None, zeta=0.0) -> ca.Function:
    """Function (x, u) -> x' = A x + B u of the model at the given parameters."""
    A, B, _, _ = model.state_space(params, zeta)
    x, u = ca.SX.sym("x", A.shape[0]), ca.SX.sym("u", B.shape[1])
    return ca.Function(f"{model.name}_ode", [x, u], [ca.mtimes(ca.DM(A), x) +
                                                     ca.mtimes(ca.DM(B), u)],
                       ["x", "u"], ["xdot"])


def input_samples(u, t, n_inputs):
    """(len(t) − 1) × n_inputs samples of u: a callable of t, a constant, or samples on t."""
    if callable(u):
        uk = np.array([np.atleast_1d(np.asarray(u(tt), float)) for tt in t[:-1]])
    elif np.ndim(u) == 0:
        uk = np.full((len(t) - 1, n_inputs), float(u))
    elif len(u) == len(t):
        uk = np.asarray(u, float).reshape(len(t), -1)[:-1]
    else:
        raise ConfigError(f"u: {len(u)} samples for {len(t)} times")
    if uk.shape[1] != n_inputs:
        raise ConfigError(f"u has {uk.shape[1]} columns for {n_inputs} inputs")
    return uk


def simulate(model, u, t, p, zeta=0.0, x0=None, rtol=1e-10, atol=1e-12):
    A, B, C, _ = model.state_space(p, zeta)
    uk = input_samples(u, t, B.shape[1])
    nx = A.shape[0]
    xs, us = ca.SX.sym("x", nx), ca.SX.sym("u", B.shape[1])
    dae = {"x": xs, "u": us, "ode": ca.mtimes(ca.DM(A), xs) + ca.mtimes(ca.DM(B), us)}
    F = ca.integrator("sim", "cvodes", dae, float(t[0]), t[1:],
                      {"abstol": atol, "reltol": rtol, "max_num_steps": 100000})
    x0 = np.zeros(nx) if x0 is None else np.asarray(x0, float)
    try:
        X = np.hstack([x0.reshape(-1, 1), F(x0=x0, u=uk.T)["xf"].full()])
    except RuntimeError as exc:
        raise SolverError(f"cvodes failed for {model.name} ({model.method}) at "
                          f"p = {np.array2string(np.asarray(p), precision=4)}: "
                          f"{str(exc).splitlines()[-1][:120]}") from None
    return t, (C @ X).T, X.T
