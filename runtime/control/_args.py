"""Range-checked numbers of the controller verbs (``--assume``/``--param`` lists are parsed
by the main CLI's :mod:`flexsym.runtime.cli_args`)."""
from __future__ import annotations

import math

from ..cli_args import _assumptions as assumptions, _overrides as overrides  # noqa: F401
from ..errors import ConfigError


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
