"""Parsing of the command-line values the controller verbs own: the common ``--assume`` and
``--param`` lists (the same grammar as the main CLI's) and range-checked numbers."""
from __future__ import annotations

import math

from ..errors import ConfigError


def overrides(items) -> dict:
    """``["NAME=VALUE", ...]`` -> {NAME: "VALUE"} (values are validated by the model)."""
    out = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--param expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def assumptions(items) -> dict:
    """``["FLAG=true|false", ...]`` -> {FLAG: bool}."""
    out = {}
    for item in items:
        k, _, v = item.partition("=")
        if v.lower() not in ("true", "false"):
            raise ConfigError(f"--assume expects FLAG=true|false, got {item!r}")
        out[k.strip()] = v.lower() == "true"
    return out


def number(v, option: str, low=None, strict=False, integer=False, allow_inf=False,
           high=None):
    """``v`` as a float (int with ``integer``) if finite and within the bounds, else a one-line
    :class:`ConfigError` naming ``option``. ``strict``: v > low instead of v >= low."""
    if v is None or isinstance(v, bool):
        raise ConfigError(f"{option} must be a number, got {v!r}")
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ConfigError(f"{option} must be a number, got {v!r}") from None
    if math.isnan(x) or (math.isinf(x) and not allow_inf):
        raise ConfigError(f"{option} must be finite, got {v!r}")
    if integer and (not math.isfinite(x) or x != int(x)):
        raise ConfigError(f"{option} must be an integer, got {v!r}")
    if low is not None and (x <= low if strict else x < low):
        raise ConfigError(f"{option} must be {'>' if strict else '>='} {low:g}, got {x:g}")
    if high is not None and x > high:
        raise ConfigError(f"{option} must be <= {high:g}, got {x:g}")
    return int(x) if integer else x
