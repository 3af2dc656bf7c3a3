"""The ``flexsym sweep`` verb: eigenvalue sweeps, grids and Monte Carlo, on any engine.

    flexsym sweep CONFIG --vary NAME=START:STOP:N[:log] [--vary ...] [-k K] [--out DIR]
        [--scheduler local|processes|dask[:ADDRESS]] [--jobs J] [--format csv|parquet]
        [--continuation]
    flexsym sweep CONFIG --sample N --dist NAME=KIND:A:B[%][,...] [--seed S] [--lhs] [...]

One ``--vary`` is a 1-D sweep, several a grid (first slowest; modes tracked along the last).
``--out DIR`` writes ``sweep.csv`` (and ``sweep.parquet`` with ``--format parquet``) and
``sweep.png``; a Monte Carlo also writes ``summary.json`` (mean, std, quantiles of every λ and,
for parameter sets with units, every frequency in Hz). Every engine gives the same numbers.
"""
from __future__ import annotations

import argparse
import json

import numpy as np

from . import options
from .errors import ConfigError

MAX_GRID_POINTS = 250_000


def register(sub, common):
    """Add the ``sweep`` verb (grids, Monte Carlo, engines, formats)."""
    sw = sub.add_parser("sweep", help="eigenvalues over parameter ranges (tracked by MAC) "
                        "or a Monte Carlo sample")
    common(sw)
    sw.add_argument("--vary", action="append", default=[], metavar="NAME=START:STOP:N[:log]",
                    help="a swept parameter (log spacing with :log); repeat for a grid")
    sw.add_argument("--sample", type=int, default=None, metavar="N",
                    help="Monte Carlo: N samples of the --dist parameters")
    sw.add_argument("--dist", action="append", default=[],
                    metavar="NAME=normal|uniform|lognormal:A:B[%]",
                    help="distribution of a parameter (comma-separated or repeated)")
    sw.add_argument("--seed", type=int, default=0, help="random seed of --sample")
    sw.add_argument("--lhs", action="store_true", help="Latin hypercube sample (scipy.stats.qmc)")
    sw.add_argument("-k", type=int, default=5)
    sw.add_argument("--jobs", type=int, default=None, help="workers (default: cores)")
    sw.add_argument("--scheduler", default="processes",
                    help="local | processes | dask (a LocalCluster) | dask:ADDRESS")
    sw.add_argument("--format", default="csv", choices=["csv", "parquet"],
                    help="parquet: also DIR/sweep.parquet")
    sw.add_argument("--controller", default=None, metavar="NAME|FILE",
                    help="with --sample: closed-loop damping of the flexible modes under this "
                         "controller (gains designed at the nominal point, then held)")
    sw.add_argument("--zeta", type=float, default=0.01,
                    help="modal damping of the plant with --controller")
    sw.add_argument("--continuation", action="store_true",
                    help="roots continued along the last --vary (certified per point; "
                         "the cold walk where the certificate fails)")
    sw.add_argument("--out", default=None, help="folder for sweep.csv and sweep.png")


def _vary(text):
    name, _, spec = text.partition("=")
    parts = spec.split(":")
    if not name or len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] != "log"):
        raise ConfigError(f"--vary expects NAME=START:STOP:N[:log], got {text!r}")
    from .parameters import parse_number
    start, stop = parse_number(name, parts[0]), parse_number(name, parts[1])
    try:
        n = options.vary_count(parts[2])
    except argparse.ArgumentTypeError as exc:
        raise ConfigError(f"--vary: {exc}") from None
    if not (np.isfinite(start) and np.isfinite(stop)):
        raise ConfigError("--vary: need finite bounds")
    if len(parts) == 4:
        if start <= 0 or stop <= 0:
            raise ConfigError("--vary: log spacing needs positive bounds")
        return name.strip(), np.logspace(np.log10(start), np.log10(stop), n)
    return name.strip(), np.linspace(start, stop, n)


