"""Parameter units: parsed with pint, checked against the parameter's kind, stored canonically.

The generated code takes parameter values as given, so a parameter set must be *coherent* in
one unit system: every unit must equal (factor 1) the system's unit for its kind. Two systems
are known: SI (m, kg, s) and US customary (in, lbf, s; mass in lbf·s²/in). A set is either all
in one of them or carries no units at all. Only the canonical spelling from :data:`SYSTEMS`
(a whitelisted character set) is ever stored — the user's text never reaches generated code.
"""
from __future__ import annotations

import re
from functools import lru_cache

from ..runtime.errors import ConfigError

# kind -> canonical unit, per system; "" for dimensionless quantities.
SYSTEMS = {
    "SI": {"length": "m", "modulus": "Pa", "density": "kg/m^3", "inertia": "kg*m^2",
           "mass": "kg", "area": "m^2", "second moment": "m^4", "stiffness": "N*m/rad",
           "translational stiffness": "N/m", "angular velocity": "rad/s", "force": "N",
           "acceleration": "m/s^2", "dimensionless": "", "torque": "N*m",
           "resistance": "ohm", "inductance": "H", "voltage": "V", "torque constant": "N*m/A",
           "back-emf constant": "V*s/rad"},
    "US": {"length": "in", "modulus": "lbf/in^2", "density": "lbf*s^2/in^4",
           "inertia": "lbf*in*s^2", "mass": "lbf*s^2/in", "area": "in^2",
           "second moment": "in^4", "stiffness": "lbf*in/rad",
           "translational stiffness": "lbf/in", "angular velocity": "rad/s", "force": "lbf",
           "acceleration": "in/s^2", "dimensionless": "", "torque": "lbf*in",
           "resistance": "ohm", "inductance": "H", "voltage": "V", "torque constant": "lbf*in/A",
           "back-emf constant": "V*s/rad"},
}
# Electrical kinds have one unit in both systems (the US customary set keeps SI electrical
# units, as the laboratory data of seed 000 App. F do): they do not decide a set's system.
NEUTRAL_KINDS = {k for k, u in SYSTEMS["SI"].items() if u and SYSTEMS["US"][k] == u}
SYSTEM_NAMES = {"SI": "SI (m, kg, s)", "US": "US customary (in, lbf, s)"}
CANONICAL_PATTERN = r"[A-Za-z0-9*/^]{0,32}"
# What may be handed to pint at all: unit names, numbers, operators, parentheses, spaces.
_INPUT_PATTERN = r"[A-Za-z0-9_*/^(). \-]{1,64}"
ANY_SYSTEM = "any"    # a unit every system shares (rad/s)
_DIMENSIONLESS = {"", "1", "dimensionless", "-"}


@lru_cache(maxsize=1)
def registry():
    """pint's default registry (≈0.6 s to build, so only when a unit needs parsing)."""
    import pint
    return pint.UnitRegistry()


@lru_cache(maxsize=512)
def _parse(text: str):
    """(dimensionality, {system: factor to that system's unit of the same dimension})."""
    ureg = registry()
    try:
        unit = ureg.Unit(text)
    except Exception:    # pint's parser raises many kinds (PintError, TypeError, ...)
        return None
    return unit.dimensionality


def _factor(text: str, target: str) -> float:
    ureg = registry()
    return ureg.Quantity(1.0, text).to(target).magnitude


def classify(name: str, unit, kind: str) -> tuple[str | None, str]:
    """(system or None, canonical unit) of one parameter's unit; ConfigError if it is bad.

    ``None`` as the system means "no unit given" (or a dimensionless quantity)."""
    if not isinstance(unit, str):
        raise ConfigError(f"parameter {name}: unit must be a string")
    text = unit.strip(" ")
    if kind not in SYSTEMS["SI"]:
        raise ConfigError(f"parameter {name}: no unit rule for kind {kind!r}")
    if kind == "dimensionless":
        if text not in _DIMENSIONLESS:
            raise ConfigError(f"parameter {name} is dimensionless; got unit {unit!r}")
        return None, ""
    if text == "":
        return None, ""
    if len({table[kind] for table in SYSTEMS.values()}) == 1 and text == SYSTEMS["SI"][kind]:
        return ANY_SYSTEM, text       # rad/s: the same in every system
    for system, table in SYSTEMS.items():   # our own spellings (checked with pint in tests)
        if text == table[kind]:
            return system, text
    if not re.fullmatch(_INPUT_PATTERN, text):
        raise ConfigError(f"parameter {name}: unit {unit!r} has characters a unit cannot have")
    dim = _parse(text)
    if dim is None:
        raise ConfigError(f"parameter {name}: cannot parse unit {text!r}")
    expected = registry().Unit(SYSTEMS["SI"][kind]).dimensionality
    if dim != expected:
        raise ConfigError(f"parameter {name} ({kind}): unit {text!r} is not a {kind} unit "
                          f"(expected e.g. {SYSTEMS['SI'][kind]} or {SYSTEMS['US'][kind]})")
    for system, table in SYSTEMS.items():
        if abs(_factor(text, table[kind]) - 1.0) < 1e-9:
            shared = len({tb[kind] for tb in SYSTEMS.values()}) == 1
            return (ANY_SYSTEM if shared else system), table[kind]
    raise ConfigError(f"parameter {name}: unit {text!r} is not coherent with SI (m, kg, s) or "
                      f"US customary (in, lbf, s); give it in {SYSTEMS['SI'][kind]} or "
                      f"{SYSTEMS['US'][kind]}")


def canonical_units(set_name: str, entries: dict, kinds: dict) -> dict[str, str]:
    """{parameter: canonical unit} of one parameter set, checked for one coherent system.

    ``entries`` maps parameter names to the unit text given, ``kinds`` to their kind."""
    out, systems = {}, {}
    for name, unit in entries.items():
        system, canonical = classify(name, unit, kinds[name])
        if not re.fullmatch(CANONICAL_PATTERN, canonical):   # cannot happen: SYSTEMS is ours
            raise ConfigError(f"parameter {name}: internal unit {canonical!r} not canonical")
        out[name] = canonical
        if kinds[name] != "dimensionless" and system != ANY_SYSTEM \
                and not (kinds[name] in NEUTRAL_KINDS and system):
            systems[name] = system
    used = {s for s in systems.values() if s is not None}
    if len(used) > 1:
        first = next((n, s) for n, s in systems.items() if s is not None)
        odd = next(n for n, s in systems.items() if s is not None and s != first[1])
        raise ConfigError(f"parameter {odd} in set {set_name!r} is in "
                          f"{SYSTEM_NAMES[systems[odd]]} but {first[0]} is in "
                          f"{SYSTEM_NAMES[first[1]]}; use one unit system per set")
    if used and None in systems.values():
        odd = next(n for n, s in systems.items() if s is None)
        raise ConfigError(f"parameter {odd} in set {set_name!r} has no unit while others do; "
                          f"give every unit in {SYSTEM_NAMES[used.pop()]}")
    return out
