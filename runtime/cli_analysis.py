"""CLI verbs of the analysis modules: ``pzmap`` (pole–zero map of an exact transfer function),
``static`` (the outputs under the dead loads: a beam's sag under its weight), ``maneuver``
(a configuration's named input profile, open loop or under rate feedback), and
``simulate --maneuver NAME [--controller C]`` (:mod:`.maneuver_run`: the maneuver flown with a
sampled regulator, loop open and closed, modal contributions, residual vibration).

    flexsym pzmap CONFIG [--output tip] [--input NAME] [-k K] [--zeta Z] [--out FILE.png] [--json]
    flexsym static CONFIG [--set NAME] [--param NAME=VALUE] [--method fem|assumed_modes] [--json]
    flexsym maneuver CONFIG NAME [--method system_modes] [--modes N] [--zeta Z]
        [--feedback INPUT] [--rate OUTPUT=K ...] [--design OUTPUT:ZETA:MODE]
        [--residual OUTPUT] [--after S] [--out FILE.png] [--json]

``--design OUTPUT:ZETA:MODE`` adds the one-mode gain K = 2ω(ζ_d − ζ_s)/(b c) on flexible mode
MODE for the rate of OUTPUT (ζ_s = --zeta); ``--rate`` adds fixed gains (u = −Σ K ẏ).
"""
from __future__ import annotations

import json

from .errors import ConfigError


def register(sub, common):
    """Add the pzmap, maneuver, reduced and static verbs, and the maneuver options of
    ``simulate``."""
    pz = sub.add_parser("pzmap", help="pole-zero map of an exact transfer function (s-plane)")
    common(pz)
    pz.add_argument("--output", default="tip", metavar="NAME")
    pz.add_argument("-k", type=int, default=4)
    pz.add_argument("--zeta", type=float, default=0.0, help="modal damping of the poles/zeros")
    pz.add_argument("--out", default=None, help="PNG file")
    mv = sub.add_parser("maneuver", help="response to a named input profile of the configuration")
    common(mv)
    mv.add_argument("name", help="maneuver name ([maneuvers.<name>] of the configuration)")
    mv.add_argument("--zeta", type=float, default=0.0)
    mv.add_argument("--feedback", default=None, metavar="INPUT", help="input of the rate loop")
    mv.add_argument("--rate", action="append", default=[], metavar="OUTPUT=K")
    mv.add_argument("--design", default=None, metavar="OUTPUT:ZETA:MODE")
    mv.add_argument("--residual", default=None, metavar="OUTPUT", help="default: first output")
    mv.add_argument("--after", type=float, default=30.0, help="seconds after the maneuver")
    mv.add_argument("--dt", type=float, default=0.01)
    mv.add_argument("--out", default=None, help="PNG file")
    ro = sub.add_parser("reduced", help="reduced-order transfer functions (pole-zero product, "
                        "Taylor/Pade, modal truncation) against the exact one")
    common(ro)
    ro.add_argument("--output", default="tip", metavar="NAME")
    ro.add_argument("--max-order", type=int, default=6)
    ro.add_argument("--plot-order", type=int, default=4)
    ro.add_argument("--band-modes", type=int, default=3,
                    help="error band [w1/10, sqrt(w_M w_M+1)] covers the first M modes")
    ro.add_argument("--points", type=int, default=600)
    ro.add_argument("--out", default=None, help="folder for the PNG files")
    st = sub.add_parser("static", help="static value of each output under the dead loads "
                        "(the weight, assumption gravity), inputs at zero")
    common(st)
    st.set_defaults(method="fem")
    sim = sub.choices["simulate"]
    sim.add_argument("--maneuver", default=None, metavar="NAME",
                     help="fly the configuration's maneuver NAME (with --controller: loop open "
                          "and closed)")
    sim.add_argument("--controller", default="pma_velocity", metavar="NAME|FILE",
                     help="rate regulator for --maneuver (default pma_velocity)")
    sim.add_argument("--after", type=float, default=30.0,
                     help="seconds simulated after the maneuver (with --maneuver)")


