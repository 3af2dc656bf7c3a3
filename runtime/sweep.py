"""Parameter sweeps of the exact eigenvalues, with mode tracking through curve veering.

Along a 1-D sweep the roots are found afresh at every point (bracketing never misses or
duplicates one), then *tracked*: the k + 2 lowest modes of neighbouring points are paired by
the modal assurance criterion MAC(a, b) = |φₐᵀφ_b|² / (|φₐ|²|φ_b|²) of their shapes (all fields
sampled on a grid), solved as an assignment problem (scipy's linear_sum_assignment on 1 − MAC).
Where two eigenvalue curves veer, the sorted index and the tracked branch part ways: both are
reported. Points are spread over worker processes; progress goes to stderr.
"""
from __future__ import annotations

import csv
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

SAMPLES = np.linspace(0.0, 1.0, 25)


@dataclass
class SweepResult:
    """A sweep: parameter values, sorted roots, MAC-tracked branches and the MAC between
    neighbouring points."""
    name: str
    values: np.ndarray          # the swept parameter
    sorted: np.ndarray          # (points, k) eigenvalues in ascending order
    tracked: np.ndarray         # (points, k) the branches that start as modes 1..k
    mac: np.ndarray             # (points, k) MAC of each tracked branch with its predecessor

    def write_csv(self, path):
        """Write values, sorted and tracked roots and MAC as CSV (atomic)."""
        k = self.sorted.shape[1]
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([self.name] + [f"lambda_{i + 1}" for i in range(k)]
                       + [f"branch_{i + 1}" for i in range(k)] + [f"mac_{i + 1}" for i in range(k)])
            for v, s, t, m in zip(self.values, self.sorted, self.tracked, self.mac):
                w.writerow([f"{v:.10g}"] + [f"{x:.12g}" for x in s] + [f"{x:.12g}" for x in t]
                           + [f"{x:.6f}" for x in m])


def mode_vectors(model, lams, p):
    """Shapes of the modes at roots ``lams``: every field sampled on SAMPLES, unit length
    (MAC does not depend on the scale)."""
    vecs = []
    for lam in lams:
        z = model.null_vector(lam, p)
        v = np.concatenate([model.field_shape(lam, z, SAMPLES, p, field)
                            for field in sorted(f["name"] for f in model.meta["fields"])])
        vecs.append(v / np.linalg.norm(v))
    return np.array(vecs)


def mac_matrix(A, B):
    """Modal assurance criterion between two sets of mode vectors (columns)."""
    return np.abs(A @ B.T) ** 2 / np.outer(np.sum(A * A, 1), np.sum(B * B, 1))


def _point(args):
    config, assumptions, p, k = args
    model = _worker_model(config, assumptions)
    lams = model.exact_roots(k + 2, p)
    return lams, mode_vectors(model, lams, p)


_MODELS = {}


def _worker_model(config, assumptions):
    key = (config, tuple(sorted((assumptions or {}).items())))
    if key not in _MODELS:
        from .model import Model
        _MODELS[key] = Model(config, "exact", assumptions=assumptions)
    return _MODELS[key]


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


def sweep(config, name, values, base: dict, k=5, jobs=None, assumptions=None, progress=True,
          set_name=None):
    """Eigenvalues λ₁..λ_k as ``name`` runs over ``values`` (other parameters from ``base``)."""
    model = _worker_model(config, assumptions)
    points = []
    for v in values:
        over = dict(base)
        over[name] = v
        points.append(model.params(over, set_name))
    jobs = jobs or min(len(values), os.cpu_count() or 1)
    t0 = time.perf_counter()
    results = [None] * len(points)
    tasks = [(config, assumptions, p, k) for p in points]
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as ex:
            for i, res in enumerate(ex.map(_point, tasks, chunksize=max(1, len(tasks) // (4 * jobs)))):
                results[i] = res
                if progress:
                    progress_bar(i + 1, len(tasks), t0, f"sweep {name}")
    else:
        for i, task in enumerate(tasks):
            results[i] = _point(task)
            if progress:
                progress_bar(i + 1, len(tasks), t0, f"sweep {name}")
    return track(name, np.asarray(values, float), results, k)


def track(name, values, results, k):
    """Pair modes of neighbouring points by MAC; branches start as the k lowest modes."""
    n = len(results)
    sorted_ = np.array([r[0][:k] for r in results])
    tracked = np.zeros((n, k))
    macs = np.ones((n, k))
    idx = np.arange(k)           # which mode of the current point each branch follows
    tracked[0] = results[0][0][idx]
    for i in range(1, n):
        prev_vecs = results[i - 1][1][idx]
        lams, vecs = results[i]
        mac = mac_matrix(prev_vecs, vecs)
        row, col = linear_sum_assignment(1.0 - mac)
        idx = col[np.argsort(row)]
        tracked[i] = lams[idx]
        macs[i] = mac[np.arange(k), idx]
    return SweepResult(name, values, sorted_, tracked, macs)


def grid_sweep(model, name_a, values_a, name_b, values_b, base: dict, k=5):
    """λ₁..λ_k on a 2-D grid (compiled root finder, no tracking): array (len_a, len_b, k)."""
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
        P = P.reshape(-1, pa.shape[1])
    else:
        P = np.array([p_of(va, vb) for va in values_a for vb in values_b])
    roots = model.eigenvalues_batch(P, k)
    return roots.reshape(len(values_a), len(values_b), k)
