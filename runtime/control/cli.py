"""Controller verbs of the ``flexsym`` command line (discovered by :mod:`flexsym.runtime.cli`).

    flexsym closed-loop CONFIG --controller pd|pid|pd_tip|lqg|FILE.toml [--profile cycloidal|step]
                 [--amplitude A --move-time T --horizon H] [--linear] [--out DIR] [--json]
    flexsym tune CONFIG --controller ... [--objective ise_tip+settling] [--min-margin 0.5]
                 [--min-damping 0.05] [--damping-bandwidth W] [--min-decay 0.1]
                 [--robust M_tip=-50%,+50%] [--max-iter 500] [--save tuned.toml] [--out DIR]
    flexsym export-c CONFIG --controller ... --out DIR [--prefix NAME] [--no-plant] [--steps N]

All take the common options (--set, --param, --assume, --method, --modes, --json) and
--sample-time, --u-max, --zeta (modal damping of the plant, default 0.01). ``--method exact``
(the default of the common options) means the state-space truncation ``assumed_modes`` (``fem``
where assumed modes do not apply). The reference slew is the controller file's ``[reference]``
(written by ``tune --save``) unless options override it. Every numeric option is range-checked
(one-line :class:`ConfigError`); solver failures are one-line SolverErrors.
"""
from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np

from ..errors import ConfigError, SolverError
from .closed_loop import closed_loop, closed_loop_continuous, flexible_damping, ise, poles_json
from .controllers import PRESETS, PROFILES, load_controller
from .design import design
from .output import plot_poles, plot_slews, print_closed_loop, print_tune, summary, write_toml
from .requirements import assess
from .simulation import excitation, simulate, simulate_discrete
from .tuning import TERMS
from ._args import assumptions, number, overrides
from .plant import make_plant


def _progress(msg):
    print(f"[flexsym] {msg}", file=sys.stderr, flush=True)


def _controller_options(sp):
    sp.add_argument("--controller", required=True, metavar="NAME|FILE",
                    help=f"preset ({', '.join(PRESETS)}) or controller TOML")
    sp.add_argument("--sample-time", type=float, default=None, help="override [s]")
    sp.add_argument("--u-max", type=float, default=None, help="torque limit override")
    sp.add_argument("--zeta", type=float, default=None,
                    help="plant modal damping of every flexible mode (default: the "
                         "configuration's [modal_damping] for the set, else 0.01)")


def _slew_options(sp):
    sp.add_argument("--maneuver", default=None, metavar="NAME",
                    help="excite a regulator (rate controller) with the configuration's "
                         "maneuver NAME (default: the controller's [reference])")
    sp.add_argument("--amplitude", type=float, default=None,
                    help="slew [rad] (default: the controller's [reference], else 0.5)")
    sp.add_argument("--profile", default=None, choices=list(PROFILES),
                    help="reference profile (default: the controller's [reference], else "
                         "cycloidal)")
    sp.add_argument("--move-time", type=float, default=None,
                    help="cycloidal move time [s] (default: the controller's, else the shortest "
                         "move whose rigid-body torque peak is half the torque limit, >= 0.5 s)")
    sp.add_argument("--horizon", type=float, default=None,
                    help="simulated time [s] (default: the controller's, else max(1.5, 3 x move "
                         "time))")


def register(sub, common):
    """Add the closed-loop, tune and export-c verbs to the ``flexsym`` parser."""
    c = sub.add_parser("closed-loop", help="closed-loop slew (cvodes plant + discrete controller)")
    common(c)
    _controller_options(c)
    _slew_options(c)
    c.add_argument("--linear", action="store_true", help="no saturation")
    c.add_argument("--out", default=None, help="folder for slew.png")
    t = sub.add_parser("tune", help="gradient-based gain tuning (CasADi + IPOPT)")
    common(t)
    _controller_options(t)
    _slew_options(t)
    t.add_argument("--objective", default="ise_tip",
                   help="sum of [weight*]term, terms: " + ", ".join(TERMS))
    t.add_argument("--min-margin", type=float, default=0.5,
                   help="minimum over frequency of abs(1 + L), the return difference (0.5: >= 6 dB, "
                        ">= 29 deg)")
    t.add_argument("--min-damping", type=float, default=0.05,
                   help="minimum damping of every closed-loop pole below --damping-bandwidth")
    t.add_argument("--damping-bandwidth", type=float, default=None,
                   help="[rad/s] (default: 2 x the first flexible mode)")
    t.add_argument("--min-decay", type=float, default=0.1,
                   help="every closed-loop mode decays at least as exp(-value t) [1/s]")
    t.add_argument("--robust", action="append", default=[], metavar="NAME=V1,V2|-50%,+50%",
                   help="also optimize over these parameter values (repeatable)")
    t.add_argument("--max-iter", type=int, default=500,
                   help="IPOPT iterations (the rig's voltage-input pd_tip takes ~230)")
    t.add_argument("--save", default=None, help="write the tuned controller as TOML")
    t.add_argument("--out", default=None, help="folder for before/after plots and result.json")
    e = sub.add_parser("export-c", help="C99 controller (+ plant) with harness, Makefile, CMake")
    common(e)
    _controller_options(e)
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--prefix", default=None, help="symbol prefix (default CONFIG_CONTROLLER)")
    e.add_argument("--no-plant", action="store_true", help="without the HIL plant model")
    e.add_argument("--steps", type=int, default=None,
                   help="samples in the harness trajectory (default: the controller's reference "
                        "horizon, else 400)")
    e.add_argument("--amplitude", type=float, default=None)
    e.add_argument("--precision", default="double", choices=["double", "single"],
                   help="controller arithmetic (single: FPUs like the Cortex-M4F's)")