def cmd_pzmap(args):
    """``flexsym pzmap``: poles and zeros of an exact transfer function in the s-plane (PNG, JSON)."""
    from . import pole_zero
    from .cli import _model, _output, _overrides
    model, values, p = _model(args)
    output = _output(model, args.output)
    poles, zeros = pole_zero.pole_zero(model, output, args.input, args.k, p, args.zeta)
    if args.out:
        label = ", ".join(f"{k} = {values[k]:g}" for k in _overrides(args.param))
        pole_zero.plot(args.out, {label or model.default_set: (poles, zeros)},
                       f"{model.name}: {args.input or model.inputs[0]} -> {output}")
    if args.json:
        print(json.dumps({"config": model.name, "output": output,
                          "poles": [[float(v.real), float(v.imag)] for v in poles],
                          "zeros": [[float(v.real), float(v.imag)] for v in zeros]}))
    elif not args.out:
        for what, vals in (("pole", poles), ("zero", zeros)):
            for v in vals[vals.imag >= 0]:
                print(f"{what}  s = {v.real:.6f} {v.imag:+.6f}i")


def cmd_maneuver(args):
    """``flexsym maneuver``: the response to a named maneuver, open loop or under rate feedback
    (exact ZOH), residual vibration."""
    from . import feedback, maneuver
    from .cli import _model, _overrides
    if args.method == "exact":
        args.method = "system_modes"
    model, values, p = _model(args)
    gains = {}
    for name, k in _overrides(args.rate).items():
        gains[model.output_index(name)] = float(k)
    if args.design:
        try:
            out, zeta_d, mode = args.design.split(":")
            zeta_d, mode = float(zeta_d), int(mode)
        except ValueError:
            raise ConfigError("--design expects OUTPUT:ZETA:MODE") from None
        K, _ = feedback.modal_gain(model, args.feedback, out, zeta_d, args.zeta, mode, p)
        gains[model.output_index(out)] = gains.get(model.output_index(out), 0.0) + K
    if gains and args.feedback is None:
        raise ConfigError("--rate/--design need --feedback INPUT")
    A, B, C, _ = model.state_space(p, args.zeta)
    if gains:
        A = feedback.closed_loop(A, B, C, model.input_index(args.feedback), gains)
    output = args.residual or model.outputs[0]
    amp, t, y = maneuver.residual(model, args.name, A, B, C, output, args.after, args.dt)
    if args.out:
        from . import plots
        fig, ax = plots.figure(size=(7, 4))
        ax.plot(t, y)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{output} [{model.output_unit(output)}]")
        ax.set_title(f"{model.name}: maneuver {args.name}")
        plots.save(fig, args.out)
    gains_named = {model.outputs[i]: K for i, K in gains.items()}
    if args.json:
        print(json.dumps({"config": model.name, "maneuver": args.name, "output": output,
                          "residual": amp, "gains": gains_named, "feedback": args.feedback}))
    else:
        print(f"maneuver {args.name}: residual max |{output}| = {amp:.6g} "
              f"{model.output_unit(output)} (gains {gains_named})")


def cmd_simulate(args):
    """``simulate``: the step response, or with ``--maneuver`` a maneuver run; on a
    large-motion model the nonlinear run (:mod:`.motion_cli`)."""
    from . import cli, motion_cli
    if motion_cli.is_motion(args):
        return motion_cli.cmd_simulate(args)
    if args.maneuver is None:
        return cli.cmd_simulate(args)
    from . import maneuver_run
    from .cli import _model
    from .files import prepare_out_file
    out = prepare_out_file(args.out) if args.out else None
    if args.method == "exact":
        args.method = "system_modes"
    if not args.after > 0:
        raise ConfigError("--after must be > 0")
    model, values, p = _model(args)
    if args.zeta is None:   # the configuration's modal damping for the set, else 0
        args.zeta = model.modal_damping(args.set_name)
    r = maneuver_run.run(model, p, args.maneuver, args.controller, args.zeta, args.after,
                         progress=cli._progress)
    res = {"config": model.name, "maneuver": args.maneuver, "output": r.output,
           "unit": model.output_unit(r.output), "t_end": r.t_end, "gains": r.gains,
           "residual_open": r.residual("open"), "residual_closed": r.residual("closed"),
           "method": model.method, "modes": model.n, "zeta": args.zeta}
    if out:
        maneuver_run.plot(out, r, model, f"{model.name}: maneuver {args.maneuver} "
                          f"({model.method}, n = {model.n}, ζ = {args.zeta:g})")
    if args.json:
        print(json.dumps(res))
    else:
        u = res["unit"]
        print(f"maneuver {args.maneuver} (ends at {r.t_end:g} s): residual max |{r.output}| "
              f"{res['residual_open']:.6g} {u} loop open, {res['residual_closed']:.6g} {u} "
              f"closed ({', '.join(f'{k} = {v:.6g}' for k, v in r.gains.items())})")
    return 0


