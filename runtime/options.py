"""Range checks of every numeric option, shared by all CLI verbs and the Python API.

argparse ``type=`` validators (a bad value is a one-line usage error before any work) and
plain checks for the values the Model methods receive. The caps bound memory and time: each
is about what finishes in a minute on a laptop, and every message names its cap.

    parser.add_argument("-k", type=count("-k", MAX_K))
    parser.add_argument("--wmin", type=real("--wmin", low=0.0, low_open=True))
    check_count(k, "k", MAX_K)            # at the top of Model.eigenvalues
"""
from __future__ import annotations

import argparse
import math
import re

import numpy as np

from .errors import ConfigError

MAX_K = 60                 # eigenvalues / mode shapes per call
MAX_ZEROS = 16             # the zero search grows with k² (k = 20 takes ~30 s)
MAX_SWEEP_K = 20
MAX_MODES = {"assumed_modes": 30, "system_modes": 60, "fem": 300}   # n per method
MAX_POINTS = 20000         # frequency / time grid points
MAX_TFINAL = 100.0         # s of simulated time
MAX_SWEEP_POINTS = 2000
MAX_JOBS = 64
MAX_TORQUE = 1.0e12
MAX_FREQUENCY = 1.0e9      # rad/s
_INT = re.compile(r"[+-]?\d{1,12}")


def count(name: str, cap: int, low: int = 1):
    """argparse type: an integer in low..cap."""
    def parse(text: str) -> int:
        t = str(text).strip()
        if not _INT.fullmatch(t):
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r:.30}")
        v = int(t)
        if not low <= v <= cap:
            raise argparse.ArgumentTypeError(f"{name} must be in {low}..{cap}, got {v}")
        return v
    parse.__name__ = "integer"
    return parse


def real(name: str, low: float | None = None, high: float | None = None,
         low_open: bool = False, high_open: bool = False):
    """argparse type: a finite float, optionally within [low, high] (open ends on request)."""
    def parse(text: str) -> float:
        try:
            v = float(str(text).strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r:.30}") \
                from None
        check_real(v, name, low, high, low_open, high_open, error=argparse.ArgumentTypeError)
        return v
    parse.__name__ = "number"
    return parse


