"""CLI verbs of the laboratory-rig analyses: ``openloop`` (waveform runs of several models,
with and without friction, and the friction convergence study).

    flexsym openloop CONFIG --set apparatus --assume motors=true --assume friction=true \
        --input sine:0.5V@8.5Hz [--compare system_modes:4 --compare fem:12] [--tfinal 2] \
        [--zeta Z] [--output theta] [--convergence] [--out DIR] [--json]

Each ``--compare METHOD[:N]`` model is run with its nonlinear laws (Coulomb friction, when
the configuration has them: regularised, v_ε = --friction-eps) and without; ``--convergence``
repeats the first model's run for v_ε = 1e-1 … 1e-5 rad/s (friction_convergence.png).
"""
from __future__ import annotations

import json

import numpy as np

from .errors import ConfigError


def register(sub, common):
    """Add the ``openloop`` verb."""
    from .options import real
    ol = sub.add_parser("openloop", help="waveform runs of several models, with and without "
                        "friction (PNG), and the friction convergence study")
    common(ol)
    ol.add_argument("--compare", action="append", default=[], metavar="METHOD[:N]",
                    help="a model to run (default: system_modes:3, the 10-state model of App. F, and fem:12)")
    ol.add_argument("--output", default=None, metavar="NAME", help="default: the first output")
    ol.add_argument("--tfinal", type=float, default=2.0)
    ol.add_argument("--points", type=int, default=2001)
    ol.add_argument("--zeta", type=float, default=None,
                    help="modal damping (default: the configuration's for the set, else 0)")
    ol.add_argument("--friction-eps", type=real("--friction-eps", 0.0, 10.0, low_open=True),
                    default=None, metavar="V_EPS")
    ol.add_argument("--convergence", action="store_true")
    ol.add_argument("--out", default=None, help="folder for the PNG files")


def _models(args, base):
    specs = args.compare or ["system_modes:3", "fem:12"]     # App. F: rigid + 3 modes, 10 states
    out = {}
    for spec in specs:
        method, _, n = spec.partition(":")
        try:
            n = int(n) if n else None
        except ValueError:
            raise ConfigError(f"--compare expects METHOD[:N], got {spec!r}") from None
        m = base.sibling(method, n)
        out[f"{method} (n = {m.n})"] = m
    return out


def cmd_openloop(args):
    """``flexsym openloop``: waveform runs of several models with and without friction, and the
    friction convergence study."""
    from .cli_args import _model, _solve
    from .files import prepare_out_dir
    from .openloop import compare, drive
    out = prepare_out_dir(args.out) if args.out else None
    if not args.input:
        raise ConfigError("openloop needs --input WAVE (e.g. sine:0.5V@8.5Hz)")
    spec, args.input = args.input, None
    args.method = "system_modes"
    base, values, p = _model(args)
    w, cols = drive(base, spec, args.set_name)
    models = _models(args, base)
    output = args.output or base.outputs[0]
    base.output_index(output)
    t = np.linspace(0.0, args.tfinal, args.points)
    zeta = base.modal_damping(args.set_name) if args.zeta is None else args.zeta
    runs = _solve("open-loop runs (cvodes)", values, compare, models, w, cols, t, p, zeta,
                  args.friction_eps)
    result = {"config": base.name, "input": w.label, "output": output,
              "runs": {r.label: {"max_abs": float(np.max(np.abs(r.y[:, r.outputs.index(
                  output)]))), "final": float(r.y[-1, r.outputs.index(output)])} for r in runs}}
    unit = base.output_unit(output, args.set_name)
    if out is not None:
        from .files import ensure_dir
        from .openloop_plots import plot_runs
        ensure_dir(out)
        stem = f"openloop_{w.kind}"
        plot_runs(out / f"{stem}.png", runs, output, unit, base.inputs[cols[0]],
                  base.input_unit(base.inputs[cols[0]], args.set_name),
                  f"{base.name}: {w.label} on {', '.join(base.inputs[j] for j in cols)}")
        result["figures"] = [str(out / f"{stem}.png")]
    if args.convergence:
        from .friction_study import convergence
        first = next(iter(models.values()))
        study = _solve("friction convergence", values, convergence, first, w, cols, t, p,
                       zeta, output)
        result["convergence"] = {"eps": study["eps"].tolist(),
                                 "deviation": study["deviation"].tolist(),
                                 "scale": study["scale"]}
        if out is not None:
            from .openloop_plots import plot_convergence
            path = out / f"friction_convergence_{w.kind}.png"
            plot_convergence(path, study, unit, f"{base.name}: {w.label}, Coulomb friction "
                             "regularised, tanh(rate / v_eps)")
            result["figures"].append(str(path))
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{base.name}: {w.label}; {output} [{unit}]")
        for label, r in result["runs"].items():
            print(f"  {label:<40} max |{output}| = {r['max_abs']:.6g}   final {r['final']:.6g}")
        for e, d in zip(*(result.get("convergence", {}).get(k, []) for k in ("eps",
                                                                              "deviation"))):
            print(f"  v_eps = {e:<8g} max deviation from the sharpest run {d:.3g} {unit}")
        for f in result.get("figures", []):
            print(f"wrote {f}")


COMMANDS = {"openloop": cmd_openloop}
