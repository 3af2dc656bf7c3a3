"""The linear plant a controller is designed against: state space at fixed parameters, the
rigid-body reference state, the hub and tip outputs, rigid inertia J and first flexible mode ω₁.

Everything is read through the Model API (``output_kind``, ``state_space``, ``name``), so any
configuration with one torque input, one rigid-body mode and a hub-angle output works. With
motors (first-order armature currents after (q, q̇) in the state) the command is a voltage:
by default one command to every voltage input (all amplifiers fed the same signal, seed 000
App. F), limited to the amplifiers' linear range; ``input`` picks one input instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import ConfigError

@dataclass
class Plant:
    """A linear plant model at fixed parameters (continuous) plus what controllers need."""
    model: object
    p: np.ndarray
    zeta: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    outputs: list
    x_ref: np.ndarray          # state of a unit rigid rotation (hub angle 1 rad, at rest)
    y_ref: np.ndarray          # outputs of that state
    hub: str                   # name of the hub-angle output
    tip: str | None            # name of the tip-position output (None if absent)
    inertia: float             # rigid-body inertia seen by the torque (1 / lim s² θ/u)
    omega1: float              # first flexible frequency [rad/s]
    u_limit: float | None = None   # the command's physical limit (amplifier range), if any
    command: tuple = ()        # the model inputs the command drives

    @property
    def nx(self):
        return self.A.shape[0]

    def output_rows(self, names):
        return self.C[[self.outputs.index(n) for n in names]]

    def discrete(self, ts):
        """Zero-order-hold (Ad, Bd) by the matrix exponential of [[A, B], [0, 0]] ts."""
        n, m = self.B.shape
        E = sla.expm(np.block([[self.A, self.B], [np.zeros((m, n + m))]]) * ts)
        return E[:n, :n], E[:n, n:]


def _command(model, input):
    """Columns of the model's B the one command drives: a named input, else every voltage
    input of a model with motors, else the first torque."""
    if input is not None:
        return [model.input_index(input)]
    if model.electrical_states:
        cols = [i for i, n in enumerate(model.inputs) if model.input_kind(n) == "voltage"]
        if cols:
            return cols
    torques = [i for i, name in enumerate(model.inputs) if model.input_kind(name) == "torque"]
    if not torques:
        raise ConfigError(f"{model.name} has no torque input: these controllers drive one")
    return torques[:1]


def make_plant(model, params=None, zeta=0.01, input=None) -> Plant:
    from ..electromechanical import limits
    p = model.params(params)
    try:
        A, B, C, _D = model.state_space(p, zeta=zeta)
    except ValueError as exc:   # e.g. a method the configuration does not derive
        raise ConfigError(f"{model.name} ({model.method}): {exc}") from None
    cols = _command(model, input)
    B = B[:, cols].sum(axis=1, keepdims=True)   # one command; other inputs stay at zero
    lim = [v for j, v in limits(model, p).items() if j in cols]
    kinds = {o: model.output_kind(o) for o in model.outputs}
    hubs = [o for o in model.outputs if kinds[o] == "hub_angle"]
    tips = [o for o in model.outputs if kinds[o] == "tip_position"]
    if not hubs:
        raise ConfigError(f"{model.name} has no hub_angle output: controllers need one")
    hub = hubs[0]
    ih = model.outputs.index(hub)
    # x = (q, q', currents): the stiffness block S = A[n:2n, :n] (= -M⁻¹K) has the rigid
    # rotation as its null vector and -ω² as its other eigenvalues
    ne = len(model.electrical_states)
    n = (A.shape[0] - ne) // 2
    S = A[n:2 * n, :n]
    w2, V = np.linalg.eig(-S)
    order = np.argsort(np.abs(w2))
    w2, V = w2[order], V[:, order]
    if len(w2) < 2 or abs(w2[0]) > 1e-8 * abs(w2[1]):
        raise ConfigError(f"{model.name}: controllers need exactly one rigid-body mode "
                          f"(smallest stiffness eigenvalues {abs(w2[0]):.3g}, "
                          f"{abs(w2[1]) if len(w2) > 1 else 0:.3g})")
    q = np.real(V[:, 0])
    x_ref = np.r_[q, np.zeros(n + ne)]
    if abs(C[ih] @ x_ref) < 1e-12 * np.max(np.abs(C[ih])) * np.max(np.abs(q)):
        raise ConfigError(f"{model.name}: the rigid mode does not move output {hub!r}")
    x_ref = x_ref / (C[ih] @ x_ref)
    x_ref[np.abs(x_ref) < 1e-14 * np.max(np.abs(x_ref))] = 0.0
    y_ref = C @ x_ref
    omega1 = float(np.sqrt(abs(w2[1].real)))
    # rigid inertia from the low-frequency asymptote of θ/u (with motors, the back-emf damps
    # the rigid motion: read |s² θ/u| a decade below ω1, above the back-emf pole)
    s0 = 1j * omega1 * (0.1 if ne else 1e-4)
    g = (C[ih] @ np.linalg.solve(s0 * np.eye(len(A)) - A, B[:, 0])).item()
    inertia = float(1.0 / abs(g * s0 ** 2)) if ne else float(1.0 / (g * s0 ** 2).real)
    return Plant(model, p, zeta, A, B, C, list(model.outputs), x_ref, y_ref, hub,
                 tips[0] if tips else None, inertia, omega1, min(lim) if lim else None,
                 tuple(model.inputs[j] for j in cols))
