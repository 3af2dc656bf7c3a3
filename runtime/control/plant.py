"""The linear plant a controller is designed against: state space at fixed parameters, the
rigid-body reference state, the hub and tip outputs, rigid inertia J and first flexible mode ω₁.

Everything is read through the Model API (``output_kind``, ``state_space``, ``name``), so any
configuration with one torque input, one rigid-body mode and a hub-angle output works for the
tracking loops. With motors (first-order armature currents after (q, q̇) in the state) the
command is a voltage: by default one command to every voltage input (all amplifiers fed the
same signal, seed 000 App. F), limited to the amplifiers' linear range; ``input`` picks one
input instead. A *regulator* (rate feedback) drives the input it names and has no reference:
its plant keeps only the states the command reaches (a prescribed hub angle is driven by the
maneuver alone: its two states are cut, exactly, see :func:`reachable`), and the other inputs
become disturbance columns ``Bw`` (a maneuver).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
    inertia: float             # rigid-body inertia seen by the torque (1 / lim s² θ/u); nan
    omega1: float              # first flexible frequency [rad/s]
    u_limit: float | None = None   # the command's physical limit (amplifier range), if any
    command: tuple = ()        # the model inputs the command drives
    Bw: np.ndarray | None = None   # the other inputs (disturbances), columns in model order
    keep: np.ndarray | None = None  # model states kept (regulator), None: all
    partial: tuple = ()        # outputs that read cut states (not available to the loop)
    omega_band: float | None = None   # regulator: fastest mode its gains target [rad/s]

    @property
    def actuator(self) -> str:
        """The (first) model input the command drives."""
        return self.command[0] if self.command else ""

    @property
    def nx(self):
        """Number of plant states."""
        return self.A.shape[0]

    def output_rows(self, names):
        """Rows of C for the named outputs."""
        return self.C[[self.outputs.index(n) for n in names]]

    @property
    def regulator(self) -> bool:
        """Whether the plant was cut to the states its command reaches (a regulator's plant)."""
        return self.keep is not None

    def discrete(self, ts):
        """Zero-order-hold (Ad, Bd) by the matrix exponential of [[A, B], [0, 0]] ts."""
        Ad, Bd, _ = self.discrete_all(ts)
        return Ad, Bd

    def discrete_all(self, ts):
        """ZOH (Ad, Bd, Bwd): actuator and disturbance columns held over a sample."""
        from ..linear_response import zoh
        Bw = self.Bw if self.Bw is not None else np.zeros((self.nx, 0))
        Ad, Bd = zoh(self.A, np.hstack([self.B, Bw]), ts)
        return Ad, Bd[:, :1], Bd[:, 1:]

    def disturbance_column(self, input_name) -> int:
        """Column of ``Bw`` of a model input other than the actuator."""
        names = [n for n in self.model.inputs if n not in self.command]
        if input_name not in names:
            raise ConfigError(f"{input_name!r} is not a disturbance input of the loop "
                              f"(actuator {self.actuator!r}; others: {', '.join(names)})")
        return names.index(input_name)


def reachable(A, B, tol=1e-13):
    """States structurally reachable from the columns of B: the closure of the nonzero pattern
    (|entry| > tol × the largest) of B under j → i for A[i, j] ≠ 0. A state outside it never
    moves under these inputs whatever the numbers (e.g. a prescribed coordinate, driven only by
    its prescribed acceleration), so cutting it is exact."""
    An = np.abs(A) > tol * max(np.abs(A).max(), 1e-300)
    seen = np.any(np.abs(B) > tol * max(np.abs(B).max(), 1e-300), axis=1)
    while True:
        nxt = seen | np.any(An[:, seen], axis=1)
        if (nxt == seen).all():
            return seen
        seen = nxt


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


def make_plant(model, params=None, zeta=0.01, input=None, regulator=False) -> Plant:
    """The plant of a loop whose command drives ``input`` (default: every voltage input of a
    model with motors, else the first torque). ``regulator``: no rigid-body reference (see
    the module docstring)."""
    from ..electromechanical import limits
    p = model.params(params)
    try:
        A, B, C, _D = model.state_space(p, zeta=zeta)
    except ValueError as exc:   # e.g. a method the configuration does not derive
        raise ConfigError(f"{model.name} ({model.method}): {exc}") from None
    cols = _command(model, input)
    others = [j for j in range(B.shape[1]) if j not in cols]
    Bw = B[:, others]
    B = B[:, cols].sum(axis=1, keepdims=True)   # one command; other inputs are disturbances
    lim = [v for j, v in limits(model, p).items() if j in cols]
    command = tuple(model.inputs[j] for j in cols)
    if regulator:
        return _regulator_plant(model, p, zeta, A, B, C, Bw, command,
                                min(lim) if lim else None)
    kinds = {o: model.output_kind(o) for o in model.outputs}
    # the angle the rigid mode turns (a hub, or the joint the command drives) and the tip
    hubs = [o for o in model.outputs if kinds[o] in ("hub_angle", "joint_angle")]
    tips = [o for o in model.outputs if kinds[o] == "tip_position"] or [
        o for o in model.outputs if kinds[o].startswith("tip_deflection")]
    if not hubs:
        raise ConfigError(f"{model.name} has no hub or joint angle output: controllers "
                          "need one")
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
    moved = [o for o in hubs if abs(C[model.outputs.index(o)] @ x_ref)
             > 1e-9 * np.max(np.abs(C[model.outputs.index(o)])) * np.max(np.abs(q))]
    hub = (moved or hubs)[0]
    ih = model.outputs.index(hub)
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
    if len(tips) > 1:     # the tip output the command moves most, below the first mode
        s1 = 0.5j * omega1
        x1 = np.linalg.solve(s1 * np.eye(len(A)) - A, B[:, 0])
        tips = sorted(tips, key=lambda o: -abs(C[model.outputs.index(o)] @ x1))
    return Plant(model, p, zeta, A, B, C, list(model.outputs), x_ref, y_ref, hub,
                 tips[0] if tips else None, inertia, omega1, min(lim) if lim else None,
                 command, Bw)


def _regulator_plant(model, p, zeta, A, B, C, Bw, command, u_limit):
    keep = reachable(A, B)
    cut = ~keep
    scale = np.abs(C).max(axis=1, initial=0.0)
    partial = tuple(o for o, row, s in zip(model.outputs, C, scale)
                    if s > 0 and np.abs(row[cut]).max(initial=0.0) > 1e-13 * s)
    A, B, C, Bw = A[np.ix_(keep, keep)], B[keep], C[:, keep], Bw[keep]
    ev = np.linalg.eigvals(A)
    osc = np.abs(ev[ev.imag > 1e-9])
    if len(osc) == 0:
        raise ConfigError(f"{model.name}: input {command[0]!r} reaches no oscillatory mode")
    kinds = {o: model.output_kind(o) for o in model.outputs}
    hubs = [o for o in model.outputs if kinds[o] == "hub_angle" and o not in partial]
    tips = [o for o in model.outputs if kinds[o] == "tip_position" and o not in partial]
    n = A.shape[0]
    return Plant(model, p, zeta, A, B, C, list(model.outputs), np.zeros(n),
                 np.zeros(len(model.outputs)), hubs[0] if hubs else None,
                 tips[0] if tips else None, math.nan, float(np.min(osc)), u_limit, command,
                 Bw, np.flatnonzero(keep), partial)


def rate_residues(plant, output):
    """(ω_k, r_k) of the oscillatory modes of actuator → ``output``, sorted by ω:
    G(s) ≈ Σ r_k/(s² + 2ζ_k ω_k s + ω_k²), r_k = b_k c_k of the unit-modal-mass mode (for the
    pole p = -ζω + jω_d with residue ρ, r = 2j ω_d ρ). Velocity feedback u = -K ẏ adds
    ΔΖ_k = K r_k/(2ω_k) to mode k (seed 002, eq. 21 derived)."""
    ev, V = np.linalg.eig(plant.A)
    c = plant.output_rows([output])[0] @ V
    b = np.linalg.solve(V, plant.B[:, 0])
    up = np.flatnonzero(ev.imag > 1e-9 * np.abs(ev).max())
    w = np.abs(ev[up])
    r = np.real(2j * ev[up].imag * c[up] * b[up])
    order = np.argsort(w)
    return w[order], r[order]


def dominant_mode(plant, output):
    """(ω, r) of the mode where velocity feedback of ``output`` adds the most damping per unit
    gain (largest |r|/ω, see :func:`.plant.rate_residues`)."""
    w, r = rate_residues(plant, output)
    k = int(np.argmax(np.abs(r) / w))
    if r[k] == 0:
        raise ConfigError(f"output {output!r} does not see the actuator {plant.actuator!r}")
    return float(w[k]), float(r[k])


def rate_defaults(ctrl: Controller, plant: Plant):
    """Rate loop u = -Σ kᵢ dyᵢ/dt: each kᵢ from the one-mode formula (seed 002, eq. 21
    derived) on the mode output i damps best, K = 2ω(ζ_d - ζ_s)/r (ζ_s: the plant's modal
    damping, ζ_d: option ``zeta_design``, default 0.05); derivative filter tf = 1/(10 ω_max)
    of the fastest such mode, at least 2 samples."""
    zd = ctrl.options.get("zeta_design", 0.05)
    g, fastest = {}, 0.0
    for i, out in enumerate(ctrl.outputs):
        w, r = dominant_mode(plant, out)
        g[f"k{i + 1}"] = 2.0 * w * (zd - plant.zeta) / r
        fastest = max(fastest, w)
    return g, {"tf": max(1.0 / (10 * fastest), 2 * ctrl.sample_time), "zeta_design": zd}