def _setup(args):
    from ..model import Model
    if args.method == "exact":
        args.method = "assumed_modes"
    if args.zeta is not None:
        zeta = number(args.zeta, "--zeta", low=0.0)
        if zeta >= 1:
            raise ConfigError("--zeta must be in [0, 1)")
    ov = {}
    if args.sample_time is not None:
        ov["sample_time"] = number(args.sample_time, "--sample-time", low=0.0, strict=True)
    if args.u_max is not None:
        ov["u_max"] = number(args.u_max, "--u-max", low=0.0, strict=True, allow_inf=True)
    try:
        model = Model(args.config, args.method, args.modes, args.backend,
                      assumptions=assumptions(args.assume), progress=_progress)
    except ConfigError:
        if args.method != "assumed_modes" or args.modes is not None:
            raise
        # ``exact`` asks for a state-space truncation: FEM where assumed modes do not apply,
        # the linearised large-motion model where it is the only one
        from ..motion_cli import is_motion
        args.method = "galerkin" if is_motion(args) else "fem"
        _progress(f"assumed modes do not apply to this configuration: using {args.method}")
        model = Model(args.config, args.method, None, args.backend,
                      assumptions=assumptions(args.assume), progress=_progress)
    values = model.resolve_parameters(args.set_name, overrides(args.param))
    if args.zeta is None:
        declared = model.meta.get("modal_damping", {})
        zeta = float(declared.get(args.set_name or model.default_set, 0.01))
    ctrl = load_controller(args.controller, ov)
    plant = make_plant(model, model.params(values), zeta=zeta,
                       input=getattr(args, "input", None) or ctrl.input,
                       regulator=ctrl.regulator)
    return model, values, plant, design(ctrl, plant)


def _plant_like(model, params, d, zeta, input=None):
    """Another plant of the same loop (robust tuning) at ``params``."""
    return make_plant(model, params, zeta, input=input or d.ctrl.input,
                      regulator=d.ctrl.regulator)


def _maneuver_reference(args, d):
    """A regulator's excitation: --maneuver, else the controller's [reference] maneuver;
    horizon: --horizon, else the recorded one, else the maneuver + 30 s."""
    from .tuning import Slew
    from ..maneuver import profile
    rec = d.ctrl.reference or {}
    given = getattr(args, "maneuver", None)
    name = given or rec.get("maneuver")
    if name is None:
        known = ", ".join(d.plant.model.meta.get("maneuvers", {})) or "none"
        raise ConfigError(f"a {d.ctrl.kind} controller regulates against a maneuver: give "
                          f"--maneuver NAME (known: {known})")
    _u, t_end = profile(d.plant.model, name)
    horizon = args.horizon if getattr(args, "horizon", None) is not None else \
        rec.get("horizon") if name == rec.get("maneuver") else None
    horizon = number(horizon if horizon is not None else t_end + 30.0, "--horizon",
                     low=0.0, strict=True)
    if horizon < t_end:
        raise ConfigError(f"--horizon ({horizon:g} s) must cover maneuver {name} ({t_end:g} s)")
    source = "command line" if given or getattr(args, "horizon", None) is not None else \
        "the controller's [reference]"
    return Slew(0.0, t_end, horizon, "maneuver", name), source


