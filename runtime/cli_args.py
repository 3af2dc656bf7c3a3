"""What every CLI verb shares: parsing NAME=VALUE options, building the model, running a
solver so that a numerical failure is one line (``SolverError``), progress on stderr."""
from __future__ import annotations

import contextlib
import io
import os
import re
import sys
import tempfile

import numpy as np

from . import options
from .errors import IDENTIFIER_PATTERN, BuildError, ConfigError, SolverError

# --output accepts an output's name, or the kind of one: hub (hub_angle), tip (tip_position)
OUTPUT_KINDS = {"hub": "hub_angle", "tip": "tip_position", "rotor": "rotor_angle"}


def _overrides(items):
    out = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--param expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        if not re.fullmatch(IDENTIFIER_PATTERN, k.strip(" ")):
            raise ConfigError(f"--param: bad parameter name {k[:40]!r}")
        out[k.strip(" ")] = v.strip()
    return out


def _assumptions(items):
    out = {}
    for item in items:
        k, _, v = item.partition("=")
        if v.lower() not in ("true", "false"):
            raise ConfigError(f"--assume expects FLAG=true|false, got {item!r}")
        out[k.strip()] = v.lower() == "true"
    return out


def _progress(msg):
    print(f"[flexsym] {msg}", file=sys.stderr, flush=True)


def _model(args):
    from .model import Model, needs_generation
    options.check_modes(args.method, args.modes)
    assume = _assumptions(args.assume) or None
    if needs_generation(args.config, assume):    # validate before deriving anything
        from ..templates.ondemand import check_parameters
        check_parameters(args.config, assume, args.set_name, _overrides(args.param))
    model = Model(args.config, args.method, args.modes, args.backend, assume, progress=_progress)
    values = model.resolve_parameters(args.set_name, _overrides(args.param))
    if getattr(args, "input", None) is not None:
        model.input_index(args.input)
    return model, values, model.params(values)


def _output(model, name):
    """An output by name, or by kind (hub, tip)."""
    if name in model.outputs:
        return name
    kind = OUTPUT_KINDS.get(name)
    match = [o for o in model.outputs if model.output_kind(o) == kind]
    if not match:
        raise ConfigError(f"unknown output {name!r} (known: {', '.join(model.outputs)})")
    return match[0]


def _point(values) -> str:
    """A parameter point in one short line (for solver error messages)."""
    text = ", ".join(f"{k}={v:.6g}" if isinstance(v, (int, float)) else f"{k}={v}"
                     for k, v in dict(values or {}).items())
    return f"({text[:200]})" if text else "(the parameter set's values)"


@contextlib.contextmanager
def _stderr_held(hold=True):
    """While a solver runs, what it writes to stderr — CasADi and SUNDIALS warnings, through
    Python's sys.stderr or straight to file descriptor 2 — is held back: dropped when the
    solver fails (the one-line error replaces it), replayed when it succeeds."""
    if not hold:
        yield
        return
    try:
        sys.stderr.flush()
    except (AttributeError, OSError, ValueError):
        pass
    saved = os.dup(2)
    native = tempfile.TemporaryFile()
    os.dup2(native.fileno(), 2)
    old_stream, text = sys.stderr, io.StringIO()
    sys.stderr = text
    ok = False
    try:
        yield
        ok = True
    finally:
        sys.stderr = old_stream
        os.dup2(saved, 2)
        os.close(saved)
        if ok:
            native.seek(0)
            held = native.read().decode("utf-8", "replace") + text.getvalue()
            if held:
                old_stream.write(held)
                old_stream.flush()
        native.close()


def _solve(what, values, fn, *args, hold=True, **kwargs):
    """``fn(*args)``; a numerical failure inside (CVODES/casadi RuntimeError, a singular
    matrix, overflow) becomes a one-line SolverError naming ``what`` and the point."""
    try:
        with _stderr_held(hold), np.errstate(over="ignore", invalid="ignore",
                                                divide="ignore"):
            return fn(*args, **kwargs)
    except (ConfigError, BuildError, KeyboardInterrupt):
        raise
    except (RuntimeError, np.linalg.LinAlgError, ArithmeticError, ValueError,
            MemoryError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[-1][:160]
        raise SolverError(f"{what} failed at {_point(values)}: {first}") from None


def _one_line(exc) -> str:
    return " ".join(str(exc).split())[:500] or type(exc).__name__


def version() -> str:
    """``flexsym <installed version>`` for ``--version``."""
    from importlib.metadata import PackageNotFoundError, version as _v
    try:
        return f"flexsym {_v('flexsym')}"
    except PackageNotFoundError:
        return "flexsym (not installed)"