def _check_args(args):
    from .montecarlo import check_samples, parse_dists
    from .sweep_engine import parse_scheduler
    if (args.method != "exact" or args.modes is not None) and args.controller is None:
        raise ConfigError("sweep tracks the exact roots only: --method and --modes do not apply")
    if args.controller is not None and args.sample is None:
        raise ConfigError("--controller goes with --sample N")
    parse_scheduler(args.scheduler)
    if bool(args.vary) == (args.sample is not None):
        raise ConfigError("sweep needs --vary NAME=START:STOP:N[:log] or --sample N (not both)")
    if args.sample is None:
        if args.dist or args.lhs:
            raise ConfigError("--dist and --lhs go with --sample N")
    elif args.continuation:
        raise ConfigError("--continuation follows the last --vary; a sample has no lines")
    if args.sample is None:
        axes = dict(_vary(v) for v in args.vary)
        if len(axes) != len(args.vary):
            raise ConfigError("--vary: a parameter is given twice")
        if np.prod([len(v) for v in axes.values()]) > MAX_GRID_POINTS:
            raise ConfigError(f"--vary: the grid has more than {MAX_GRID_POINTS} points")
        return axes, None
    check_samples(args.sample)
    return None, parse_dists(args.dist)


def _known(model, names):
    known = set(model.parameter_names) | {g["name"] for g in model.meta["groups"]}
    for name in names:
        if name not in known:
            raise ConfigError(f"unknown parameter {name!r} for {model.name}")


def cmd_sweep(args):
    """``flexsym sweep``: roots over a grid or a sample on an engine, MAC-tracked, CSV/Parquet and
    plots."""
    from .cli_args import _assumptions, _overrides, _progress, _solve
    from .files import ensure_dir, prepare_out_dir
    from .model import Model
    axes, dists = _check_args(args)
    out = prepare_out_dir(args.out) if args.out else None
    model = Model(args.config, "exact", None, "compiled", _assumptions(args.assume) or None,
                  progress=_progress)
    base = _overrides(args.param)
    _known(model, axes or [d.name for d in dists])
    if dists is not None:
        from .sweep_mc import run_montecarlo
        return run_montecarlo(args, model, base, dists, out)
    for name, values in axes.items():          # validate both ends before any work
        for v in (values[0], values[-1]):
            model.resolve_parameters(args.set_name, {**base, name: v})
    from .sweep import grid
    res = _solve("sweep", base, grid, model.folder, axes, base, k=args.k, hold=False,
                 jobs=args.jobs, set_name=args.set_name, scheduler=args.scheduler,
                 continuation=args.continuation)
    if out is not None:
        from .sweep_io import write_csv, write_parquet
        from .sweep_plot import sweep_png
        ensure_dir(out)
        write_csv(res, out / "sweep.csv")
        written = [out / "sweep.csv"]
        if args.format == "parquet":
            written.append(write_parquet(res, out / "sweep.parquet",
                                         {"config": model.name, "k": args.k}))
        sweep_png(out / "sweep.png", res, [v.endswith(":log") for v in args.vary],
                  model.parameter_units(args.set_name))
        print(f"wrote {', '.join(str(p) for p in written + [out / 'sweep.png'])}")
    _report_status(res.status)
    if args.json:
        print(json.dumps({"parameters": list(res.names), "points": res.points.tolist(),
                          "values": res.points[:, -1].tolist() if len(axes) == 1 else None,
                          "parameter": res.names[0] if len(axes) == 1 else None,
                          "lambda": _nan_none(res.sorted), "tracked": _nan_none(res.tracked),
                          "mac": _nan_none(res.mac), "status": res.status.tolist()}))
    elif not args.out:
        for v, row, st in zip(res.points, res.sorted, res.status):
            print(" ".join(f"{x:>12.5g}" for x in v) + " " + " ".join(f"{x:>10.6f}" for x in row)
                  + ("" if st == "converged" else f"  {st}"))
    return 0


def _nan_none(a):
    return [[None if not np.isfinite(x) else float(x) for x in row] for row in a]


def _report_status(status):
    """One line on stderr when some points did not converge (they are in the files too)."""
    import sys
    bad = {s: int(np.sum(status == s)) for s in ("fewer_roots", "failed")}
    if any(bad.values()):
        print(f"flexsym: {len(status) - sum(bad.values())} of {len(status)} points converged "
              f"({', '.join(f'{n} {s}' for s, n in bad.items() if n)})", file=sys.stderr)


COMMANDS = {"sweep": cmd_sweep}