def check_real(v, name, low=None, high=None, low_open=False, high_open=False,
               error=ConfigError) -> float:
    """``v`` if it is a finite real within the bounds, else ``error`` naming the bound."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
        raise error(f"{name} must be a number, got {v!r:.30}")
    v = float(v)
    if not math.isfinite(v):
        raise error(f"{name} must be finite, got {v}")
    if low is not None and (v <= low if low_open else v < low):
        raise error(f"{name} must be {'>' if low_open else '>='} {low:g}, got {v:g}")
    if high is not None and (v >= high if high_open else v > high):
        raise error(f"{name} must be {'<' if high_open else '<='} {high:g}, got {v:g}")
    return v


def check_count(k, name: str = "k", cap: int = MAX_K, allow_none: bool = False):
    """``k`` if it is an integer in 1..cap (None passes when ``allow_none``), else ConfigError."""
    if k is None and allow_none:
        return k
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
        raise ConfigError(f"{name} must be an integer, got {k!r:.30}")
    if not 1 <= k <= cap:
        raise ConfigError(f"{name} must be in 1..{cap}, got {k}")
    return int(k)


def check_zeta(zeta) -> float:
    """A modal damping ratio: finite, 0 <= ζ < 1."""
    return check_real(zeta, "zeta", 0.0, 1.0, high_open=True)


def check_grid(values, name: str, positive: bool = False, increasing: bool = False,
               cap: int = MAX_POINTS, high: float | None = None) -> np.ndarray:
    """A 1-D grid (times, frequencies): finite, at most ``cap`` points, optionally > 0,
    strictly increasing and <= ``high``."""
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be an array of numbers") from None
    a = np.atleast_1d(a)
    if a.ndim != 1 or a.size == 0:
        raise ConfigError(f"{name} must be a non-empty 1-D array")
    if a.size > cap:
        raise ConfigError(f"{name} has {a.size} points; at most {cap}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{name} must be finite")
    if positive and np.any(a <= 0):
        raise ConfigError(f"{name} must be > 0")
    if increasing and np.any(np.diff(a) <= 0):
        raise ConfigError(f"{name} must be strictly increasing")
    if high is not None and np.any(np.abs(a) > high):
        raise ConfigError(f"{name} must be <= {high:g} in magnitude")
    return a


def check_times(t) -> np.ndarray:
    """A simulation time grid: >= 2 finite, strictly increasing times spanning <= MAX_TFINAL."""
    a = check_grid(t, "t", increasing=True, cap=MAX_POINTS * 5)
    if a.size < 2:
        raise ConfigError("t needs at least 2 times")
    if a[-1] - a[0] > MAX_TFINAL:
        raise ConfigError(f"t spans {a[-1] - a[0]:g} s; at most {MAX_TFINAL:g} s")
    return a


def check_frequencies(omega) -> np.ndarray:
    """Frequencies of a frequency response: finite, >= 0, <= MAX_FREQUENCY, <= MAX_POINTS."""
    a = check_grid(omega, "omega", high=MAX_FREQUENCY)
    if np.any(a < 0):
        raise ConfigError("omega must be >= 0")
    return a


def check_modes(method: str, n) -> None:
    """The --modes count of a method against its cap (None: the configuration's default)."""
    if n is None or method not in MAX_MODES:
        return
    check_count(n, f"--modes for {method}", MAX_MODES[method])


def check_args(args) -> None:
    """Cross-option checks after parsing (each option alone is checked by its type)."""
    method = getattr(args, "method", None)
    if method is not None:
        check_modes(method, getattr(args, "modes", None))
    if getattr(args, "wmin", None) is not None and getattr(args, "wmax", None) is not None:
        if not args.wmax > args.wmin:
            raise ConfigError(f"--wmax must be > --wmin, got {args.wmax:g} <= {args.wmin:g}")


def add_numeric_types(verb: str, parser) -> None:
    """Install the validators on the numeric options of one sub-parser (by option name)."""
    caps = {"zeros": MAX_ZEROS, "sweep": MAX_SWEEP_K}
    points = {"bode": MAX_POINTS, "simulate": MAX_POINTS * 5}
    types = {
        "k": count("-k", caps.get(verb, MAX_K)),
        "modes": count("--modes", max(MAX_MODES.values())),
        "wmin": real("--wmin", low=0.0, low_open=True, high=MAX_FREQUENCY),
        "wmax": real("--wmax", low=0.0, low_open=True, high=MAX_FREQUENCY),
        "points": count("--points", points.get(verb, MAX_POINTS), low=2),
        "zeta": real("--zeta", 0.0, 1.0, high_open=True),
        "torque": real("--torque", -MAX_TORQUE, MAX_TORQUE),
        "tfinal": real("--tfinal", 0.0, MAX_TFINAL, low_open=True),
        "jobs": count("--jobs", MAX_JOBS),
    }
    for action in parser._actions:
        if action.dest in types and action.type in (int, float, None) and action.nargs is None \
                and not action.option_strings == []:
            action.type = types[action.dest]


def vary_count(text: str) -> int:
    """The N of ``--vary NAME=START:STOP:N``: 2..MAX_SWEEP_POINTS."""
    return count("--vary N", MAX_SWEEP_POINTS, low=2)(text)


def check_response(omega, zeta) -> None:
    """Arguments of Model.frequency_response."""
    check_frequencies(omega)
    check_zeta(zeta)


def check_simulation(u, t, zeta) -> None:
    """Arguments of Model.simulate: time grid, damping and (when a number) the input."""
    check_times(t)
    check_zeta(zeta)
    if not callable(u):
        check_grid(u, "u", cap=MAX_POINTS * 5, high=MAX_TORQUE)
