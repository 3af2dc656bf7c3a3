"""Parameter sweeps of the exact eigenvalues, with mode tracking through curve veering.

Along a sweep the roots are found afresh at every point (bracketing never misses or
duplicates one), then *tracked*: the k + 2 lowest modes of neighbouring points are paired by
the modal assurance criterion MAC(a, b) = |φₐᵀφ_b|² / (|φₐ|²|φ_b|²) of their shapes (all fields
sampled on a grid), solved as an assignment problem (scipy's linear_sum_assignment on 1 − MAC).
Where two eigenvalue curves veer, the sorted index and the tracked branch part ways: both are
reported. On a grid of several parameters the modes are tracked along the last one.

The points are cut into chunks and computed by an engine (:mod:`.sweep_engine`: this process,
local processes, or a Dask cluster); tracking runs here, on the gathered chunks, so the result
does not depend on the engine. Progress goes to stderr.
"""
from __future__ import annotations

import itertools
import sys
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from .sweep_engine import engine
from .sweep_tasks import (CONVERGED, SAMPLES, RootsTask, mode_vectors,  # noqa: F401 (API)
                          worker_model)

TRACK_EXTRA = 2             # modes beyond k offered to the assignment (a branch may leave k)
MAX_CHUNK = 256             # points per task


@dataclass
class SweepResult:
    """Roots over a set of parameter points (a 1-D sweep, a grid or a sample).

    ``names`` (d,) parameter names, ``points`` (n, d) their values; ``sorted`` (n, k) the
    eigenvalues λ in ascending order; ``tracked`` and ``mac`` (n, k) the branches that start
    as modes 1..k and their MAC with the predecessor (None when not tracked); ``status`` (n,)
    per point: converged / fewer_roots / failed (:mod:`.sweep_tasks`); ``extra`` further
    columns (closed-loop damping of a Monte Carlo)."""
    names: tuple
    points: np.ndarray
    sorted: np.ndarray
    tracked: np.ndarray | None
    mac: np.ndarray | None
    status: np.ndarray
    extra: dict | None = None   # more per-point columns {name: (n,) array}, before status

    @property
    def name(self) -> str:
        """The first swept parameter's name."""
        return self.names[0]

    @property
    def values(self) -> np.ndarray:
        """The first swept parameter's values."""
        return self.points[:, 0]

    def write_csv(self, path):
        """Write the result as CSV (atomic)."""
        from .sweep_io import write_csv
        write_csv(self, path)


def mac_matrix(A, B):
    """Modal assurance criterion between two sets of mode vectors (columns)."""
    return np.abs(A @ B.T) ** 2 / np.outer(np.sum(A * A, 1), np.sum(B * B, 1))


