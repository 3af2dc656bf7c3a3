"""Controllers as data, their discrete realizations, closed-loop assembly and simulation.

A controller is a :class:`Controller` (kind, gains, sample time, torque limit, anti-windup,
outputs used), built from a preset name (``pd``, ``pid``, ``pd_tip``, ``lqg``) or a TOML file
(``configs/controllers/*.toml``). Every controller is realized as one discrete-time form that
the simulator, the tuner and the C export share::

    w  = (r, y_1 .. y_ny)                 reference hub angle [rad] and the measured outputs
    v  = Cc xc + Dc w                     unsaturated command
    u  = clip(v, -u_max, u_max)           applied hub torque
    xc' = Ac xc + Bc w + Baw (u - v)      (back-calculation / observer fed with the applied u)

and, with ``anti_windup = "clamping"``, the integrator states (``int_mask``) keep their value
when the command is saturated and their increment would push it further.

Kinds (all built from the plant's own data, so presets work on any configuration with a torque
input and a hub-angle output; ``pd_tip`` and the default ``lqg`` also need a tip output):

- ``pd``:  u = kp (r - θ) - kd dθ/dt       derivative on the measurement, first-order filter tf
- ``pid``: + ki ∫(r - θ) dt                 anti-windup: none | clamping | back_calculation (tt)
- ``pd_tip``: pd + feedback of the tip deflection δ = tip - c θ (c = tip of a unit rigid
  rotation): - kt δ - ktd dδ/dt
- ``lqg``: LQR state feedback on the plant state (``control.dlqr`` / ``control.lqr``) and a
  steady-state Kalman predictor on the chosen outputs (``control.dlqe`` / ``control.lqe``);
  controller state = observer state; the observer is fed the saturated torque.

``time_domain = "discrete"`` designs directly in discrete time (backward-difference derivative,
forward-Euler integral, ZOH plant for LQG); ``"continuous"`` designs in s and discretizes the
controller with the bilinear (Tustin) transform at ``sample_time``.

Units follow the configuration (hub_beam: inch, lbf, s; torque lbf·in, angle rad, tip in).
"""
from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi as ca
import numpy as np
import scipy.linalg as sla

from ..derive.config import CONFIG_DIR, ConfigError, check_identifier

CONTROLLER_DIR = CONFIG_DIR / "controllers"
KINDS = ("pd", "pid", "pd_tip", "lqg")
ANTI_WINDUP = ("none", "clamping", "back_calculation")
TIME_DOMAINS = ("discrete", "continuous")
GAINS = {  # tunable gains per kind (lqg: the state-feedback row K1..Kn, added at realization)
    "pd": ("kp", "kd"),
    "pid": ("kp", "ki", "kd"),
    "pd_tip": ("kp", "kd", "kt", "ktd"),
    "lqg": ("q_theta", "q_tip", "q_rate", "r"),   # LQR weights (K follows); or K1..Kn given
}
OPTIONS = {  # fixed (non-tuned) numbers per kind
    "pd": ("tf",), "pid": ("tf", "tt"), "pd_tip": ("tf",),
    "lqg": ("q_tip_rate", "q_state", "w_process", "v_theta", "v_tip", "kleinman"),
}
NONNEGATIVE = {"kp", "kd", "ki", "tf", "tt", "q_theta", "q_tip", "q_rate", "q_tip_rate",
               "q_state", "r", "w_process", "v_theta", "v_tip"}
TOP_KEYS = {"name", "kind", "description", "time_domain", "sample_time", "u_max", "anti_windup",
            "outputs", "gains", "options", "tune"}
PRESETS = {
    "pd": "PD on the hub angle (derivative on the measurement, filtered)",
    "pid": "PID on the hub angle, clamping anti-windup",
    "pd_tip": "PD on the hub angle plus tip-deflection feedback",
    "lqg": "LQR on the plant state + steady-state Kalman predictor on hub angle and tip",
}
DEFAULT_TS = 1e-3


# -- plant ----------------------------------------------------------------------------------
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


