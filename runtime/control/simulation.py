"""Reference profiles and closed-loop simulation: exact sampled (ZOH, numpy) and continuous
plant (CasADi cvodes over each sample, torque held) with the discrete controller.

A loop is excited by a reference slew r(t) of the hub angle (tracking loops) or by a named
maneuver of the configuration acting on a disturbance input d(t) (regulators, r = 0):
:func:`excitation` gives both on the sample grid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ..errors import ConfigError, SolverError
from .realization import Realization

def slew(amplitude, move_time, horizon, ts, profile="cycloidal"):
    """Rest-to-rest hub-angle reference on the sample grid t_k = k ts, k = 0..N."""
    if move_time <= 0 or horizon < move_time:
        raise ConfigError("slew: need 0 < move_time <= horizon")
    N = int(round(horizon / ts))
    t = np.arange(N + 1) * ts
    if profile == "step":
        r = np.full(N + 1, float(amplitude))
    elif profile == "cycloidal":
        s = np.clip(t / move_time, 0.0, 1.0)
        r = amplitude * (s - np.sin(2 * np.pi * s) / (2 * np.pi))
    else:
        raise ConfigError(f"unknown slew profile {profile!r} (cycloidal, step)")
    return t, r


@dataclass
class Excitation:
    """Samples t_k = k T (k = 0..N) of the reference r and the disturbances d (columns of
    ``plant.Bw``, held over [t_k, t_k+1)); ``end``: when the slew or maneuver is over [s]."""
    t: np.ndarray
    r: np.ndarray
    d: np.ndarray | None
    end: float


def maneuver_samples(plant, name, ts, horizon):
    """Disturbance samples of the configuration's maneuver ``name``: the input profile u(t)
    (``[maneuvers.<name>]``, piecewise constant) at mid-sample, so a profile whose breakpoints
    lie on the sample grid is held exactly; columns of ``plant.Bw``; ``horizon`` None: the
    maneuver's end. Returns (t, d, t_end)."""
    from ..maneuver import profile
    u, t_end = profile(plant.model, name)
    horizon = t_end if horizon is None else horizon
    if horizon < t_end:
        raise ConfigError(f"horizon {horizon:g} s is shorter than maneuver {name} "
                          f"({t_end:g} s)")
    N = int(round(horizon / ts))
    t = np.arange(N + 1) * ts
    cols = [plant.model.input_index(n) for n in plant.model.inputs if n not in plant.command]
    d = np.array([u((k + 0.5) * ts)[cols] for k in range(N + 1)])
    return t, d, t_end


def excitation(plant, ref, ts) -> Excitation:
    """The samples of ``ref`` (a :class:`.tuning.Slew`: a slew, or a maneuver)."""
    if ref.profile == "maneuver":
        t, d, end = maneuver_samples(plant, ref.maneuver, ts, ref.horizon)
        return Excitation(t, np.zeros(len(t)), d, end)
    t, r = slew(ref.amplitude, ref.move_time, ref.horizon, ts, ref.profile)
    return Excitation(t, r, None, ref.move_time)


@dataclass
class Trajectory:
    """A sampled closed-loop run: times, reference, every output, applied and unsaturated command,
    controller inputs, plant state."""
    t: np.ndarray
    r: np.ndarray
    y: np.ndarray        # plant outputs at t_k (all outputs of the model)
    u: np.ndarray        # applied torque on [t_k, t_k+1)
    v: np.ndarray        # unsaturated command
    w: np.ndarray        # controller inputs (r, y_used)
    x: np.ndarray        # plant state at t_k
    outputs: list

    def output(self, name):
        """Samples of one output by name."""
        return self.y[:, self.outputs.index(name)]


