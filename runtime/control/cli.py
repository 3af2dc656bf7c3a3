"""Controller verbs of the ``flexsym`` command line (discovered by :mod:`flexsym.runtime.cli`).

    flexsym closed-loop CONFIG --controller pd|pid|pd_tip|lqg|FILE.toml [--amplitude 0.5] [--out DIR] [--json]
    flexsym tune CONFIG --controller ... [--objective ise_tip+settling] [--min-damping 0.05]
                 [--robust M_tip=-50%,+50%] [--save tuned.toml] [--out DIR] [--json]
    flexsym export-c CONFIG --controller ... --out DIR [--prefix NAME] [--no-plant] [--steps 400]

All take the common options (--set, --param, --assume, --method, --modes, --json) and
--sample-time, --u-max, --zeta (modal damping of the plant, default 0.01). ``--method exact``
(the default of the common options) means the state-space truncation ``assumed_modes``.
"""
from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np

from ..errors import ConfigError, SolverError
from .closed_loop import closed_loop, closed_loop_continuous, flexible_damping, margins, summary
from .design import design
from .simulation import simulate, slew as reference
from .controllers import PRESETS, Controller, load_controller
from ._args import assumptions, number, overrides
from .plant import make_plant


def _progress(msg):
    print(f"[flexsym] {msg}", file=sys.stderr, flush=True)


def _controller_options(sp, tuning=False):
    sp.add_argument("--controller", required=True, metavar="NAME|FILE",
                    help=f"preset ({', '.join(PRESETS)}) or controller TOML")
    sp.add_argument("--sample-time", type=float, default=None, help="override [s]")
    sp.add_argument("--u-max", type=float, default=None, help="torque limit override")
    sp.add_argument("--zeta", type=float, default=0.01, help="plant modal damping")


def _slew_options(sp, amplitude=0.5, profile="step"):
    sp.add_argument("--amplitude", type=float, default=amplitude, help="slew [rad]")
    sp.add_argument("--profile", default=profile, choices=["step", "cycloidal"])
    sp.add_argument("--move-time", type=float, default=None,
                    help="cycloidal move time [s] (default: the shortest move whose rigid-body "
                         "torque peak is half the torque limit, at least 0.5 s)")
    sp.add_argument("--horizon", type=float, default=None,
                    help="simulated time [s] (default: max(1.5, 3 × move time))")


def register(sub, common):
    c = sub.add_parser("closed-loop", help="closed-loop slew (cvodes plant + discrete controller)")
    common(c)
    _controller_options(c)
    _slew_options(c, profile="step")
    c.add_argument("--linear", action="store_true", help="no saturation")
    c.add_argument("--out", default=None, help="folder for slew.png")
    t = sub.add_parser("tune", help="gradient-based gain tuning (CasADi + IPOPT)")
    common(t)
    _controller_options(t, True)
    _slew_options(t, profile="cycloidal")
    t.add_argument("--objective", default="ise_tip",
                   help="sum of [weight*]term, terms: " + ", ".join(("ise_tip", "effort",
                                                                    "settling", "ise_hub")))
    t.add_argument("--min-damping", type=float, default=0.05,
                   help="minimum damping of the first flexible closed-loop poles (<0: none)")
    t.add_argument("--damping-modes", type=int, default=1)
    t.add_argument("--min-decay", type=float, default=0.0,
                   help="all closed-loop poles: Re s <= -value [1/s] (stability margin)")
    t.add_argument("--robust", action="append", default=[], metavar="NAME=V1,V2|-50%,+50%",
                   help="also optimize over these parameter values (repeatable)")
    t.add_argument("--max-iter", type=int, default=100)
    t.add_argument("--save", default=None, help="write the tuned controller as TOML")
    t.add_argument("--out", default=None, help="folder for before/after plots and result.json")
    e = sub.add_parser("export-c", help="C99 controller (+ plant) with harness, Makefile, CMake")
    common(e)
    _controller_options(e)
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--prefix", default=None, help="symbol prefix (default CONFIG_CONTROLLER)")
    e.add_argument("--no-plant", action="store_true", help="without the HIL plant model")
    e.add_argument("--steps", type=int, default=400, help="samples in the harness trajectory")
    e.add_argument("--amplitude", type=float, default=0.5)
    e.add_argument("--precision", default="double", choices=["double", "single"],
                   help="controller arithmetic (single: FPUs like the Cortex-M4F's)")


def _setup(args):
    from ..model import Model
    if args.method == "exact":
        args.method = "assumed_modes"
    zeta = number(args.zeta, "--zeta", low=0.0)
    if zeta >= 1:
        raise ConfigError("--zeta must be in [0, 1)")
    model = Model(args.config, args.method, args.modes, args.backend,
                  assumptions=assumptions(args.assume), progress=_progress)
    values = model.resolve_parameters(args.set_name, overrides(args.param))
    plant = make_plant(model, model.params(values), zeta=zeta)
    ctrl = load_controller(args.controller, {"sample_time": args.sample_time,
                                             "u_max": args.u_max})
    return model, values, plant, design(ctrl, plant)


