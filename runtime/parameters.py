"""Parameter vectors from the generated metadata: named sets, overrides, dimensionless groups.

A set is given in physical parameters or, where the configuration declares them, in its
dimensionless groups; ``groups_to_physical`` / ``physical_to_groups`` are generated Functions.
Values are numbers or strings parsed strictly (never evaluated), then checked against each
parameter's sign constraint.
"""
from __future__ import annotations

import math
import re
import warnings

import numpy as np

from .errors import ConfigError, UnusedParameterWarning

NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(nan|inf|infinity)",
                    re.IGNORECASE)


def parse_number(name: str, raw) -> float:
    """A finite number from a string or a number; never eval'd."""
    if isinstance(raw, bool):
        raise ConfigError(f"parameter {name}: not a number: {raw!r}")
    if isinstance(raw, (int, float)):
        value = float(raw)
    else:
        text = str(raw).strip()
        if len(text) > 64:
            raise ConfigError(f"parameter {name}: not a number: {text[:20]!r}...")
        if not NUMBER.fullmatch(text):
            raise ConfigError(f"parameter {name}: not a number: {text!r}")
        value = float(text)
    if not math.isfinite(value):
        raise ConfigError(f"parameter {name}: value must be finite, got {raw!r}")
    return value


def check_value(name: str, value: float, constraint: str, kind: str = "") -> float:
    """A parameter value within its declared sign/constraint, else a one-line ConfigError."""
    what = f" ({kind})" if kind else ""
    if constraint == "positive" and value <= 0.0:
        raise ConfigError(f"parameter {name}{what} must be > 0, got {value:g}")
    if constraint == "nonnegative" and value < 0.0:
        raise ConfigError(f"parameter {name}{what} must be >= 0, got {value:g}")
    return value


class Parameters:
    """The parameter contract of one generated configuration."""

    def __init__(self, meta: dict, to_physical=None, to_groups=None):
        self.meta = meta
        self.specs = {p["name"]: p for p in meta["parameters"]}
        self.names = [p["name"] for p in meta["parameters"]]
        self.groups = [g["name"] for g in meta["groups"]]
        self.sets = meta["parameter_sets"]
        self.default_set = meta["default_set"]
        self._to_physical, self._to_groups = to_physical, to_groups

    def _set(self, set_name):
        set_name = set_name or self.default_set
        if set_name not in self.sets:
            raise ConfigError(f"unknown parameter set {set_name!r} for {self.meta['config']} "
                              f"(known: {', '.join(sorted(self.sets))})")
        return set_name, dict(self.sets[set_name]["values"])

    def is_dimensionless(self, set_name=None) -> bool:
        """Whether a set is given in the dimensionless groups."""
        _, values = self._set(set_name)
        return bool(self.groups) and bool(values) and set(values) <= set(self.groups)

    def group_values(self, set_name=None, overrides=None) -> dict:
        """The dimensionless groups of a set (given in them, or computed from its values)."""
        if not self.groups:
            raise ConfigError(f"{self.meta['config']} declares no dimensionless groups")
        set_name, values = self._set(set_name)
        if self.is_dimensionless(set_name) and not overrides:
            return values
        p = self.vector(self.resolve(set_name, overrides))
        g = np.asarray(self._to_groups(p), float).ravel()
        return dict(zip(self.groups, map(float, g)))

    def unused_message(self, key: str) -> str:
        """Why ``key`` (a declared parameter outside the vector) has no effect, in one line."""
        flags = self.meta.get("parameter_assumptions", {}).get(key)
        where = (f"it is used with {' or '.join(flags)}" if flags else
                 "no single assumption change uses it")
        return (f"parameter {key!r} is not used by {self.meta['config']} under these "
                f"assumptions ({where})")

    def drop_unused(self, overrides=None, strict=False) -> dict:
        """``overrides`` without the declared parameters the active assumptions do not use.

        Each dropped name is an :class:`UnusedParameterWarning` naming the assumption that
        would use it, or with ``strict`` a :class:`ConfigError`.
        """
        out = {}
        for key, raw in dict(overrides or {}).items():
            if (key not in self.specs and key not in self.groups
                    and key in self.meta["all_parameters"]):
                if strict:
                    raise ConfigError(self.unused_message(key))
                warnings.warn(self.unused_message(key) + "; ignored", UnusedParameterWarning,
                              stacklevel=3)
                continue
            out[key] = raw
        return out

    def resolve(self, set_name=None, overrides=None, strict=False) -> dict:
        """{name: value} of the active parameters: a set plus overrides (strings or numbers).

        A declared parameter the active assumptions do not use is a warning and ignored
        (``strict``: a :class:`ConfigError`); an undeclared name is always an error.
        """
        set_name, values = self._set(set_name)
        overrides = self.drop_unused(overrides, strict)
        group_over = {k: overrides.pop(k) for k in list(overrides) if k in self.groups}
        if group_over or self.is_dimensionless(set_name):
            if overrides:
                raise ConfigError(f"cannot mix dimensionless groups with physical parameter "
                                  f"{next(iter(overrides))!r}; give one or the other")
            groups = self.group_values(set_name) if not self.is_dimensionless(set_name) \
                else values
            for key, raw in group_over.items():
                groups[key] = parse_number(key, raw)
            for g in self.meta["groups"]:
                check_value(g["name"], groups[g["name"]], g["constraint"], "dimensionless")
            p = np.asarray(self._to_physical([groups[g] for g in self.groups]), float).ravel()
            values = dict(zip(self.names, map(float, p)))
        for key, raw in overrides.items():
            if key not in self.specs:
                raise ConfigError(f"unknown parameter {key!r} for {self.meta['config']} "
                                  f"(known: {', '.join(self.names + self.groups)})")
            values[key] = parse_number(key, raw)
        out = {}
        for name in self.names:
            if name not in values:
                raise ConfigError(f"missing parameter {name!r} in set {set_name!r}")
            spec = self.specs[name]
            out[name] = check_value(name, float(values[name]), spec["constraint"], spec["kind"])
        return out

    def vector(self, values: dict):
        """The parameter vector p (order of ``names``) of validated values."""
        return np.array([float(values[k]) for k in self.names])

    def units(self, set_name=None) -> dict:
        """{parameter: unit string} of a set."""
        set_name, _ = self._set(set_name)
        return dict(self.sets[set_name]["units"])

    def quantity_units(self, set_name=None) -> dict:
        """Units of length, torque, force, angle, time: the given set's, else the first
        physical set's (a dimensionless default set may sit next to a physical one)."""
        order = [set_name] if set_name else [self.default_set] + sorted(self.sets)
        for name in order:
            q = self.sets[name]["quantity_units"]
            if q["length"] != "1":
                return dict(q)
        return dict(self.sets[order[0]]["quantity_units"])
