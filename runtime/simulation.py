"""Time response of a truncated model by CasADi's cvodes (inputs held over each interval).

Linear part: ẋ = A x + B u of :func:`.response.full_state_space` (with armature currents when
the configuration has motors). Inputs that saturate (an amplifier's linear range, metadata
``electromechanical.limits``) are clipped, u ← clip(u, ±limit), when ``saturate``. Nonlinear
laws the linear analysis omits close their internal channel on the rate of an internal output,
ẏ_r = C_r A x (positions only, C_r B = 0); Coulomb friction (seed 000 p. 15) is regularised,

    T_f = −T_c tanh(ẏ_r / v_ε),

which tends to −T_c sgn(ẏ_r) as v_ε → 0 (see :mod:`.friction_study` for the convergence).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from . import electromechanical as em
from .errors import ConfigError, SolverError

FRICTION_EPS = 1e-4        # rad/s: default regularisation of sgn(θ̇)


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


def right_hand_side(model, p, zeta, xs, us, friction_eps=FRICTION_EPS, nonlinear=True):
    """ẋ as a CasADi expression of the state and the user's inputs, nonlinear laws included
    (unless ``nonlinear`` is false: the linear model); returns (ẋ, C of the user's outputs)."""
    from .response import full_state_space
    A, B, C = full_state_space(model, p, zeta)
    ii, oo = em.public_inputs(model.meta), em.public_outputs(model.meta)
    rhs = ca.mtimes(ca.DM(A), xs) + ca.mtimes(ca.DM(B[:, ii]), us)
    names_in = model.mechanical_inputs
    names_out = model.mechanical_outputs
    params = list(model.parameter_names)
    for law in em.nonlinear(model) if nonlinear else []:
        if law["law"] != "coulomb":
            raise ConfigError(f"unknown nonlinear law {law['law']!r}")
        if not friction_eps > 0:
            raise ConfigError("the friction regularisation v_eps must be > 0")
        b = B[:, names_in.index(law["channel"])]
        rate = C[names_out.index(law["rate"])] @ A
        level = float(p[params.index(law["level"])])
        rhs += ca.DM(b) * (-level * ca.tanh(ca.mtimes(ca.DM(rate).T, xs) / friction_eps))
    return rhs, C[oo]


def simulate(model, u, t, p, zeta=0.0, x0=None, rtol=1e-10, atol=1e-12, saturate=True,
             friction_eps=FRICTION_EPS, nonlinear=True):
    nx_in = len(model.inputs)
    uk = input_samples(u, t, nx_in)
    if saturate:
        for j, lim in em.limits(model, p).items():
            uk[:, j] = np.clip(uk[:, j], -lim, lim)
    from .response import full_state_space
    nx = full_state_space(model, p, zeta)[0].shape[0]
    xs, us = ca.SX.sym("x", nx), ca.SX.sym("u", nx_in)
    rhs, C = right_hand_side(model, p, zeta, xs, us, friction_eps, nonlinear)
    dae = {"x": xs, "u": us, "ode": rhs}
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