def _slew(args, design):
    from .tuning import Slew
    move, horizon = args.move_time, args.horizon
    if move is None:
        # a cycloidal rest-to-rest move of amplitude A in time T needs a rigid-body torque peak
        # J·2πA/T²; keep it at half the limit so that the start of the tuning is feasible
        u_max = design.ctrl.u_max
        move = 0.5
        if math.isfinite(u_max) and args.profile == "cycloidal":
            move = max(0.5, math.sqrt(2 * math.pi * abs(args.amplitude) * design.plant.inertia
                                      / (0.5 * u_max)))
    if horizon is None:
        horizon = max(1.5, 3.0 * move)
    for k, v in (("amplitude", args.amplitude), ("move_time", move), ("horizon", horizon)):
        if not math.isfinite(v) or v <= 0:
            raise ConfigError(f"--{k.replace('_', '-')} must be > 0")
    return Slew(args.amplitude, move, max(horizon, move), args.profile)


def _poles(P, real):
    cl = closed_loop(P, real)
    return cl, [[float(z.real), float(z.imag)] for z in cl.poles]


def _plot(path, P, series, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    for label, tr in series:
        axes[0].plot(tr.t, tr.output(P.tip or P.hub), label=label)
        axes[1].plot(tr.t, tr.output(P.hub), label=label)
        axes[2].step(tr.t, tr.u, where="post", label=label)
    tr = series[0][1]
    axes[0].plot(tr.t, P.y_ref[P.outputs.index(P.tip or P.hub)] * tr.r, "k:", lw=0.8, label="reference")
    axes[1].plot(tr.t, tr.r, "k:", lw=0.8)
    tu, lu = P.model.unit_of("torque"), P.model.unit_of("length")
    for ax, lab in zip(axes, [f"{P.tip or P.hub} [{lu if P.tip else 'rad'}]", f"{P.hub} [rad]",
                              f"torque [{tu}]"]):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def cmd_closed_loop(args):
    model, values, P, d = _setup(args)
    slew = _slew(args, d)
    real = d.realize()
    _t, r = reference(slew.amplitude, slew.move_time, slew.horizon, real.ts, slew.profile)
    _progress(f"closed loop: {len(r) - 1} samples of {real.ts:g} s (cvodes)")
    tr = simulate(P, real, r, saturate=not args.linear, progress=_progress)
    s = summary(P, real, tr)
    s.update({"controller": real.name, "kind": real.kind, "gains": real.gains,
              "sample_time": real.ts, "u_max": None if math.isinf(real.u_max) else real.u_max,
              "saturated_fraction": float(np.mean(tr.u != tr.v))})
    if d.ctrl.time_domain == "continuous":
        _A, sp = closed_loop_continuous(P, d)
        s["continuous_poles"] = [[float(v.real), float(v.imag)] for v in sp]
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        _plot(Path(args.out) / "slew.png", P, [(real.name, tr)], f"{model.name}: {real.name}")
    if args.json:
        print(json.dumps(s))
    else:
        _print_summary(s)
    return 0


def _print_summary(s):
    print(f"controller {s['controller']} ({s['kind']}), Ts = {s['sample_time']:g} s, "
          f"u_max = {s['u_max']}")
    print("gains: " + ", ".join(f"{k} = {v:.6g}" for k, v in s["gains"].items()))
    print(f"stable: {s['stable']} (spectral radius {s['spectral_radius']:.6f}); damping of the "
          f"first flexible modes: {', '.join(f'{z:.4f}' for z in s['flexible_damping'])}")
    m = s["margins"]
    print(f"margins: gain {m['gain_margin_db']} dB, phase {m['phase_margin_deg']} deg, "
          f"stability (min |1+L|) {m['stability_margin']}")
    if "continuous_poles" in s:
        sp = np.array([complex(*v) for v in s["continuous_poles"]])
        print(f"analog loop (before Tustin): max Re(s) = {sp.real.max():.4f} 1/s")
    print(f"tip ISE {s['ise_tip']:.6g} (length²·s), peak torque {s['u_peak']:.6g}, "
          f"saturated {100 * s['saturated_fraction']:.1f} % of samples")


def _robust_plants(args, values, model):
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
            m = re.fullmatch(r"([+-]?[0-9.]+)%", tok)
            try:
                val = values[name] * (1 + float(m.group(1)) / 100) if m else float(tok)
            except ValueError:
                raise ConfigError(f"--robust: not a number: {tok!r}") from None
            vals = model.resolve_parameters(args.set_name, {**values, name: val})
            plants.append((f"{name}={val:g}", make_plant(model, model.params(vals), args.zeta)))
    return plants


def write_toml(path, ctrl: Controller, gains: dict):
    lines = ['# tuned by flexsym tune', f'name = "{ctrl.name}"', f'kind = "{ctrl.kind}"',
             f'time_domain = "{ctrl.time_domain}"', f"sample_time = {ctrl.sample_time!r}"]
    if math.isfinite(ctrl.u_max):
        lines.append(f"u_max = {ctrl.u_max!r}")
    lines.append(f'anti_windup = "{ctrl.anti_windup}"')
    if ctrl.outputs:
        lines.append("outputs = [" + ", ".join(f'"{o}"' for o in ctrl.outputs) + "]")
    lines.append("\n[gains]")
    lines += [f"{k} = {float(v)!r}" for k, v in gains.items()]
    if ctrl.options:
        lines.append("\n[options]")
        lines += [f"{k} = {float(v)!r}" for k, v in ctrl.options.items()]
    Path(path).write_text("\n".join(lines) + "\n")


def cmd_tune(args):
    from . import tuning as T
    model, values, P, d = _setup(args)
    slew = _slew(args, d)
    if args.max_iter < 1:
        raise ConfigError("--max-iter must be >= 1")
    if args.damping_modes < 1:
        raise ConfigError("--damping-modes must be >= 1")
    extra = _robust_plants(args, values, model)
    plants = [P] + [p for _, p in extra]
    md = args.min_damping if args.min_damping is not None and args.min_damping >= 0 else None
    res = T.tune(d, plants, args.objective, slew, md, args.damping_modes, args.min_decay,
                 max_iter=args.max_iter, progress=_progress)
    real0 = d.realize(res.gains_initial)
    real = res.realization
    cl, poles = _poles(P, real)
    out = {"gains": res.gains, "objective_initial": res.objective_initial,
           "objective_final": res.objective_final, "iterations": res.iterations,
           "closed_loop_poles": poles, "gains_initial": res.gains_initial,
           "status": res.status, "success": res.success, "evaluations": res.evaluations,
           "initial_violation": res.violation_initial,
           "wall_time": res.wall_time, "objective": args.objective,
           "robust_plants": ["nominal"] + [n for n, _ in extra], "checks": res.checks,
           "margins": margins(P, real), "margins_initial": margins(P, real0),
           "flexible_damping": flexible_damping(P, cl, max(2, args.damping_modes))}
    if args.save:
        write_toml(args.save, d.ctrl, res.gains)
        _progress(f"tuned controller written to {args.save}")
    if args.out:
        o = Path(args.out)
        o.mkdir(parents=True, exist_ok=True)
        prob = res.problem
        _progress("before/after slews (cvodes, with saturation)")
        tr0 = simulate(P, real0, prob.r)
        tr1 = simulate(P, real, prob.r)
        _plot(o / "slew.png", P, [("initial", tr0), ("tuned", tr1)],
              f"{model.name}: {real.name} tuned on {args.objective}")
        _plot_poles(o / "poles.png", closed_loop(P, real0), cl)
        (o / "result.json").write_text(json.dumps(out, indent=1))
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{res.status} after {res.iterations} IPOPT iterations ({res.wall_time:.2f} s; "
              f"{res.evaluations['n_call_nlp_f']} objective, {res.evaluations['n_call_nlp_grad_f']}"
              f" gradient evaluations)")
        print(f"objective {args.objective}: {res.objective_initial:.6g} -> {res.objective_final:.6g}")
        bad = {k: v for k, v in res.violation_initial.items() if v > 1e-9}
        if bad:
            print("  (the initial gains violate the constraints: " + ", ".join(
                f"{k} by {v:.3g}" for k, v in bad.items()) + "; the objective may rise)")
        for k in res.gains:
            print(f"  {k:>10} {res.gains_initial[k]:>14.6g} -> {res.gains[k]:.6g}")
        for name, ch in zip(out["robust_plants"], res.checks):
            print(f"  {name}: stable {ch['stable']} (rho {ch['spectral_radius']:.6f}), flexible "
                  f"damping {', '.join(f'{z:.4f}' for z in ch['flexible_damping'])}, "
                  f"peak torque {ch['u_peak']:.4g}")
        m = out["margins"]
        print(f"margins: gain {m['gain_margin_db']} dB, phase {m['phase_margin_deg']} deg")
    return 0 if res.success and all(c["stable"] for c in res.checks) else 1


def _plot_poles(path, cl0, cl1):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k", lw=0.6)
    ax.plot(cl0.poles.real, cl0.poles.imag, "x", label="initial")
    ax.plot(cl1.poles.real, cl1.poles.imag, "o", mfc="none", label="tuned")
    ax.set_aspect("equal")
    ax.legend()
    ax.set_title("closed-loop poles (z)")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def cmd_export_c(args):
    from . import export as E
    model, values, P, d = _setup(args)
    res = E.export(d, args.out, args.prefix, plant=not args.no_plant, steps=args.steps,
                   amplitude=args.amplitude, precision=args.precision, progress=_progress)
    info = {"dir": res["dir"], "prefix": res["prefix"], "files": res["files"]}
    if args.json:
        print(json.dumps(info))
    else:
        print(f"wrote {len(res['files'])} files to {res['dir']} (prefix {res['prefix']}): "
              f"`make` builds lib{res['prefix']}.a, `make check` runs the harness")
    return 0


COMMANDS = {"closed-loop": cmd_closed_loop, "tune": cmd_tune, "export-c": cmd_export_c}
