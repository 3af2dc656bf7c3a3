"""What a sweep worker computes for one chunk of parameter points (no SymPy, no derive/).

A task carries the folder of generated artifacts, not a model: each worker process loads the
compiled model from there once (:func:`worker_model`) and keeps it for the following chunks.

    task = RootsTask(folder, None, k=5, extra=2, shapes=True)
    out = task(P)           # P: (points, parameters) → ChunkResult

Per-point status (never a silent NaN): ``converged`` (k roots), ``fewer_roots`` (fewer than k
below lambda_max; the missing ones are NaN), ``failed`` (D could not be evaluated, or a root or
its mode shape is not finite).
"""
from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

CONVERGED, FEWER, FAILED = "converged", "fewer_roots", "failed"
STATUSES = (CONVERGED, FEWER, FAILED)
SAMPLES = np.linspace(0.0, 1.0, 25)    # ξ at which every field's shape is sampled (for MAC)

_MODELS = {}
_LOCK = threading.Lock()     # one chunk at a time per process: a Dask worker with several
                             # threads shares one model (run workers with --nthreads 1)


def worker_model(config, assumptions=None):
    """The exact model of ``config`` (a folder of generated artifacts), loaded once per process."""
    key = (str(config), tuple(sorted((assumptions or {}).items())))
    if key not in _MODELS:
        from pathlib import Path

        from .model import Model
        if (Path(str(config)) / "metadata.json").is_file():   # a folder of artifacts
            config = Path(str(config))
        _MODELS[key] = Model(config, "exact", assumptions=assumptions)
    return _MODELS[key]


def mode_vectors(model, lams, p):
    """Shapes of the modes at roots ``lams`` (k,): every field sampled on SAMPLES, unit length
    (MAC does not depend on the scale); array (k, fields · len(SAMPLES))."""
    vecs = []
    fields = sorted(f["name"] for f in model.meta["fields"])
    for lam in lams:
        z = model.null_vector(lam, p)
        v = np.concatenate([model.field_shape(lam, z, SAMPLES, p, f) for f in fields])
        vecs.append(v / np.linalg.norm(v))
    return np.array(vecs)


@dataclass
class ChunkResult:
    """What a worker returns for a chunk of points: sorted roots, per-point status, mode vectors
    for tracking."""
    roots: np.ndarray         # (points, k + extra) ascending; NaN past the roots found
    status: np.ndarray        # (points,) one of STATUSES
    vectors: np.ndarray | None  # (points, k + extra, samples) mode shapes, or None


@dataclass
class RootsTask:
    """First ``k + extra`` exact roots (and, with ``shapes``, mode shapes) of a chunk."""
    config: str
    assumptions: dict | None
    k: int
    extra: int = 0
    shapes: bool = False
    line: int = 0             # > 0: continuation along runs of ``line`` points (the chunk holds whole lines)

    def __call__(self, P) -> ChunkResult:
        with _LOCK:
            return self._solve(P)

    def _solve(self, P) -> ChunkResult:
        model = worker_model(self.config, self.assumptions)
        P = np.asarray(P, float)
        n = self.k + self.extra
        with np.errstate(all="ignore"):
            if self.line:
                from .continuation import continue_grid
                roots, _ = continue_grid(model, P, n, self.line)
                found = np.sum(np.isfinite(roots), axis=1)
            else:
                roots, found = model.eigenvalues_batch(P, n, strict=False)
        roots = roots.copy()
        for i, f in enumerate(found):
            roots[i, max(f, 0):] = np.nan
        status = point_status(roots[:, :self.k], found, self.k)
        vectors = None
        if self.shapes:
            vectors = np.full((len(P), n, len(SAMPLES) * len(model.meta["fields"])), np.nan)
            for i, p in enumerate(P):
                good = np.isfinite(roots[i])
                if status[i] == FAILED or not good.any():
                    continue
                try:
                    with np.errstate(all="ignore"):
                        vectors[i, good] = mode_vectors(model, roots[i, good], p)
                except (RuntimeError, np.linalg.LinAlgError, ValueError):
                    status[i] = FAILED
                if not np.all(np.isfinite(vectors[i, good])):
                    status[i] = FAILED
        return ChunkResult(roots, status, vectors)


def point_status(roots, found, k) -> np.ndarray:
    """Status of each point from its first k roots and the root finder's count."""
    status = np.full(len(found), CONVERGED, dtype=object)
    status[np.asarray(found) < k] = FEWER
    bad = (np.asarray(found) < 0) | np.any(~np.isfinite(roots) & (np.arange(k) < np.asarray(
        found)[:, None]), axis=1)
    status[bad] = FAILED
    return status
