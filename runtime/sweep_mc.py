"""``flexsym sweep --sample N``: exact eigenvalues over a Monte Carlo sample, on any engine.

The samples are drawn here (:mod:`.montecarlo`, seeded), turned into parameter vectors, and
solved in chunks by the same engine as a sweep (:func:`.sweep.solve_points`); a sample whose
parameters are invalid (e.g. a negative modulus drawn from a wide normal) is ``failed``, not
dropped. Statistics are over the converged samples.
"""
from __future__ import annotations

import json

import numpy as np

from .errors import ConfigError


def sample_points(model, dists, X, base, set_name):
    """Parameter vectors (n, parameters) of samples X (n, len(dists)) and a validity mask."""
    P = np.full((len(X), len(model.parameter_names)), np.nan)
    valid = np.ones(len(X), bool)
    names = [d.name for d in dists]
    for i, row in enumerate(X):
        try:
            P[i] = model.params({**base, **dict(zip(names, row))}, set_name)
        except ConfigError:
            valid[i] = False
    return P, valid


def montecarlo(model, dists, n, base=None, k=5, seed=0, lhs=False, set_name=None,
               scheduler="processes", jobs=None, progress=True):
    """SweepResult over n samples (points = the sampled values), status per sample."""
    from .montecarlo import sample
    from .sweep import SweepResult, solve_points
    from .sweep_tasks import FAILED
    X = sample(dists, n, seed, lhs)
    P, valid = sample_points(model, dists, X, dict(base or {}), set_name)
    roots = np.full((n, k), np.nan)
    status = np.full(n, FAILED, dtype=object)
    if valid.any():
        r, s, _ = solve_points(model.folder, P[valid], k, None, False, scheduler, jobs,
                               f"monte carlo ({n} samples)", progress)
        roots[valid], status[valid] = r, s
    return SweepResult(tuple(d.name for d in dists), X, roots, None, None, status), P


def frequencies_hz(model, roots, P):
    """f = ω/2π [Hz] of roots (n, k) at parameter vectors P (n, parameters)."""
    f = np.full(roots.shape, np.nan)
    for i, (lam, p) in enumerate(zip(roots, P)):
        if np.all(np.isfinite(p)):
            f[i] = model.omega(lam, p) / (2 * np.pi)
    return f


def _closed_loop(args, model, res, P):
    """Adds zeta_cl_1..k, stable and the margins to ``res`` (status: the worse of roots and
    loop)."""
    import time

    from .sweep import progress_bar
    from .sweep_engine import engine
    from .sweep_loop import MARGINS, loop_damping
    method = "assumed_modes" if args.method == "exact" else args.method
    valid = np.all(np.isfinite(P), axis=1)
    t0 = time.perf_counter()
    with engine(args.scheduler, args.jobs) as run:
        z, stable, status, gains, marg = loop_damping(
            run, model.folder, method, args.modes, args.controller, args.zeta, args.k, P, valid,
            model.params(dict(_base(args)), args.set_name),
            lambda d, t: progress_bar(d, t, t0, "closed loop"))
    res.extra = {**{f"zeta_cl_{i + 1}": z[:, i] for i in range(args.k)}, "stable": stable,
                 **{name: marg[:, j] for j, name in enumerate(MARGINS)}}
    worse = {"converged": 0, "fewer_roots": 1, "failed": 2}
    res.status = np.array([a if worse[a] >= worse[b] else b for a, b in zip(res.status, status)],
                          dtype=object)
    return gains


def _base(args):
    from .cli_args import _overrides
    return _overrides(args.param)


def run_montecarlo(args, model, base, dists, out):
    """The CLI's Monte Carlo: compute, summarise, write files, print."""
    from . import montecarlo as mc
    from .cli_args import _solve
    from .sweep_cli import _report_status
    res, P = _solve("monte carlo", base, montecarlo, model, dists, args.sample, base, args.k,
                    args.seed, args.lhs, args.set_name, args.scheduler, args.jobs, hold=False)
    k = args.k
    gains = None
    if args.controller is not None:
        gains = _closed_loop(args, model, res, P)
    ok = res.status == "converged"
    stats = {"lambda": mc.summary(res.sorted, ok, [f"lambda_{i + 1}" for i in range(k)])}
    timed = model.unit_of("time", args.set_name) == "s"
    if timed:
        f = frequencies_hz(model, res.sorted, P)
        stats["frequency_hz"] = mc.summary(f, ok, [f"f_{i + 1}" for i in range(k)])
    doc = {"config": model.name, "set": args.set_name or model.default_set, "samples": args.sample,
           "seed": args.seed, "latin_hypercube": args.lhs, "k": k,
           "distributions": [{"name": d.name, "kind": d.kind, "a": d.a, "b": d.b} for d in dists],
           "converged": int(ok.sum()),
           "status": {s: int(np.sum(res.status == s)) for s in ("converged", "fewer_roots", "failed")},
           "statistics": stats}
    if gains is not None:
        z = np.column_stack([res.extra[f"zeta_cl_{i + 1}"] for i in range(k)])
        stats["closed_loop_damping"] = mc.summary(z, ok, [f"zeta_cl_{i + 1}" for i in range(k)])
        from .sweep_loop import MARGINS
        stats["margins"] = mc.summary(np.column_stack([res.extra[m] for m in MARGINS]), ok,
                                      list(MARGINS))
        doc.update({"controller": args.controller, "gains": gains, "plant_zeta": args.zeta,
                    "stable": int(np.sum(res.extra["stable"] & ok))})
    if out is not None:
        from .files import ensure_dir, write_text_atomic
        from .sweep_io import write_csv, write_parquet
        from .sweep_plot import histogram_png
        ensure_dir(out)
        write_csv(res, out / "sweep.csv")
        if args.format == "parquet":
            write_parquet(res, out / "sweep.parquet", {"config": model.name, "seed": args.seed})
        write_text_atomic(out / "summary.json", json.dumps(doc, indent=1) + "\n")
        title = f"{model.name}: {args.sample} samples, " + ", ".join(d.label() for d in dists)
        if timed:
            histogram_png(out / "sweep.png", f, ok, "f", "Hz", title)
        else:
            histogram_png(out / "sweep.png", res.sorted, ok, "λ", "-", title)
        if gains is not None:
            histogram_png(out / "damping.png", z, ok, "ζ_cl,", "-",
                          f"{model.name}: closed-loop damping under {args.controller}")
        print(f"wrote {out / 'sweep.csv'}, {out / 'summary.json'} and {out / 'sweep.png'}"
              + (f" and {out / 'damping.png'}" if gains is not None else ""))
    _report_status(res.status)
    if args.json:
        print(json.dumps(doc))
    elif not args.out:
        for name, s in stats[("frequency_hz" if timed else "lambda")].items():
            if s["n"]:
                print(f"{name:>10}  mean {s['mean']:.6g}  std {s['std']:.3g}  "
                      f"5% {s['q05']:.6g}  50% {s['q50']:.6g}  95% {s['q95']:.6g}")
    return 0