def simulate_discrete(plant, real: Realization, r, x0=None, saturate=True, exact_order=False,
                      single=False, d=None):
    """Exact sampled closed loop with the ZOH plant: x_{k+1} = Ad x_k + Bd u_k + Bwd d_k
    (numpy; ``d``: disturbance samples, columns of ``plant.Bw``). ``exact_order``: the
    controller in the generated C's operation order; ``single``: in its float32 arithmetic
    (plant in double)."""
    Ad, Bd, Bwd = plant.discrete_all(real.ts)
    idx = [plant.outputs.index(o) for o in real.inputs[1:]]
    N = len(r) - 1
    x = np.zeros(plant.nx) if x0 is None else np.asarray(x0, float)
    xc = real.init()
    Y, U, V, W, X = [], [], [], [], []
    real_u = real if saturate else replace(real, u_max=math.inf)
    step = real_u.step_single if single else real_u.step if exact_order else real_u.step_fast
    for k in range(N + 1):
        y = plant.C @ x
        w = np.r_[r[k], y[idx]]
        if single:
            w = w.astype(np.float32).astype(float)
        u, v, xc = step(xc, w)
        Y.append(y), U.append(u), V.append(v), W.append(w), X.append(x)
        x = Ad @ x + Bd[:, 0] * u
        if d is not None:
            x = x + Bwd @ d[k]
    t = np.arange(N + 1) * real.ts
    return Trajectory(t, np.asarray(r), np.array(Y), np.array(U), np.array(V), np.array(W),
                      np.array(X), plant.outputs)


def _plant_ode(plant, nonlinear=True):
    """x' = A x + B u + Bw d for cvodes, u = (command, disturbances): the plant's state space
    (the model's, with its modal damping) at the plant's parameters; with ``nonlinear`` and a
    model that has nonlinear laws (Coulomb friction), the model's nonlinear right-hand side,
    the command on the plant's inputs (not for a regulator's cut plant)."""
    from ..electromechanical import nonlinear as laws
    Bw = plant.Bw if plant.Bw is not None else np.zeros((plant.nx, 0))
    Ball = np.hstack([plant.B, Bw])
    x, u = ca.SX.sym("x", plant.nx), ca.SX.sym("u", Ball.shape[1])
    m = plant.model
    if nonlinear and plant.command and plant.keep is None and laws(m):
        from ..simulation import right_hand_side
        dist = iter(range(1, Ball.shape[1]))
        us = ca.vertcat(*[u[0] if name in plant.command else u[next(dist)]
                          for name in m.inputs])
        return right_hand_side(m, plant.p, plant.zeta, x, us)[0], x, u
    return ca.mtimes(ca.DM(plant.A), x) + ca.mtimes(ca.DM(Ball), u), x, u


def simulate(plant, real: Realization, r, x0=None, saturate=True, rtol=1e-10, atol=1e-12,
             progress=None, d=None, nonlinear=True):
    """Continuous plant (cvodes over each sample, command and disturbances ``d`` held) +
    discrete controller; the model's nonlinear laws (friction) included unless
    ``nonlinear`` is false."""
    ode, x, u = _plant_ode(plant, nonlinear)
    nd = u.shape[0] - 1
    F = ca.integrator("plant", "cvodes", {"x": x, "u": u, "ode": ode}, 0.0, real.ts,
                      {"abstol": atol, "reltol": rtol})
    idx = [plant.outputs.index(o) for o in real.inputs[1:]]
    N = len(r) - 1
    xk = np.zeros(plant.nx) if x0 is None else np.asarray(x0, float)
    xc = real.init()
    real_u = real if saturate else replace(real, u_max=math.inf)
    Y, U, V, W, X = [], [], [], [], []
    for k in range(N + 1):
        y = plant.C @ xk
        w = np.r_[r[k], y[idx]]
        uk, vk, xc = real_u.step_fast(xc, w)
        Y.append(y), U.append(uk), V.append(vk), W.append(w), X.append(xk)
        if k < N:
            try:
                dk = d[k] if d is not None else np.zeros(nd)
                xk = F(x0=xk, u=np.r_[uk, dk])["xf"].full().ravel()
            except RuntimeError as exc:
                raise SolverError(f"closed loop: cvodes failed over sample {k} "
                                  f"(t = {k * real.ts:g} s): {str(exc).splitlines()[0]}") from None
        if progress and k and k % 1000 == 0:
            progress(f"simulated {k}/{N} samples")
    t = np.arange(N + 1) * real.ts
    return Trajectory(t, np.asarray(r), np.array(Y), np.array(U), np.array(V), np.array(W),
                      np.array(X), plant.outputs)


