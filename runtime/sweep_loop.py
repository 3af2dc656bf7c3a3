"""Robustness of a closed loop over a Monte Carlo sample: damping of the flexible modes.

``flexsym sweep CONFIG --sample N --dist ... --controller pd`` designs the controller once at
the nominal parameters (:mod:`.control`), then holds its gains fixed (an ``lqg`` controller
holds its weights and is re-solved per sample) and, at every sample, forms the sampled closed
loop of the truncated plant (assumed modes unless ``--method``/``--modes`` say otherwise) and
reports ζ of the closed-loop poles nearest the first k open-loop flexible modes, whether the
loop is stable, and its margins with the loop broken at the plant input (min |1 + L|, the
gain margin [dB] and phase margin [deg], :func:`.control.closed_loop.margins`). Chunks of
samples run on the same engines as the eigenvalues.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .sweep_tasks import _LOCK, CONVERGED, FAILED, FEWER

_LOOPS = {}
MARGINS = ("min_return_difference", "gain_margin_db", "phase_margin_deg")


def _loop_model(folder, method, n):
    key = (str(folder), method, n)
    if key not in _LOOPS:
        from pathlib import Path

        from .model import Model
        _LOOPS[key] = Model(Path(str(folder)), method, n)
    return _LOOPS[key]


@dataclass
class LoopTask:
    """ζ (points, k), stability (points,) and margins (points, 3) of the closed loop at each
    row of P."""
    folder: str
    method: str
    n: int | None
    controller: str
    gains: dict
    zeta: float
    k: int

    def __call__(self, P):
        with _LOCK:
            return self._solve(P)

    def _solve(self, P):
        from .control import closed_loop, design, flexible_damping, load_controller, make_plant
        from .control.closed_loop import margins
        model = _loop_model(self.folder, self.method, self.n)
        ctrl = load_controller(self.controller, {})
        damping = np.full((len(P), self.k), np.nan)
        marg = np.full((len(P), len(MARGINS)), np.nan)
        stable = np.zeros(len(P), bool)
        status = np.full(len(P), FAILED, dtype=object)
        for i, p in enumerate(np.asarray(P, float)):
            try:
                with np.errstate(all="ignore"):
                    plant = make_plant(model, p, self.zeta, ctrl.input, ctrl.regulator)
                    real = design(ctrl, plant).realize(self.gains)
                    cl = closed_loop(plant, real)
                    z = flexible_damping(plant, cl, self.k)
                    m = margins(plant, real)
            except (ConfigError, RuntimeError, ValueError, np.linalg.LinAlgError):
                continue
            damping[i, :len(z)] = z
            marg[i] = [np.nan if m[key] is None else m[key] for key in MARGINS]
            stable[i] = cl.stable
            status[i] = CONVERGED if len(z) == self.k and np.all(np.isfinite(z)) else FEWER
        return damping, stable, status, marg


def nominal_gains(folder, method, n, controller, zeta, p0) -> dict:
    """The controller's gains designed at the nominal parameter vector p0."""
    from .control import design, load_controller, make_plant
    model = _loop_model(folder, method, n)
    ctrl = load_controller(controller, {})
    plant = make_plant(model, p0, zeta, ctrl.input, ctrl.regulator)
    return {k: float(v) for k, v in design(ctrl, plant).realize().gains.items()}


def loop_damping(run, folder, method, n, controller, zeta, k, P, valid, p0, progress=None):
    """(damping (n, k), stable (n,), status (n,), gains, margins (n, 3): :data:`MARGINS`) over
    the rows of P with ``valid``, by the engine ``run`` (:func:`.sweep_engine.engine`)."""
    from .sweep import chunks
    gains = nominal_gains(folder, method, n, controller, zeta, p0)
    task = LoopTask(str(folder), method, n, controller, gains, zeta, k)
    damping = np.full((len(P), k), np.nan)
    stable = np.zeros(len(P), bool)
    status = np.full(len(P), FAILED, dtype=object)
    marg = np.full((len(P), len(MARGINS)), np.nan)
    rows = np.nonzero(valid)[0]
    if len(rows):
        parts = run(task, chunks(P[rows], 2), progress=progress)
        damping[rows] = np.concatenate([d for d, _, _, _ in parts])
        stable[rows] = np.concatenate([s for _, s, _, _ in parts])
        status[rows] = np.concatenate([s for _, _, s, _ in parts])
        marg[rows] = np.concatenate([m for _, _, _, m in parts])
    return damping, stable, status, gains, marg