def _reference(args, d):
    """The slew: command-line options, else the controller's recorded [reference], else the
    default cycloidal move. Returns (Slew, source)."""
    from .tuning import Slew
    if d.ctrl.regulator:
        return _maneuver_reference(args, d)
    if getattr(args, "maneuver", None) is not None:
        raise ConfigError(f"--maneuver excites a regulator; {d.ctrl.kind} tracks a slew")
    rec = d.ctrl.reference or {}
    given = {k: getattr(args, k, None) for k in ("profile", "amplitude", "move_time", "horizon")}
    amp = given["amplitude"] if given["amplitude"] is not None else rec.get("amplitude", 0.5)
    amp = number(amp, "--amplitude", low=0.0, strict=True)
    profile = given["profile"] or rec.get("profile", "cycloidal")
    move = given["move_time"] if given["move_time"] is not None else rec.get("move_time")
    if move is None:
        # a cycloidal rest-to-rest move of amplitude A in time T needs a rigid-body torque peak
        # J·2πA/T²; keep it at half the limit so that the start of the tuning is feasible
        u_max = d.ctrl.u_max
        move = 0.5
        if math.isfinite(u_max) and profile == "cycloidal":
            move = max(0.5, math.sqrt(2 * math.pi * amp * d.plant.inertia / (0.5 * u_max)))
    move = number(move, "--move-time", low=0.0, strict=True)
    horizon = given["horizon"] if given["horizon"] is not None else rec.get("horizon")
    horizon = number(horizon if horizon is not None else max(1.5, 3.0 * move), "--horizon",
                     low=0.0, strict=True)
    if horizon < move:
        raise ConfigError(f"--horizon ({horizon:g} s) must be >= the move time ({move:g} s)")
    source = "command line" if any(v is not None for v in given.values()) else \
        "the controller's [reference]" if rec else "default"
    return Slew(amp, move, horizon, profile), source


def cmd_closed_loop(args):
    """``flexsym closed-loop``: the controller against the cvodes plant over its reference slew or
    maneuver; poles, margins, ISE, plot."""
    model, values, P, d = _setup(args)
    ref, source = _reference(args, d)
    real = d.realize()
    ex = excitation(P, ref, real.ts)
    _progress(f"closed loop: {len(ex.r) - 1} samples of {real.ts:g} s (cvodes)")
    tr = simulate(P, real, ex.r, saturate=not args.linear, progress=_progress, d=ex.d)
    s = summary(P, real, tr, output=d.outputs[0] if d.ctrl.regulator else None)
    s.update({"controller": real.name, "kind": real.kind, "gains": real.gains,
              "sample_time": real.ts, "u_max": None if math.isinf(real.u_max) else real.u_max,
              "saturated_fraction": float(np.mean(tr.u != tr.v)),
              "reference": ref.as_dict(), "reference_source": source})
    from ..electromechanical import nonlinear
    if nonlinear(model):     # the cvodes plant includes them (tune's ZOH plant does not)
        s["nonlinear_laws"] = [law["doc"] for law in nonlinear(model)]
        _progress("closed loop includes " + "; ".join(s["nonlinear_laws"]) +
                  " (tune designs on the linear plant)")
    if d.ctrl.time_domain == "continuous":
        _A, sp = closed_loop_continuous(P, d)
        s["continuous_poles"] = [[float(v.real), float(v.imag)] for v in sp]
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        plot_slews(Path(args.out) / "slew.png", P, [(real.name, tr)], f"{model.name}: {real.name}",
                   d.outputs if d.ctrl.regulator else None)
    if args.json:
        print(json.dumps(s))
    else:
        print_closed_loop(s)
    return 0


def _robust_plants(args, values, model, zeta, d):
    plants = []
    for item in args.robust:
        name, _, spec = item.partition("=")
        name = name.strip()
        if name not in values:
            raise ConfigError(f"--robust: unknown or inactive parameter {name!r} "
                              f"(active: {', '.join(values)})")
        if not spec:
            raise ConfigError("--robust expects NAME=V1,V2,... or NAME=-50%,+50%")
        for tok in spec.split(","):
            tok = tok.strip()
            m = re.fullmatch(r"([+-]?[0-9.]+(?:[eE][+-]?[0-9]+)?)%", tok)
            try:
                val = values[name] * (1 + float(m.group(1)) / 100) if m else float(tok)
            except ValueError:
                raise ConfigError(f"--robust: not a number: {tok!r}") from None
            val = number(val, f"--robust {name}")
            vals = model.resolve_parameters(args.set_name, {**values, name: val})
            plants.append((f"{name}={val:g}", _plant_like(model, model.params(vals), d, zeta,
                                                                  args.input)))
    return plants