def progress_bar(done, total, t0, label, stream=None):
    """A one-line progress bar on stderr for long sweeps."""
    if done not in (1, total) and done % max(1, total // 20):
        return                     # about 20 updates per sweep
    stream = stream or sys.stderr  # the stream of the moment (it may have been replaced)
    width = 30
    filled = int(width * done / total)
    rate = done / max(time.perf_counter() - t0, 1e-9)
    eta = (total - done) / rate if rate > 0 else float("inf")
    stream.write(f"\r{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} "
                 f"({eta:5.1f} s left)")
    if done == total:
        stream.write("\n")
    stream.flush()


def chunks(P, workers: int, line: int = 1):
    """Rows of P in about 4 chunks per worker, at most MAX_CHUNK points each (but whole runs
    of ``line`` rows)."""
    size = int(min(MAX_CHUNK, max(1, -(-len(P) // (4 * max(1, workers))))))
    size = max(line, size // line * line)
    return [P[i:i + size] for i in range(0, len(P), size)]


def solve_points(config, P, k, assumptions=None, shapes=False, scheduler="processes",
                 jobs=None, label="sweep", progress=True, line=0):
    """Roots (n, k + extra), status (n,) and mode shapes (or None) of every row of P;
    ``line`` > 0: roots by continuation along consecutive runs of ``line`` rows."""
    extra = TRACK_EXTRA if shapes else 0
    task = RootsTask(str(config), assumptions, k, extra, shapes, line)
    jobs = jobs or (1 if len(P) == 1 else None)
    parts = chunks(P, jobs or 2, max(1, line))
    t0 = time.perf_counter()
    bar = (lambda d, t: progress_bar(d, t, t0, label)) if progress else None
    with engine(scheduler, jobs) as run:
        results = run(task, parts, progress=bar)
    roots = np.concatenate([r.roots for r in results])
    status = np.concatenate([r.status for r in results])
    vectors = np.concatenate([r.vectors for r in results]) if shapes else None
    return roots, status, vectors


def sweep(config, name, values, base: dict, k=5, jobs=None, assumptions=None, progress=True,
          set_name=None, scheduler="processes"):
    """Eigenvalues λ₁..λ_k as ``name`` runs over ``values`` (other parameters from ``base``)."""
    return grid(config, {name: values}, base, k, jobs, assumptions, progress, set_name, scheduler)


def grid(config, axes: dict, base: dict, k=5, jobs=None, assumptions=None, progress=True,
         set_name=None, scheduler="processes", continuation=False):
    """λ₁..λ_k on the grid of ``axes`` {name: values} (first name slowest), tracked along the
    last axis; other parameters from ``base``. ``continuation``: roots continued along the
    last axis (certified per point, :mod:`.continuation`) instead of bracketed afresh."""
    model = worker_model(config, assumptions)
    names = tuple(axes)
    points = np.array(list(itertools.product(*(np.asarray(v, float) for v in axes.values()))))
    P = np.array([model.params({**base, **dict(zip(names, row))}, set_name) for row in points])
    line = len(axes[names[-1]])
    roots, status, vectors = solve_points(model.folder, P, k, None, True, scheduler, jobs,
                                          f"sweep {', '.join(names)}", progress,
                                          line if continuation else 0)
    tracked, mac = np.zeros((len(P), k)), np.zeros((len(P), k))
    for s in range(0, len(P), line):
        tracked[s:s + line], mac[s:s + line] = track(roots[s:s + line], vectors[s:s + line],
                                                     status[s:s + line], k)
    return SweepResult(names, points, roots[:, :k], tracked, mac, status)


def track(roots, vectors, status, k):
    """Pair modes of neighbouring points by MAC; branches start as the k lowest modes.

    ``roots`` (n, m ≥ k), ``vectors`` (n, m, samples); points whose status is not converged
    get NaN branches, and the next converged point is paired with the last converged one.
    Returns tracked λ and MAC, each (n, k)."""
    n = len(roots)
    tracked, macs = np.full((n, k), np.nan), np.full((n, k), np.nan)
    prev = None
    for i in range(n):
        if status[i] != CONVERGED:
            continue
        if prev is None:
            idx, mac_i = np.arange(k), np.ones(k)
        else:
            with np.errstate(invalid="ignore"):
                mac = mac_matrix(prev, vectors[i])
            row, col = linear_sum_assignment(1.0 - np.nan_to_num(mac, nan=-9.0))
            idx = col[np.argsort(row)]
            mac_i = mac[np.arange(k), idx]
        tracked[i], macs[i] = roots[i, idx], mac_i
        prev = vectors[i, idx]
    return tracked, macs


def grid_sweep(model, name_a, values_a, name_b, values_b, base: dict, k=5,
               continuation=False):
    """λ₁..λ_k on a 2-D grid (compiled root finder, no tracking): array (len_a, len_b, k).

    ``continuation``: along each line of b, the roots of a point seed the next, with a
    root-count certificate per point (:mod:`.continuation`); same roots to ~1e-13."""
    P = grid_points(model, name_a, values_a, name_b, values_b, base)
    if continuation:
        from .continuation import continue_grid
        roots, status = continue_grid(model, P, k, len(values_b))
        if np.any(status < 0):
            from .errors import SolverError
            raise SolverError(f"fewer than {k} roots below lambda_max at "
                              f"{int(np.sum(status < 0))} grid points")
    else:
        roots = model.eigenvalues_batch(P, k)
    return roots.reshape(len(values_a), len(values_b), k)


def grid_points(model, name_a, values_a, name_b, values_b, base: dict):
    """Parameter vectors (len_a · len_b, parameters) of a 2-D grid, b fastest."""
    def p_of(va, vb):
        return model.params({**base, name_a: va, name_b: vb})

    # Separable case (each physical parameter depends on one of the two): O(na + nb) calls.
    pa = np.array([p_of(va, values_b[0]) for va in values_a])
    pb = np.array([p_of(values_a[0], vb) for vb in values_b])
    by_a = np.any(pa != pa[0], axis=0)
    by_b = np.any(pb != pb[0], axis=0)
    if not np.any(by_a & by_b):
        P = np.broadcast_to(pa[:, None, :], (len(values_a), len(values_b), pa.shape[1])).copy()
        P[:, :, by_b] = pb[None, :, by_b]
        return P.reshape(-1, pa.shape[1])
    return np.array([p_of(va, vb) for va in values_a for vb in values_b])