def make_plant(model, params=None, zeta=0.01) -> Plant:
    p = model.params(params)
    try:
        A, B, C, _D = model.state_space(p, zeta=zeta)
    except ValueError as exc:   # e.g. a method the configuration does not derive
        raise ConfigError(f"{model.config.name} ({model.method}): {exc}") from None
    if B.shape[1] != 1:
        raise ConfigError("controllers need exactly one torque input")
    kinds = {o: model.config.outputs[o]["kind"] for o in model.outputs}
    hubs = [o for o in model.outputs if kinds[o] == "hub_angle"]
    tips = [o for o in model.outputs if kinds[o] == "tip_position"]
    if not hubs:
        raise ConfigError(f"{model.config.name} has no hub_angle output: controllers need one")
    hub = hubs[0]
    ih = model.outputs.index(hub)
    # x = (q, q'): the stiffness block S = A[n:, :n] (= -M⁻¹K) has the rigid rotation as its
    # null vector and -ω² as its other eigenvalues
    n = A.shape[0] // 2
    S = A[n:, :n]
    w2, V = np.linalg.eig(-S)
    order = np.argsort(np.abs(w2))
    w2, V = w2[order], V[:, order]
    if len(w2) < 2 or abs(w2[0]) > 1e-8 * abs(w2[1]):
        raise ConfigError(f"{model.config.name}: controllers need exactly one rigid-body mode "
                          f"(smallest stiffness eigenvalues {abs(w2[0]):.3g}, "
                          f"{abs(w2[1]) if len(w2) > 1 else 0:.3g})")
    q = np.real(V[:, 0])
    x_ref = np.r_[q, np.zeros(n)]
    if abs(C[ih] @ x_ref) < 1e-12 * np.max(np.abs(C[ih])) * np.max(np.abs(q)):
        raise ConfigError(f"{model.config.name}: the rigid mode does not move output {hub!r}")
    x_ref = x_ref / (C[ih] @ x_ref)
    x_ref[np.abs(x_ref) < 1e-14 * np.max(np.abs(x_ref))] = 0.0
    y_ref = C @ x_ref
    omega1 = float(np.sqrt(abs(w2[1].real)))
    # rigid inertia from the low-frequency asymptote of θ/u
    s0 = 1j * omega1 * 1e-4
    g = (C[ih] @ np.linalg.solve(s0 * np.eye(len(A)) - A, B[:, 0])).item()
    inertia = float(1.0 / (g * s0 ** 2).real)
    return Plant(model, p, zeta, A, B, C, list(model.outputs), x_ref, y_ref, hub,
                 tips[0] if tips else None, inertia, omega1)


def units(config, set_name=None):
    """(torque, length) unit names of a configuration, from its parameter units (the given
    set's, else any set's: a dimensionless default set may sit next to a physical one)."""
    sets = [set_name] if set_name else [config.default_set] + sorted(config.parameter_sets)
    text = ""
    for name in sets:
        text = " ".join(config.units(name).values())
        if "lbf" in text or "kg" in text or "Pa" in text:
            break
    if "lbf" in text:
        return "lbf*in", "in"
    if "kg" in text or "Pa" in text:
        return "N*m", "m"
    return "torque units", "length units"


# -- controller definitions -------------------------------------------------------------------
@dataclass
class Controller:
    name: str
    kind: str
    sample_time: float = DEFAULT_TS
    u_max: float = math.inf
    anti_windup: str = "none"
    time_domain: str = "discrete"
    outputs: list = field(default_factory=list)   # empty: the kind's default
    gains: dict = field(default_factory=dict)     # tunable gains (name -> value)
    options: dict = field(default_factory=dict)   # fixed numbers (filters, LQG weights)
    tune: list = field(default_factory=list)      # gains the tuner varies (empty: all)
    description: str = ""
    preset: bool = False                          # built-in: plant-derived gains and limit

    def with_gains(self, gains):
        return replace(self, gains={**self.gains, **{k: float(v) for k, v in gains.items()}})