def _requirements(args):
    from .requirements import Requirements
    bw = args.damping_bandwidth
    return Requirements(
        min_margin=number(args.min_margin, "--min-margin", low=0.0, strict=True, high=1.0),
        min_damping=number(args.min_damping, "--min-damping", low=0.0, high=1.0),
        bandwidth=None if bw is None else number(bw, "--damping-bandwidth", low=0.0,
                                                 strict=True),
        min_decay=number(args.min_decay, "--min-decay", low=0.0, strict=True))


def cmd_tune(args):
    """``flexsym tune``: IPOPT on the sampled closed loop under the shippable-loop requirements;
    one-line error and nothing saved when it does not converge."""
    from . import tuning as T
    model, values, P, d = _setup(args)
    ref, _source = _reference(args, d)
    req = _requirements(args)
    max_iter = number(args.max_iter, "--max-iter", low=1, integer=True)
    T.parse_objective(args.objective)
    extra = _robust_plants(args, values, model, P.zeta, d)
    plants = [P] + [p for _, p in extra]
    res = T.tune(d, plants, args.objective, ref, req, max_iter=max_iter, progress=_progress)
    if not res.success:
        bad = sorted({k for c in res.checks for k in c["violations"]})
        raise SolverError(f"tune: IPOPT did not converge to a loop meeting the requirements "
                          f"(status {res.status}" + (f"; violated: {', '.join(bad)}" if bad
                                                     else "") + "); nothing saved")
    real0 = d.realize(res.gains_initial)
    real = res.realization
    first = d.outputs[0] if d.ctrl.regulator else None
    cl = closed_loop(P, real)
    out = {"gains": res.gains, "objective_initial": res.objective_initial,
           "objective_final": res.objective_final, "iterations": res.iterations,
           "closed_loop_poles": poles_json(cl), "gains_initial": res.gains_initial,
           "status": res.status, "success": res.success, "evaluations": res.evaluations,
           "initial_violation": res.violation_initial, "wall_time": res.wall_time,
           "objective": args.objective, "reference": ref.as_dict(),
           "ise_tip": ise(P, simulate_discrete(P, real, res.problem.r, saturate=False,
                                               d=res.problem.excitation.d), first),
           "robust_plants": ["nominal"] + [n for n, _ in extra], "checks": res.checks,
           "margins": res.checks[0], "margins_initial": assess(P, real0, req),
           "requirements": req.describe(P), "bounds": res.bounds, "on_bounds": res.on_bounds,
           "start_met_requirements": res.start_met_requirements,
           "flexible_damping": flexible_damping(P, cl, 2)}
    if args.save:
        write_toml(args.save, d.ctrl, res.gains, ref.as_dict())
        _progress(f"tuned controller written to {args.save}")
    if args.out:
        o = Path(args.out)
        o.mkdir(parents=True, exist_ok=True)
        _progress("before/after slews (cvodes, with saturation)")
        dist = res.problem.excitation.d
        tr0 = simulate(P, real0, res.problem.r, d=dist)
        tr1 = simulate(P, real, res.problem.r, d=dist)
        plot_slews(o / "slew.png", P, [("initial", tr0), ("tuned", tr1)],
                   f"{model.name}: {real.name} tuned on {args.objective}",
                   d.outputs if d.ctrl.regulator else None)
        plot_poles(o / "poles.png", closed_loop(P, real0), cl, real.ts)
        (o / "result.json").write_text(json.dumps(out, indent=1))
    if args.json:
        print(json.dumps(out))
    else:
        print_tune(out)
    return 0


def cmd_export_c(args):
    """``flexsym export-c``: the controller (and plant) as C99 with a replay harness, Makefile and
    CMake."""
    from . import export as E
    model, values, P, d = _setup(args)
    ref, _source = _reference(args, d)      # the same profile closed-loop and tune use
    real = d.realize()
    steps = args.steps if args.steps is not None else \
        (int(round(ref.horizon / real.ts)) if d.ctrl.reference else 400)
    steps = number(steps, "--steps", low=2, integer=True)
    res = E.export(d, args.out, args.prefix, plant=not args.no_plant, steps=steps,
                   amplitude=ref.amplitude, profile=ref.profile, move_time=ref.move_time,
                   precision=args.precision, progress=_progress,
                   maneuver=ref.maneuver if d.ctrl.regulator else None)
    info = {"dir": res["dir"], "prefix": res["prefix"], "files": res["files"]}
    if args.json:
        print(json.dumps(info))
    else:
        print(f"wrote {len(res['files'])} files to {res['dir']} (prefix {res['prefix']}): "
              f"`make` builds lib{res['prefix']}.a, `make check` runs the harness")
    return 0


COMMANDS = {"closed-loop": cmd_closed_loop, "tune": cmd_tune, "export-c": cmd_export_c}
