"""Convergence of the regularised Coulomb friction as the regularisation sharpens.

T_f = −T_c tanh(θ̇/v_ε) → −T_c sgn(θ̇) as v_ε → 0. The study simulates the same run for a
decreasing sequence of v_ε and reports each response's largest deviation from the sharpest
one, max_t |y_ε(t) − y_ε_min(t)|: the answer has converged when that deviation falls with v_ε
(first order: the regularised law differs from sgn only where |θ̇| ≲ v_ε) and is far below the
response itself.
"""
from __future__ import annotations

import numpy as np

from .openloop import run

EPSILONS = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5)   # rad/s


def convergence(model, w, cols, t, p, zeta=0.0, output=None, eps=EPSILONS) -> dict:
    """{eps, deviation, scale, runs}: deviation[k] = max|y_k − y_sharpest| of ``output``."""
    oi = model.output_index(output or model.outputs[0])
    runs = [run(model, w, cols, t, p, zeta, f"v_eps = {e:g} rad/s", True, e) for e in eps]
    ref = runs[-1].y[:, oi]
    dev = np.array([np.max(np.abs(r.y[:, oi] - ref)) for r in runs])
    return {"eps": np.asarray(eps, float), "deviation": dev, "scale": float(np.max(np.abs(ref))),
            "runs": runs, "output": model.outputs[oi]}
