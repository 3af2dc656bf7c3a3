"""Controllers as data: presets and strict-key TOML files (``runtime/control/presets/``).

A :class:`Controller` names its kind (``pd``, ``pid``, ``pd_tip``, ``lqg``, ``rate``), gains,
fixed options, sample time [s], actuator limit (configuration unit of its input), anti-windup,
the outputs it feeds back, the input it drives (default: the first torque) and, for a tuned
controller, the reference it was tuned for: a slew of the hub angle, or a named maneuver of the
configuration (a disturbance the loop regulates against). Every key is checked; errors are
one-line :class:`ConfigError`.
"""
from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import ConfigError, IDENTIFIER_PATTERN

CONTROLLER_DIR = Path(__file__).resolve().parent / "presets"
KINDS = ("pd", "pid", "pd_tip", "lqg", "rate")
RATE_OUTPUTS = 4          # rate feedback: gains k1..k4, one per fed-back output
ANTI_WINDUP = ("none", "clamping", "back_calculation")
TIME_DOMAINS = ("discrete", "continuous")
GAINS = {  # tunable gains per kind (lqg: the state-feedback row K1..Kn, added at realization)
    "pd": ("kp", "kd"),
    "pid": ("kp", "ki", "kd"),
    "pd_tip": ("kp", "kd", "kt", "ktd"),
    "lqg": ("q_theta", "q_tip", "q_rate", "r"),   # LQR weights (K follows); or K1..Kn given
    "rate": tuple(f"k{i + 1}" for i in range(RATE_OUTPUTS)),   # u = -Σ kᵢ dyᵢ/dt
}
OPTIONS = {  # fixed (non-tuned) numbers per kind
    "pd": ("tf",), "pid": ("tf", "tt"), "pd_tip": ("tf",),
    "lqg": ("q_tip_rate", "q_state", "w_process", "v_theta", "v_tip", "kleinman"),
    "rate": ("tf", "zeta_design"),
}
NONNEGATIVE = {"kp", "kd", "ki", "tf", "tt", "q_theta", "q_tip", "q_rate", "q_tip_rate",
               "q_state", "r", "w_process", "v_theta", "v_tip", "zeta_design"}
TOP_KEYS = {"name", "kind", "description", "time_domain", "sample_time", "u_max", "anti_windup",
            "outputs", "gains", "options", "tune", "reference", "input"}
PROFILES = ("cycloidal", "step", "maneuver")
REFERENCE_KEYS = ("profile", "amplitude", "move_time", "horizon")
MANEUVER_KEYS = ("profile", "maneuver", "horizon")
PRESETS = {
    "pd": "PD on the hub angle (derivative on the measurement, filtered)",
    "pid": "PID on the hub angle, clamping anti-windup",
    "pd_tip": "PD on the hub angle plus tip-deflection feedback",
    "lqg": "LQR on the plant state + steady-state Kalman predictor on hub angle and tip",
}
DEFAULT_TS = 1e-3

C_KEYWORDS = {"auto", "break", "case", "char", "const", "continue", "default", "do", "double",
              "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
              "register", "restrict", "return", "short", "signed", "sizeof", "static",
              "struct", "switch", "typedef", "union", "unsigned", "void", "volatile", "while"}


def check_identifier(name, what: str) -> str:
    """``name`` if it is a C identifier of at most 32 characters and no C keyword."""
    if not isinstance(name, str) or not re.fullmatch(IDENTIFIER_PATTERN, name) \
            or name in C_KEYWORDS:
        raise ConfigError(f"bad identifier for {what}: {name!r} (letters, digits, _; starts "
                          f"with a letter; at most 32 characters; not a C keyword)")
    return name


# -- controller definitions -------------------------------------------------------------------
@dataclass
class Controller:
    """A controller as data: kind, gains, fixed options, sample time [s], command limit, anti-
    windup, outputs fed back, input driven, and the reference it was tuned for."""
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
    reference: dict | None = None                 # the slew it was tuned for (profile, ...)
    input: str | None = None                      # the input it drives (None: first torque)

    @property
    def regulator(self) -> bool:
        """A loop without a reference: it acts against disturbances (maneuvers)."""
        return self.kind == "rate"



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
    """A :class:`Controller` from a TOML table, every key and value checked (one-line ConfigError)."""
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
    ref = _reference(data.get("reference"), source)
    if kind == "rate":
        if not 1 <= len(outputs) <= RATE_OUTPUTS:
            raise ConfigError(f"{source}: a rate controller names 1 to {RATE_OUTPUTS} outputs "
                              f"(u = -k1 dy1/dt - k2 dy2/dt ...)")
        extra = [k for k in list(gains) + list(tune) if int(k[1:]) > len(outputs)]
        if extra:
            raise ConfigError(f"{source}: gain {extra[0]} has no output (outputs: {outputs})")
        if ref is not None and ref["profile"] != "maneuver":
            raise ConfigError(f"{source}: a rate controller regulates: its [reference] is "
                              f"a maneuver (profile = \"maneuver\")")
    elif ref is not None and ref["profile"] == "maneuver":
        raise ConfigError(f"{source}: a {kind} controller tracks a slew (cycloidal or step)")
    actuator = data.get("input")
    if actuator is not None:
        actuator = check_identifier(actuator, "controller input")
    return Controller(name, kind, ts, umax, aw, td, outputs, gains, options, list(tune), desc,
                      reference=ref, input=actuator)


def _reference(raw, source):
    """The ``[reference]`` table: profile, amplitude [rad], move_time [s], horizon [s]; or
    profile = "maneuver", maneuver (its name in the configuration), horizon [s]."""
    if raw is None:
        return None
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: [reference] must be a table")
    if raw.get("profile") == "maneuver":
        if set(raw) != set(MANEUVER_KEYS):
            raise ConfigError(f"{source}: a maneuver [reference] needs exactly "
                              f"{', '.join(MANEUVER_KEYS)}")
        name = raw["maneuver"]
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_]{1,32}", name):
            raise ConfigError(f"{source}: reference.maneuver must be a maneuver name")
        return {"profile": "maneuver", "maneuver": name,
                "horizon": _number(raw["horizon"], f"{source}: reference.horizon",
                                   positive=True)}
    unknown = sorted(set(raw) - set(REFERENCE_KEYS))
    if unknown or set(raw) != set(REFERENCE_KEYS):
        raise ConfigError(f"{source}: [reference] needs exactly {', '.join(REFERENCE_KEYS)}"
                          + (f" (unknown: {unknown[0]!r})" if unknown else ""))
    if raw["profile"] not in PROFILES:
        raise ConfigError(f"{source}: reference.profile must be cycloidal, step or maneuver, "
                          f"got {raw['profile']!r}")
    out = {"profile": raw["profile"]}
    for k in REFERENCE_KEYS[1:]:
        out[k] = _number(raw[k], f"{source}: reference.{k}", positive=True)
    if out["horizon"] < out["move_time"]:
        raise ConfigError(f"{source}: reference.horizon must be >= move_time")
    return out



def load_controller(spec: str | Controller | dict, overrides: dict | None = None) -> Controller:
    """A preset name, a controller TOML (path, or a name in runtime/control/presets/), a dict."""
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


