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
        check_parameters(args.config, assume, args.set_name, _overrides(args.param),
                         strict=getattr(args, "strict", False))
    model = Model(args.config, args.method, args.modes, args.backend, assume, progress=_progress)
    values = model.resolve_parameters(args.set_name, _overrides(args.param),
                                      strict=getattr(args, "strict", False))
    from .electromechanical import linear_note
    if linear_note(model) and getattr(args, "verb", None) not in ("simulate", "openloop"):
        _progress(f"linear analysis: {linear_note(model)} (simulate includes them)")
    if model.electrical_states and getattr(args, "verb", None) in ("eig", "modes"):
        _progress("motors add no energy: these are the mechanical modes; the electromechanical "
                  "poles are the eigenvalues of the state space (armature currents included)")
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


def frequency_scale(model, set_name, p):
    """How the natural frequencies of a set are printed.

    Parameters
    ----------
    model : flexsym.runtime.model.Model
    set_name : str or None
        The parameter set (None: the configuration's default).
    p : (n_p,) array
        The parameter vector.

    Returns
    -------
    tuple
        ``(scale, key, label, note)``: a physical set gives ``(1, "omega", "omega [rad/s]",
        None)`` (Hz beside it); a dimensionless set gives ω̄ = ω/ω_ref with ω_ref = ω at
        λ = 1 of the reference field (a beam: √(EI/(ρA L⁴)), so ω̄ = λ²), key ``omega_bar``,
        label ``omega_bar [-]`` and a one-line note defining it (no Hz: there is no time unit).
    """
    power = model.meta.get("lambda_power")
    if not (power and model.is_dimensionless(set_name)):
        return 1.0, "omega", "omega [rad/s]", None
    scale = float(np.ravel(model.omega(np.array([1.0]), p))[0])
    field = model.meta.get("reference_field") or "the reference field"
    ref = "sqrt(EI/(rho A L^4))" if power == 4 else "its wave speed / length"
    note = (f"dimensionless set: omega_bar = omega/omega_ref, omega_ref = {ref} of the field "
            f"{field} (omega at lambda = 1), so omega_bar = lambda^{power // 2:g}; no Hz (no "
            "time unit)")
    return scale, "omega_bar", "omega_bar [-]", note
