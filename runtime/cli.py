"""The ``flexsym`` command line.

    flexsym generate [CONFIG ...] [--check] [--out DIR]
    flexsym eig CONFIG [--set NAME] [--param NAME=VALUE ...] [--method M] [--modes N] [-k K] [--json]
    flexsym zeros CONFIG --output hub|tip [...] [--json]
    flexsym modes CONFIG [...] [--json]
    flexsym pzmap CONFIG [--output tip] [--input NAME] [-k K] [--zeta Z] [--out FILE.png] [--json]
    flexsym maneuver CONFIG NAME [--feedback INPUT --rate OUTPUT=K ...] [--design OUTPUT:ZETA:MODE]
    flexsym bode CONFIG [--output tip] [--wmin 1 --wmax 1e4] [--out FILE.png] [--json]
    flexsym simulate CONFIG [--torque 1 | --input sine:0.5V@8.5Hz] [--tfinal 0.05] [--json]
    flexsym sweep CONFIG --vary NAME=A:B:N[:log] ... | --sample N --dist ...  (sweep_cli.py)
    flexsym report CONFIG [--out DIR]

Bad input exits with status 2 and one line on stderr.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import warnings

import numpy as np

from . import cli_args, options
from .cli_args import (_model, _one_line, _output, _overrides, _point,
                       _progress, _solve)
from .errors import BuildError, ConfigError, SolverError, UnusedParameterWarning
from .files import prepare_out_dir, prepare_out_file



class UsageError(Exception):
    """A command-line misuse: one-line error, exit status 2."""
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _common(sp):
    sp.add_argument("config", help="built-in configuration name or path to a TOML file")
    sp.add_argument("--set", dest="set_name", default=None, help="named parameter set")
    sp.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="override a parameter (repeatable)")
    sp.add_argument("--assume", action="append", default=[], metavar="FLAG=true|false",
                    help="override an assumption (repeatable)")
    sp.add_argument("--strict", action="store_true",
                    help="a --param the active assumptions do not use is an error (exit 2) "
                         "instead of a warning")
    sp.add_argument("--method", default="exact",
                    choices=["exact", "assumed_modes", "system_modes", "fem", "lumped",
                             "galerkin"])
    sp.add_argument("--modes", type=int, default=None,
                    help="number of assumed/system modes, or of elements for fem")
    sp.add_argument("--backend", default="compiled", choices=["compiled", "casadi"])
    sp.add_argument("--json", action="store_true", help="machine-readable output")
    sp.add_argument("--input", default=None, metavar="NAME",
                    help="input column (default: the configuration's first input)")


def build_parser():
    """The ``flexsym`` argument parser: every verb (the extension modules' too), range checks, help
    and examples."""
    parser = _Parser(prog="flexsym", description="flexible beams on moving rigid bodies")
    parser.add_argument("--version", action="version", version=cli_args.version())
    sub = parser.add_subparsers(dest="verb", required=True, parser_class=_Parser)
    g = sub.add_parser("generate", help="regenerate generated/ (or --check for drift)")
    g.add_argument("configs", nargs="*")
    g.add_argument("--check", action="store_true")
    g.add_argument("--out", default=None, help="write into DIR instead of generated/ (only "
                   "its own files; the rest of DIR stays)")
    g.add_argument("--force", action="store_true", help="with --out: replace DIR as a whole")
    e = sub.add_parser("eig", help="natural frequencies")
    _common(e)
    e.add_argument("-k", type=int, default=4)
    e.add_argument("--verify", action="store_true",
                   help="cross-check the exact root count against an FEM of the same energies")
    z = sub.add_parser("zeros", help="transmission zeros")
    _common(z)
    z.add_argument("--output", default="tip", metavar="NAME",
                   help="an output name, or hub / tip (the hub-angle / tip-position output)")
    z.add_argument("-k", type=int, default=4)
    m = sub.add_parser("modes", help="system mode shapes (rigid mode first)")
    _common(m)
    m.add_argument("-k", type=int, default=4)
    b = sub.add_parser("bode", help="frequency response")
    _common(b)
    b.add_argument("--output", default="tip", metavar="NAME",
                   help="an output name, or hub / tip (the hub-angle / tip-position output)")
    b.add_argument("--wmin", type=float, default=1.0)
    b.add_argument("--wmax", type=float, default=1e4)
    b.add_argument("--points", type=int, default=400)
    b.add_argument("--zeta", type=float, default=None,
                   help="modal damping (default: the configuration's for the set, else 0)")
    b.add_argument("--out", default=None, help="PNG file")
    s = sub.add_parser("simulate", help="step-torque or waveform response (cvodes)")
    _common(s)
    s.add_argument("--torque", type=float, default=1.0)
    s.add_argument("--tfinal", type=float, default=0.05)
    s.add_argument("--points", type=int, default=201)
    s.add_argument("--zeta", type=float, default=None,
                   help="modal damping (default: the configuration's for the set, else 0)")
    s.add_argument("--out", default=None, help="PNG file")
    from .cli_simulate import add_options
    add_options(s)
    r = sub.add_parser("report", help="write the report folder (markdown + PNG)")
    r.add_argument("config")
    r.add_argument("--out", default=None)
    r.add_argument("--force", action="store_true", help="replace the --out folder as a whole")
    r.add_argument("--html", action="store_true",
                   help="also write report.html beside report.md (tables as <table>, the "
                        "PNG figures by relative path)")
    for extension in _extensions():
        extension.register(sub, _common)
    for verb, verb_parser in sub.choices.items():   # one set of range checks for every verb
        options.add_numeric_types(verb, verb_parser)
    from .cli_help import teach
    return teach(parser)


def _extensions():
    """CLI verbs that live in their own modules (controllers: tune, export-c, ...)."""
    import importlib
    import importlib.util
    names = ["control.cli", "cli_analysis", "cli_rig", "cli_docs", "sweep_cli"]
    return [importlib.import_module(f"{__package__}.{n}") for n in names
            if importlib.util.find_spec(f"{__package__}.{n}") is not None]


def cmd_eig(args):
    """``flexsym eig``: the first k roots λ and natural frequencies ω [rad/s] (Hz) by the chosen
    method; ``--verify`` cross-checks the exact root count against an FEM. On a large-motion
    model: the linearised model's frequencies (:mod:`.motion_cli`)."""
    from . import motion_cli
    if motion_cli.is_motion(args):
        return motion_cli.cmd_eig(args)
    model, values, p = _model(args)
    if model.meta["lambda_power"] is None:          # rigid bodies and springs only
        omega = _solve("natural frequencies", values, model.natural_frequencies, args.k, p)
        lam = np.full(len(omega), np.nan)
    else:
        lam = _solve("eigenvalues", values, model.eigenvalues, args.k, p)
        omega = model.omega(lam, p)
    scale, key, label, note = cli_args.frequency_scale(model, args.set_name, p)
    result = {"config": model.name, "method": args.method, "params": values,
              "lambda": [None if np.isnan(v) else v for v in lam.tolist()]}
    if note:                                  # a dimensionless set: ω̄, no Hz
        result.update({key: (omega / scale).tolist(), "frequency": note})
    else:
        result.update({"omega": omega.tolist(), "hz": (omega / 2 / np.pi).tolist()})
    if args.verify:
        if args.method not in ("exact", "system_modes"):
            raise ConfigError("--verify applies to the exact roots (method exact or system_modes)")
        problems = model.verify_root_count(lam, p)
        result["verified"] = not problems
        for pr in problems:
            print(f"flexsym: root count check failed: {pr}", file=sys.stderr)
    if args.json:
        print(json.dumps(result))
    else:
        if args.verify:
            print("root count verified against FEM" if result["verified"] else "ROOT COUNT MISMATCH")
        print(f"{model.name} ({args.method}{'' if args.method == 'exact' else ', n = %d' % model.n})")
        if note:
            print(f"({note})")
            print(f"{'mode':>4} {'lambda':>14} {label:>16}")
            for i, (l, w) in enumerate(zip(lam, omega / scale), 1):
                print(f"{i:>4} {l:>14.8f} {w:>16.8g}")
        else:
            print(f"{'mode':>4} {'lambda':>14} {'omega [rad/s]':>16} {'f [Hz]':>14}")
            for i, (l, w) in enumerate(zip(lam, omega), 1):
                print(f"{i:>4} {l:>14.8f} {w:>16.6f} {w / 2 / np.pi:>14.6f}")
    return 0 if result.get("verified", True) else 1


def cmd_zeros(args):
    """``flexsym zeros``: transmission zeros of an output/input pair as complex λ (first quadrant)."""
    model, values, p = _model(args)
    z = _solve("zeros", values, model.zeros, _output(model, args.output), args.k, p,
               input=args.input)
    if args.json:
        print(json.dumps({"config": model.name, "output": args.output,
                          "zeros": [[float(v.real), float(v.imag)] for v in z]}))
    else:
        for i, v in enumerate(z, 1):
            print(f"{i:>3}  lambda = {v.real:.8f} {v.imag:+.8f}i   |lambda| = {abs(v):.6f}")


def cmd_modes(args):
    """``flexsym modes``: unit-modal-mass system modes (rigid mode first) with their outputs and
    inputs (on a large-motion model: its linearised frequencies, as ``eig``)."""
    from . import motion_cli
    if motion_cli.is_motion(args):
        return motion_cli.cmd_eig(args)
    args.method = "system_modes"
    model, values, p = _model(args)
    modes = _solve("mode shapes", values, model.mode_shapes, args.k, p)
    scale, key, label, note = cli_args.frequency_scale(model, args.set_name, p)
    rows = [{"lambda": md.lam, key: md.omega / scale, "phi0": md.phi0, "dphi0": md.dphi0,
             "phiL": md.phiL} for md in modes]
    if args.json:
        print(json.dumps({"config": model.name, "modes": rows,
                          **({"frequency": note} if note else {})}))
    else:
        if note:
            print(f"({note})")
        print(f"{'mode':>4} {'lambda':>12} {label:>14} {'phi(0)':>12} {'phi_x(0)':>12} "
              f"{'phi(L)':>12}")
        for i, r in enumerate(rows):
            print(f"{i:>4} {r['lambda']:>12.6f} {r[key]:>14.6g} {r['phi0']:>12.6g} "
                  f"{r['dphi0']:>12.6g} {r['phiL']:>12.6g}")


def cmd_bode(args):
    """``flexsym bode``: frequency response of an output to an input on a log grid [rad/s] (PNG:
    magnitude and phase)."""
    out = prepare_out_file(args.out) if args.out else None
    model, values, p = _model(args)
    w = np.logspace(np.log10(args.wmin), np.log10(args.wmax), args.points)
    zeta = model.modal_damping(args.set_name) if args.zeta is None else args.zeta
    H = _solve("frequency response", values, model.frequency_response, w,
               _output(model, args.output), p, zeta=zeta, input=args.input)
    if not np.all(np.isfinite(H)):
        raise SolverError(f"frequency response is not finite at {_point(values)}")
    if args.out:
        from . import plots
        o, i = _output(model, args.output), args.input or model.inputs[0]
        plots.bode(out, w, {model.method: H}, f"{model.name}: {o}/{i} ({model.method}, "
                   f"ζ = {zeta:g})", f"{model.output_unit(o, args.set_name)}/"
                   f"({model.input_unit(i, args.set_name)})",
                   f"{o}/{i}")
    if args.json:
        print(json.dumps({"omega": w.tolist(), "re": H.real.tolist(), "im": H.imag.tolist()}))
    elif not args.out:
        with np.errstate(divide="ignore"):
            for wi, hi in zip(w[::max(1, len(w) // 20)], H[::max(1, len(w) // 20)]):
                print(f"{wi:>12.4f} {20 * np.log10(abs(hi)):>10.3f} dB")


def cmd_simulate(args):
    """``flexsym simulate``: the time response (see :mod:`flexsym.runtime.cli_simulate`)."""
    from .cli_simulate import cmd_simulate as simulate
    return simulate(args)


def cmd_generate(args):
    """``flexsym generate``: regenerate generated/ from derive/configs (``--check``: drift only)."""
    from ..derive.config import CONFIG_DIR, load_config
    from ..templates import codegen
    if args.check:
        if args.out or args.force:
            raise ConfigError("--check compares generated/; it takes no --out or --force")
        problems = codegen.check(args.configs or None, progress=_progress)
        if problems:
            for pr in problems:
                print(f"stale: {pr}", file=sys.stderr)
            print("generated/ is stale: run `flexsym generate` (and commit)", file=sys.stderr)
            return 1
        print("generated/ is up to date")
        return 0
    names = args.configs or sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))
    if args.force and not args.out:
        raise ConfigError("--force applies to --out only (generated/ is always replaced)")
    if args.out and len(names) != 1:
        raise ConfigError("--out takes exactly one configuration")
    out = prepare_out_dir(args.out, force=args.force) if args.out else None
    configs = [load_config(name) for name in names]        # validate all before any work
    for cfg in configs:
        target = codegen.generate_into(cfg, out, progress=_progress, force=args.force)
        print(f"{cfg.name}: wrote {target}")
    return 0


def cmd_report(args):
    """``flexsym report``: the configuration's report family as Markdown + PNG in one folder."""
    from .report import write_report
    from .files import ensure_dir, move_into
    from . import loader
    from .model import locate
    name = loader.read_metadata(locate(args.config))["config"]   # any method: no model needed
    if args.out is None:                     # the default report/<name>: report/ may be new
        ensure_dir(prepare_out_dir("report"))
    out = prepare_out_dir(args.out or f"report/{name}", force=args.force)
    # the report is written into a fresh folder beside the target, then moved in file by file
    # (each atomically) or, with --force, swapped in as a whole
    stage = tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.resolve().parent)
    failed = None
    try:
        try:
            write_report(name, stage, progress=_progress)
        except RuntimeError as exc:      # sections failed; the report was still written
            failed = exc
        if args.html:
            from .report.html import write_html
            write_html(os.path.join(stage, "report.md"))
        move_into(stage, out, force=args.force)
    finally:
        import shutil
        shutil.rmtree(stage, ignore_errors=True)
    if failed is not None:
        print(f"flexsym: {failed}", file=sys.stderr)
        return 1
    print(f"report written to {out / 'report.md'}")


COMMANDS = {"eig": cmd_eig, "zeros": cmd_zeros, "modes": cmd_modes, "bode": cmd_bode,
            "simulate": cmd_simulate, "generate": cmd_generate, "report": cmd_report}


def _one_line_warnings(show):
    """``warnings.showwarning`` that prints an :class:`UnusedParameterWarning` as one line on
    stderr and hands any other warning to ``show``."""
    def _show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, UnusedParameterWarning):
            print(f"flexsym: warning: {message}", file=sys.stderr, flush=True)
        else:
            show(message, category, filename, lineno, file, line)
    return _show


def main(argv=None) -> int:
    """Run the CLI on ``argv``; returns the exit status (0 ok, 1 failed check or solver, 2 bad
    input)."""
    with warnings.catch_warnings():
        warnings.simplefilter("default", UnusedParameterWarning)
        warnings.showwarning = _one_line_warnings(warnings.showwarning)
        return _main(argv)


def _main(argv):
    try:
        args = build_parser().parse_args(argv)
        options.check_args(args)
        commands = dict(COMMANDS)
        for extension in _extensions():
            commands.update(extension.COMMANDS)
        return commands[args.verb](args) or 0
    except (UsageError, ConfigError, BuildError) as exc:
        print(f"flexsym: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:           # `flexsym ... | head`: the reader left; not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except SystemExit:
        raise
    except Exception as exc:      # never a traceback (FLEXSYM_DEBUG=1 shows it)
        if os.environ.get("FLEXSYM_DEBUG"):
            raise
        print(f"flexsym: error: internal error {type(exc).__name__}: {_one_line(exc)[:300]}",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