def cmd_reduced(args):
    """Error vs order on the band [ω₁/10, √(ω_M ω_{M+1})] (M = --band-modes: the band holds
    the first M modes), Bode overlay at one order on [ω₁/10, 2 ω_N] (N = --max-order)."""
    import numpy as np
    from . import reduced_order
    from .cli import _model, _output, _solve
    from .files import ensure_dir, prepare_out_dir
    out_dir = prepare_out_dir(args.out) if args.out else None
    args.method = "exact"
    model, values, p = _model(args)
    if model.electrical_states:
        raise ConfigError("reduced-order TFs of the mechanical exact TF: without motors")
    output = _output(model, args.output)
    if not 1 <= args.plot_order <= args.max_order <= 12 or not 1 <= args.band_modes <= 12:
        raise ConfigError("need 1 <= --plot-order <= --max-order <= 12, 1 <= --band-modes <= 12")
    orders = list(range(1, args.max_order + 1))
    w = model.omega(model.exact_roots(max(args.max_order, args.band_modes + 1), p), p)
    M = args.band_modes
    band = (w[0] / 10, float(np.sqrt(w[M - 1] * w[M])))
    omega = np.logspace(np.log10(band[0]), np.log10(band[1]), args.points)
    res = _solve("reduced-order study", values, reduced_order.study, model, output, p, orders,
                 omega, args.input)
    wide = np.logspace(np.log10(band[0]), np.log10(2 * w[args.max_order - 1]), args.points)
    bode = _solve("reduced-order study", values, reduced_order.study, model, output, p,
                  [args.plot_order], wide, args.input)
    label = f"{output}/{args.input or model.inputs[0]}"
    errors = {name: {n: res[name][n][1] for n in orders} for name in reduced_order.FORMS}
    if out_dir is not None:
        from .reduced_order_plots import plot_bode, plot_error
        ensure_dir(out_dir)
        unit = f"{model.output_unit(output)}/{model.input_unit(args.input or model.inputs[0])}"
        plot_bode(out_dir / f"reduced_{output}_bode.png", bode, args.plot_order, label, unit)
        plot_error(out_dir / f"reduced_{output}_error.png", res, orders, label, band)
    if args.json:
        print(json.dumps({"config": model.name, "output": output, "band": list(band),
                          "errors_db": errors}))
    else:
        print(f"{model.name}: {label}, RMS magnitude error [dB] on {band[0]:.4g}-{band[1]:.4g} "
              "rad/s")
        print(f"{'n':>3} " + " ".join(f"{name:>20}" for name in errors))
        for n in orders:
            print(f"{n:>3} " + " ".join(f"{errors[name][n]:>20.4g}" for name in errors))


def cmd_static(args):
    """``flexsym static``: K q = F of the dead loads by a Ritz method (default fem), each
    output's static value (see :mod:`flexsym.runtime.static`); on a large-motion model the
    equilibrium with the joints held (:mod:`.motion_cli`)."""
    from . import motion_cli
    if motion_cli.is_motion(args):
        return motion_cli.cmd_static(args)
    from .cli import _model, _solve
    from .static import static_response
    model, values, p = _model(args)
    y = _solve("static response", values, static_response, model, p)
    units = {o: model.output_unit(o, args.set_name) for o in y}
    if args.json:
        print(json.dumps({"config": model.name, "method": model.method, "n": model.n,
                          "params": values, "static": y, "units": units}))
    else:
        print(f"{model.name}: static response under the dead loads ({model.method}, "
              f"n = {model.n})")
        for o, v in y.items():
            print(f"  {o:<20} {v:>16.9g} {units[o]}")


COMMANDS = {"pzmap": cmd_pzmap, "maneuver": cmd_maneuver, "reduced": cmd_reduced,
            "simulate": cmd_simulate, "static": cmd_static}