def _number(v, where, nonneg=False, positive=False, allow_inf=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{where} must be a number, got {v!r}")
    v = float(v)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ConfigError(f"{where} must be finite, got {v!r}")
    if positive and v <= 0:
        raise ConfigError(f"{where} must be > 0, got {v:g}")
    if nonneg and v < 0:
        raise ConfigError(f"{where} must be >= 0, got {v:g}")
    return v


def controller_from_dict(data: dict, source="controller") -> Controller:
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a controller must be a table")
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ConfigError(f"{source}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(TOP_KEYS))})")
    kind = data.get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{source}: kind must be one of {', '.join(KINDS)}, got {kind!r}")
    name = check_identifier(data.get("name", kind), "controller name")
    ts = _number(data.get("sample_time", DEFAULT_TS), f"{source}: sample_time", positive=True)
    umax = _number(data.get("u_max", math.inf), f"{source}: u_max", positive=True, allow_inf=True)
    aw = data.get("anti_windup", "clamping" if kind == "pid" else "none")
    if aw not in ANTI_WINDUP:
        raise ConfigError(f"{source}: anti_windup must be one of {', '.join(ANTI_WINDUP)}, got {aw!r}")
    if aw != "none" and kind not in ("pid", "lqg"):
        raise ConfigError(f"{source}: anti_windup applies to pid (and lqg: observer fed the "
                          f"saturated torque), not to {kind}")
    td = data.get("time_domain", "discrete")
    if td not in TIME_DOMAINS:
        raise ConfigError(f"{source}: time_domain must be discrete or continuous, got {td!r}")
    outputs = data.get("outputs", [])
    if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
        raise ConfigError(f"{source}: outputs must be a list of output names")
    outputs = [check_identifier(o, "output name") for o in outputs]
    gains, options = {}, {}
    for table, allowed, out in (("gains", GAINS[kind], gains), ("options", OPTIONS[kind], options)):
        raw = data.get(table, {})
        if not isinstance(raw, dict):
            raise ConfigError(f"{source}: [{table}] must be a table")
        for k, v in raw.items():
            if kind == "lqg" and table == "gains" and re.fullmatch(r"K[1-9][0-9]*", k):
                out[k] = _number(v, f"{source}: gains.{k}")
                continue
            if k not in allowed:
                raise ConfigError(f"{source}: unknown {table[:-1]} {k!r} for {kind} "
                                  f"(allowed: {', '.join(allowed) or 'K1..Kn'})")
            out[k] = _number(v, f"{source}: {table}.{k}", nonneg=k in NONNEGATIVE)
    tune = data.get("tune", [])
    if not isinstance(tune, list) or not all(isinstance(t, str) for t in tune):
        raise ConfigError(f"{source}: tune must be a list of gain names")
    for t in tune:
        if t not in GAINS[kind] and not (kind == "lqg" and re.fullmatch(r"K[1-9][0-9]*", t)):
            raise ConfigError(f"{source}: cannot tune {t!r} for {kind} (gains: "
                              f"{', '.join(GAINS[kind]) or 'K1..Kn'})")
    desc = data.get("description", PRESETS.get(name, ""))
    if not isinstance(desc, str):
        raise ConfigError(f"{source}: description must be a string")
    return Controller(name, kind, ts, umax, aw, td, outputs, gains, options, list(tune), desc)



def load_controller(spec: str | Controller | dict, overrides: dict | None = None) -> Controller:
    """A preset name, a controller TOML (path, or a name in configs/controllers/), a dict."""
    if isinstance(spec, Controller):
        ctrl = spec
    elif isinstance(spec, dict):
        ctrl = controller_from_dict(spec)
    elif not isinstance(spec, str) or not spec:
        raise ConfigError("--controller expects a preset name or a TOML file")
    elif spec in PRESETS:
        data = {"kind": spec, "name": spec}
        if spec == "pid":
            data["anti_windup"] = "clamping"
        ctrl = replace(controller_from_dict(data), preset=True)
    else:
        path = Path(spec)
        if path.suffix != ".toml" and not path.exists():
            check_identifier(spec, "controller name")
            path = CONTROLLER_DIR / f"{spec}.toml"
            if not path.is_file():
                known = sorted(PRESETS) + sorted(q.stem for q in CONTROLLER_DIR.glob("*.toml"))
                raise ConfigError(f"unknown controller {spec!r} (presets and files: {', '.join(known)})")
        if not path.is_file():
            raise ConfigError(f"controller file not found: {spec}")
        try:
            data = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: invalid TOML: {exc}") from None
        data.setdefault("name", re.sub(r"[^A-Za-z0-9_]", "_", path.stem))
        ctrl = controller_from_dict(data, str(path))
    if overrides:
        d = {k: v for k, v in overrides.items() if v is not None}
        if "sample_time" in d:
            d["sample_time"] = _number(d["sample_time"], "--sample-time", positive=True)
        if "u_max" in d:
            d["u_max"] = _number(d["u_max"], "--u-max", positive=True, allow_inf=True)
        ctrl = replace(ctrl, **d)
    return ctrl


# -- realization -------------------------------------------------------------------------------
@dataclass
class Realization:
    """The discrete controller every consumer shares (see the module docstring)."""
    name: str
    kind: str
    ts: float
    u_max: float
    anti_windup: str
    inputs: list               # ["r", output names...]
    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    Baw: np.ndarray
    int_mask: np.ndarray       # bool per controller state (clamping)
    gains: dict
    state_names: list

    @property
    def nx(self):
        return self.Ac.shape[0]

    @property
    def nw(self):
        return self.Bc.shape[1]

    def init(self):
        return np.zeros(self.nx)

    def step(self, xc, w):
        """One sample, in the same operation order as the generated C: (u, v, xc_next)."""
        xc = np.asarray(xc, float)
        w = np.asarray(w, float)
        v = 0.0
        for j in range(self.nx):
            v += self.Cc[j] * xc[j]
        for j in range(self.nw):
            v += self.Dc[j] * w[j]
        u = min(max(v, -self.u_max), self.u_max)
        nxt = np.empty(self.nx)
        for i in range(self.nx):
            acc = 0.0
            for j in range(self.nx):
                acc += self.Ac[i, j] * xc[j]
            for j in range(self.nw):
                acc += self.Bc[i, j] * w[j]
            acc += self.Baw[i] * (u - v)
            if self.int_mask[i] and u != v and (acc - xc[i]) * self.Cc[i] * (v - u) > 0:
                acc = xc[i]      # clamping: no integration further into saturation
            nxt[i] = acc
        return u, v, nxt

    def step_single(self, xc, w):
        """The generated C in single precision (``export-c --precision single``), emulated
        operation by operation in float32: bit-identical to the C on IEEE hardware."""
        f = np.float32
        if not hasattr(self, "_f32"):
            self._f32 = tuple(np.asarray(m, np.float32) for m in
                              (self.Ac, self.Bc, self.Cc, self.Dc, self.Baw))
        Ac, Bc, Cc, Dc, Baw = self._f32
        xc = np.asarray(xc, np.float32)
        w = np.asarray(w, np.float32)
        umax = f(self.u_max) if math.isfinite(self.u_max) else None
        v = f(0.0)
        for j in range(self.nx):
            v = f(v + f(Cc[j] * xc[j]))
        for j in range(self.nw):
            v = f(v + f(Dc[j] * w[j]))
        u = v
        if umax is not None:
            if u > umax:
                u = umax
            elif u < -umax:
                u = f(-umax)
        has_aw = bool(np.any(self.Baw != 0))
        nxt = np.empty(self.nx, np.float32)
        for i in range(self.nx):
            acc = f(0.0)
            for j in range(self.nx):
                acc = f(acc + f(Ac[i, j] * xc[j]))
            for j in range(self.nw):
                acc = f(acc + f(Bc[i, j] * w[j]))
            if has_aw:
                acc = f(acc + f(Baw[i] * f(u - v)))
            if self.int_mask[i] and u != v and f(f(f(acc - xc[i]) * Cc[i]) * f(v - u)) > 0:
                acc = xc[i]
            nxt[i] = acc
        return float(u), float(v), nxt

    def step_fast(self, xc, w):
        """Vectorized step (numpy); equal to :meth:`step` up to rounding."""
        v = float(self.Cc @ xc + self.Dc @ w)
        u = min(max(v, -self.u_max), self.u_max)
        nxt = self.Ac @ xc + self.Bc @ w + self.Baw * (u - v)
        if u != v and self.int_mask.any():
            frozen = self.int_mask & ((nxt - xc) * self.Cc * (v - u) > 0)
            nxt[frozen] = xc[frozen]
        return u, v, nxt


def _used_outputs(ctrl: Controller, plant: Plant):
    if ctrl.outputs:
        for o in ctrl.outputs:
            if o not in plant.outputs:
                raise ConfigError(f"controller {ctrl.name}: unknown output {o!r} "
                                  f"(known: {', '.join(plant.outputs)})")
        outs = list(ctrl.outputs)
    elif ctrl.kind in ("pd", "pid"):
        outs = [plant.hub]
    else:
        if plant.tip is None:
            raise ConfigError(f"controller {ctrl.kind} needs a tip_position output, "
                              f"{plant.model.config.name} has none")
        outs = [plant.hub, plant.tip]
    if ctrl.kind in ("pd", "pid") and outs != [plant.hub]:
        raise ConfigError(f"{ctrl.kind} uses the hub angle only (outputs = [{plant.hub!r}])")
    if ctrl.kind == "pd_tip" and (len(outs) != 2 or outs[0] != plant.hub or
                                  plant.model.config.outputs[outs[1]]["kind"] != "tip_position"):
        raise ConfigError(f"pd_tip uses [hub angle, tip position] outputs, got {outs}")
    return outs


def defaults(ctrl: Controller, plant: Plant):
    """Default gains/options from the plant: rigid inertia J and first flexible frequency ω1.

    Hub loop at bandwidth ωc = ω1/4 with damping 0.8: kp = J ωc², kd = 1.6 J ωc, ki = kp ωc/10,
    derivative filter tf = 1/(10 ω1)... bounded below by 2 samples. Torque limit u_max = 10 J
    (10 rad/s² of rigid acceleration) unless given.
    """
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


def design_lqg(ctrl, plant, outs, opts):
    """(K, L, model A/B) of the LQG controller: discrete (ZOH plant) or continuous."""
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
    try:
        L = np.asarray(lqe(A, np.eye(len(A)), Cy, _process_noise(B, opts), RN)[0], float)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ConfigError(f"lqg: Kalman filter design failed ({exc}); check the noise "
                          f"variances") from None
    return K, L, A, B, Cy


class Design:
    """A controller against a plant: the gain names, fixed data and the matrices as a CasADi
    function of the gains (SX, so the tuner differentiates through them)."""

    def __init__(self, ctrl: Controller, plant: Plant):
        self.ctrl, self.plant = ctrl, plant
        self.outputs = _used_outputs(ctrl, plant)
        g0, o0 = defaults(ctrl, plant)
        self.options = {**o0, **ctrl.options}
        self.direct_k = False
        if ctrl.kind == "lqg":
            weights = {**g0, **{k: v for k, v in ctrl.gains.items() if k in g0}}
            K, L, Am, Bm, Cy = design_lqg(ctrl, plant, self.outputs, {**self.options, **weights})
            self.K0, self.L, self.Am, self.Bm, self.Cy = K, L, Am, Bm, Cy
            self.Qparts = _weight_parts(plant, plant.A, self.options)
            if any(re.fullmatch(r"K[0-9]+", k) for k in ctrl.gains):   # state feedback given
                self.direct_k = True
                g0 = {f"K{i + 1}": float(k) for i, k in enumerate(K.ravel())}
                bad = [k for k in ctrl.gains if k not in g0]
                if bad:
                    raise ConfigError(f"lqg: gain {bad[0]} not in K1..K{len(g0)} (or weights "
                                      f"{', '.join(GAINS['lqg'])}), not both")
        self.gain_names = list(g0)
        self.gains = {**g0, **ctrl.gains}
        # LQR weights are defined up to a common factor (cQ, cr give the same K): r stays fixed
        self.tunable = list(ctrl.tune) or [k for k in self.gain_names
                                          if not (ctrl.kind == "lqg" and k == "r")]
        self._function = None
        self.int_mask = self._int_mask()
        if ctrl.preset and ctrl.kind != "lqg" and not ctrl.gains:
            self._stable_bandwidth()
        if ctrl.preset and math.isinf(ctrl.u_max):
            self.ctrl = replace(ctrl, u_max=10.0 * plant.inertia)

    def _stable_bandwidth(self):
        """Preset PD/PID gains: back the bandwidth off (ωc → ωc/2, ...) until the sampled loop
        is stable (a sensor non-collocated with the torque, e.g. through a shaft, needs it)."""
        base = dict(self.gains)
        power = {"kp": 2, "kd": 1, "ki": 3, "kt": 2, "ktd": 1}
        for k in range(8):
            f = 0.5 ** k
            g = {n: v * f ** power[n] for n, v in base.items()}
            if closed_loop(self.plant, self.realize(g)).stable:
                self.gains = g
                return
        raise ConfigError(f"preset {self.ctrl.name}: no stable bandwidth down to ω1/{4 * 2 ** 7} "
                          f"on {self.plant.model.config.name}; give gains in a controller file")

    # continuous or discrete matrices (casadi), discretized (Tustin) when continuous
    def _matrices(self, g, analog=False, K=None):
        """Discrete (Ac, Bc, Cc, Dc, Baw); ``analog``: the continuous design before Tustin."""
        c, o, P = self.ctrl, self.options, self.plant
        ts = c.sample_time
        disc = c.time_domain == "discrete"
        aw = c.anti_windup
        if c.kind in ("pd", "pid", "pd_tip"):
            tf = o["tf"]
            nw = 1 + len(self.outputs)
            # hub proportional + integral, on w = (r, θ[, tip])
            kp = g["kp"]
            Dc = [kp, -kp] + [0] * (nw - 2)

            def deriv(gain, row):
                # derivative of the signal row·w, filtered: continuous -gain s/(tf s+1)
                if disc:   # D_k = a D_{k-1} - b (y_k - y_{k-1}); states (y_{k-1}, D_{k-1})
                    a, b = tf / (tf + ts), gain / (tf + ts)
                    return {"A": [[0, 0], [b, a]], "B": [list(row), [-b * x for x in row]],
                            "C": [b, a], "D": [-b * x for x in row]}
                # xf' = (y - xf)/tf ; D = -gain (y - xf)/tf
                return {"A": [[-1 / tf]], "B": [[x / tf for x in row]], "C": [gain / tf],
                        "D": [-gain / tf * x for x in row]}

            hub_row = [0, 1] + [0] * (nw - 2)
            parts = [deriv(g["kd"], hub_row)]
            if c.kind == "pd_tip":
                cth = float(P.y_ref[P.outputs.index(self.outputs[1])])
                defl = [0, -cth, 1]
                Dc = [Dc[k] - g["kt"] * defl[k] for k in range(nw)]
                parts.append(deriv(g["ktd"], defl))
            n = sum(len(pt["C"]) for pt in parts) + (1 if c.kind == "pid" else 0)
            A = ca.SX.zeros(n, n)
            B = ca.SX.zeros(n, nw)
            C = ca.SX.zeros(1, n)
            Bw = ca.SX.zeros(n, 1)
            D = ca.SX.zeros(1, nw)
            for k in range(nw):
                D[0, k] = Dc[k]
            i = 0
            for pt in parts:
                m = len(pt["C"])
                for a in range(m):
                    for j in range(m):
                        A[i + a, i + j] = pt["A"][a][j]
                    for k in range(nw):
                        B[i + a, k] = pt["B"][a][k]
                    C[0, i + a] = pt["C"][a]
                for k in range(nw):
                    D[0, k] += pt["D"][k]
                i += m
            if c.kind == "pid":
                tt = o["tt"]
                # ∫ ki (r - θ): discrete forward Euler, continuous xi' = ki (r - θ)
                A[i, i] = 1 if disc else 0
                B[i, 0], B[i, 1] = g["ki"] * (ts if disc else 1), -g["ki"] * (ts if disc else 1)
                C[0, i] = 1
                if aw == "back_calculation":
                    Bw[i, 0] = ts / tt if disc else 1 / tt
            Ac, Bc, Cc, Dcm, Bawm = A, B, C, D, Bw
        else:  # lqg: xh' = A xh + B u + L (y - C xh), u = -K xh + K x_ref r
            Am, Bm, Cy, L = (ca.DM(v) for v in (self.Am, self.Bm, self.Cy, self.L))
            if K is not None:
                pass
            elif self.direct_k:
                K = ca.horzcat(*[g[f"K{i + 1}"] for i in range(len(self.gain_names))])
            else:
                Q = sum(g[k] * ca.DM(self.Qparts[k]) for k in ("q_theta", "q_tip", "q_rate")) \
                    + ca.DM(self.Qparts["fixed"])
                K = kleinman(Am, Bm, Q, g["r"], ca.DM(self.K0), int(o["kleinman"]), disc)
            kr = ca.mtimes(K, ca.DM(self.plant.x_ref))
            Ac = Am - ca.mtimes(L, Cy) - ca.mtimes(Bm, K)
            Bc = ca.horzcat(ca.mtimes(Bm, kr), L)
            Cc = -K
            Dcm = ca.horzcat(kr, ca.DM.zeros(1, len(self.outputs)))
            Bawm = Bm       # the observer is always fed the applied (saturated) torque
        T = ca.MX if any(isinstance(m, ca.MX) for m in (Ac, Bc, Cc, Dcm, Bawm)) else ca.SX
        Ac, Bc, Cc, Dcm, Bawm = (T(m) for m in (Ac, Bc, Cc, Dcm, Bawm))
        if analog:
            return Ac, Bc, Cc, Dcm, Bawm
        if not disc:
            return tustin(Ac, ca.horzcat(Bc, Bawm), Cc, ca.horzcat(Dcm, T.zeros(1, 1)), ts)
        return Ac, Bc, Cc, Dcm, Bawm

    @property
    def function(self) -> ca.Function:
        """g -> (Ac, Bc, Cc, Dc, Baw), symbolic in the gains (built on first use: for LQG weights
        it contains the Kronecker-form Newton–Kleinman iteration, O(n⁶) in the plant order)."""
        if self._function is None:
            sym = ca.MX if (self.ctrl.kind == "lqg" and not self.direct_k) else ca.SX
            g = sym.sym("g", len(self.gain_names))
            mats = self._matrices({k: g[i] for i, k in enumerate(self.gain_names)})
            self._function = ca.Function("controller", [g], list(mats),
                                         ["g"], ["Ac", "Bc", "Cc", "Dc", "Baw"])
        return self._function

    def _int_mask(self):
        n = self.plant.nx if self.ctrl.kind == "lqg" else int(self.function.size1_out(0))
        mask = np.zeros(n, bool)
        if self.ctrl.kind == "pid" and self.ctrl.anti_windup == "clamping":
            mask[n - 1] = True
        return mask

    def state_names(self):
        k = self.ctrl.kind
        if k == "lqg":
            return [f"xhat{i + 1}" for i in range(self.plant.nx)]
        names = ["d_filt_y", "d_filt"] if self.ctrl.time_domain == "discrete" else ["d_filt"]
        if k == "pd_tip":
            names += [n + "_tip" for n in names]
        if k == "pid":
            names.append("integral")
        return names

    def analog(self, gains=None):
        """Continuous controller (Ac, Bc, Cc, Dc) of a ``time_domain = "continuous"`` design."""
        if self.ctrl.time_domain != "continuous":
            raise ConfigError(f"controller {self.ctrl.name} is discrete-time")
        g = {**self.gains, **(gains or {})}
        gs = {k: float(g[k]) for k in self.gain_names}
        K = ca.DM(self.lqr_gain(g)) if self.ctrl.kind == "lqg" else None
        mats = self._matrices(gs, analog=True, K=K)
        return tuple(np.asarray(ca.evalf(m) if isinstance(m, (ca.SX, ca.MX)) else ca.DM(m), float)
                     for m in mats[:4])

    def lqr_gain(self, gains=None):
        """Numeric state-feedback row K of an LQG design at the given weights (or K1..Kn)."""
        g = {**self.gains, **(gains or {})}
        if self.direct_k:
            return np.array([[g[f"K{i + 1}"] for i in range(len(self.gain_names))]])
        if all(g[k] == self.gains[k] for k in self.gain_names):
            return self.K0
        K, *_ = design_lqg(self.ctrl, self.plant, self.outputs, {**self.options, **g})
        return K

    def realize(self, gains=None) -> Realization:
        g = {**self.gains, **(gains or {})}
        if self.ctrl.kind == "lqg":   # numerically (dlqr / dlqe), not through the Kleinman graph
            K = ca.DM(self.lqr_gain(g))
            mats = self._matrices({f"K{i + 1}": K[i] for i in range(K.shape[1])}, K=K)
        else:
            vec = np.array([g[k] for k in self.gain_names], float)
            mats = self.function(vec)
        Ac, Bc, Cc, Dc, Baw = (np.asarray(ca.evalf(m) if isinstance(m, (ca.SX, ca.MX))
                                          else ca.DM(m), float) for m in mats)
        if Baw.shape[1] != 1:
            Baw = Baw[:, :1]
        aw = self.ctrl.anti_windup
        return Realization(self.ctrl.name, self.ctrl.kind, self.ctrl.sample_time,
                           self.ctrl.u_max, aw, ["r"] + self.outputs, Ac, Bc, Cc.ravel(),
                           Dc.ravel(), Baw.ravel(), self.int_mask.copy(), g, self.state_names())


def tustin(A, B, C, D, ts):
    """Bilinear discretization, as scipy.signal.cont2discrete(method='bilinear') (casadi)."""
    n = A.shape[0]
    T = ca.MX if isinstance(A, ca.MX) else ca.SX
    ima = T.eye(n) - 0.5 * ts * A
    Ad = ca.solve(ima, T.eye(n) + 0.5 * ts * A)
    Bd = ca.solve(ima, ts * B)
    Cd = ca.solve(ima.T, C.T).T
    Dd = D + 0.5 * ca.mtimes(C, Bd)
    nw = B.shape[1] - 1
    return Ad, Bd[:, :nw], Cd, Dd[:, :nw], Bd[:, nw:]


def design(ctrl, plant, overrides=None) -> Design:
    return Design(load_controller(ctrl, overrides), plant)


# -- closed loop ---------------------------------------------------------------------------
@dataclass
class ClosedLoop:
    A: np.ndarray          # discrete closed loop (plant ZOH + controller), no saturation
    B: np.ndarray          # reference input
    poles: np.ndarray      # z-plane
    s_poles: np.ndarray    # log(z)/ts
    stable: bool
    continuous_A: np.ndarray | None = None   # continuous-time controllers: analog loop
    continuous_poles: np.ndarray | None = None


def closed_loop(plant: Plant, real: Realization, ctrl_cont=None) -> ClosedLoop:
    Ad, Bd = plant.discrete(real.ts)
    Cy = plant.output_rows(real.inputs[1:])
    Dr, Dy = real.Dc[:1], real.Dc[1:]
    Br, By = real.Bc[:, :1], real.Bc[:, 1:]
    # u = Cc xc + Dr r + Dy Cy x ; with Baw (u - v) = 0 in the linear range
    A = np.block([[Ad + Bd @ Dy[None, :] @ Cy, Bd @ real.Cc[None, :]],
                  [By @ Cy, real.Ac]])
    B = np.vstack([Bd * Dr[0], Br])
    z = np.linalg.eigvals(A)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(z.astype(complex)) / real.ts     # z = 0 (delay states) -> -inf
    out = ClosedLoop(A, B, z, s, bool(np.max(np.abs(z)) < 1 - 1e-12))
    return out


def closed_loop_continuous(plant: Plant, design: Design, gains=None):
    """Analog loop of a continuous-time design: (A_cl, poles), plant x' = Ax + Bu, y = Cx,
    controller xc' = Ac xc + Bc w, u = Cc xc + Dc w (no saturation)."""
    Ac, Bc, Cc, Dc = design.analog(gains)
    Cy = plant.output_rows(design.outputs)
    Dy, By = Dc[:, 1:], Bc[:, 1:]
    A = np.block([[plant.A + plant.B @ Dy @ Cy, plant.B @ Cc], [By @ Cy, Ac]])
    return A, np.linalg.eigvals(A)


def damping(s_poles):
    """(ωn, ζ) of the s-plane poles, oscillatory ones sorted by ωn."""
    s = np.asarray(s_poles)
    osc = s[(s.imag > 1e-9) & np.isfinite(s)]
    osc = osc[np.argsort(np.abs(osc))]
    wn = np.abs(osc)
    return wn, -osc.real / wn


def flexible_damping(plant, cl, n_modes=1):
    """Damping of the closed-loop poles nearest the first n open-loop flexible modes."""
    ev = np.linalg.eigvals(plant.A)
    ev = ev[ev.imag > 1e-6]
    ev = ev[np.argsort(ev.imag)][:n_modes]
    s = cl.s_poles[(cl.s_poles.imag > 1e-9) & np.isfinite(cl.s_poles)]
    out = []
    for e in ev:
        if len(s) == 0:
            break
        j = int(np.argmin(np.abs(s - e)))
        out.append(float(-s[j].real / abs(s[j])))
    return out


def loop_response(plant: Plant, real: Realization, omega):
    """L(e^{iωT}) = -K(z) P(z) of the loop broken at the plant input (state space, no tf)."""
    Ad, Bd = plant.discrete(real.ts)
    Cy = plant.output_rows(real.inputs[1:])
    By, Dy = real.Bc[:, 1:], real.Dc[1:]
    out = np.empty(len(omega), complex)
    In, Ic = np.eye(len(Ad)), np.eye(real.nx)
    for k, w in enumerate(omega):
        z = np.exp(1j * w * real.ts)
        Pz = Cy @ np.linalg.solve(z * In - Ad, Bd[:, 0])
        Kz = real.Cc @ np.linalg.solve(z * Ic - real.Ac, By) + Dy if real.nx else Dy
        out[k] = -(Kz @ Pz)
    return out


def margins(plant: Plant, real: Realization, points=4000):
    """Gain/phase/stability margins of the loop broken at the plant input.

    The discrete loop L(e^{iωT}) is evaluated from the state space on a log grid up to the
    Nyquist frequency and handed to ``control.stability_margins`` as an FRD (a transfer-function
    conversion of a 20-state loop around a double integrator is too ill-conditioned)."""
    import control
    import warnings
    wmax = np.pi / real.ts
    omega = np.logspace(np.log10(wmax) - 5, np.log10(wmax) - 1e-6, points)
    L = loop_response(plant, real, omega)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, sm, wg, wp, ws = control.stability_margins(control.frd(L, omega, dt=real.ts))
    f = lambda v: None if v is None or not np.isfinite(v) else float(v)   # noqa: E731
    return {"gain_margin": f(gm),
            "gain_margin_db": f(20 * np.log10(gm)) if gm and np.isfinite(gm) and gm > 0 else None,
            "phase_margin_deg": f(pm), "stability_margin": f(sm),
            "w_gain_crossover": f(wp), "w_phase_crossover": f(wg),
            "note": "loop broken at the plant input; gain margin < 1 is a gain-reduction margin"}


# -- references and simulation -------------------------------------------------------------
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
class Trajectory:
    t: np.ndarray
    r: np.ndarray
    y: np.ndarray        # plant outputs at t_k (all outputs of the model)
    u: np.ndarray        # applied torque on [t_k, t_k+1)
    v: np.ndarray        # unsaturated command
    w: np.ndarray        # controller inputs (r, y_used)
    x: np.ndarray        # plant state at t_k
    outputs: list

    def output(self, name):
        return self.y[:, self.outputs.index(name)]


def simulate_discrete(plant, real: Realization, r, x0=None, saturate=True, exact_order=False,
                      single=False):
    """Exact sampled closed loop with the ZOH plant: x_{k+1} = Ad x_k + Bd u_k (numpy).
    ``exact_order``: the controller in the generated C's operation order; ``single``: in its
    float32 arithmetic (plant in double)."""
    Ad, Bd = plant.discrete(real.ts)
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
    t = np.arange(N + 1) * real.ts
    return Trajectory(t, np.asarray(r), np.array(Y), np.array(U), np.array(V), np.array(W),
                      np.array(X), plant.outputs)


def _plant_ode(plant):
    """x' = f(x, u) for cvodes: the generated ODE of the model (when it has one) at p, plus the
    modal damping of the plant; else the linear state space."""
    m = plant.model
    x, u = ca.SX.sym("x", plant.nx), ca.SX.sym("u")
    try:
        f = m.module.ode(m.method, m.n) if m.method in ("assumed_modes", "fem") else None
    except (ValueError, AttributeError):
        f = None
    if f is not None and f.size1_in(0) == plant.nx:
        A0 = m.state_space(plant.p, zeta=0.0)[0]
        return f(x, u, ca.DM(plant.p)) + ca.mtimes(ca.DM(plant.A - A0), x), x, u
    return ca.mtimes(ca.DM(plant.A), x) + ca.DM(plant.B) * u, x, u


def simulate(plant, real: Realization, r, x0=None, saturate=True, rtol=1e-10, atol=1e-12,
             progress=None):
    """Continuous plant (cvodes over each sample, torque held) + discrete controller."""
    ode, x, u = _plant_ode(plant)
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
            xk = F(x0=xk, u=uk)["xf"].full().ravel()
        if progress and k and k % 1000 == 0:
            progress(f"simulated {k}/{N} samples")
    t = np.arange(N + 1) * real.ts
    return Trajectory(t, np.asarray(r), np.array(Y), np.array(U), np.array(V), np.array(W),
                      np.array(X), plant.outputs)


def summary(plant, real, traj):
    cl = closed_loop(plant, real)
    tip = plant.tip or plant.hub
    it = plant.outputs.index(tip)
    e = traj.output(tip) - plant.y_ref[it] * traj.r
    return {"closed_loop_poles": [[float(z.real), float(z.imag)] for z in cl.poles],
            "stable": cl.stable, "spectral_radius": float(np.max(np.abs(cl.poles))),
            "flexible_damping": flexible_damping(plant, cl, 2),
            "ise_tip": float(real.ts * np.sum(e ** 2)), "u_peak": float(np.max(np.abs(traj.u))),
            "margins": margins(plant, real)}
