"""Studies on large-motion models: the convergence index of the approximating functions
(seed 003 § 4, Hu & Ulsoy 1994, eq. 4.1) and the keep-vs-drop comparison of the axial-force
terms.

    Jₙ(y) = ∫ |yₙ(t) − y_N(t)| dt / ∫ |y_N(t)| dt,   n < N,

yₙ the tip deflection of the n-function model, y_N that of the N-function model of the same
family (N = 4 as in the paper), over the run (t₀, t₁); the paper writes the denominator as the
mean magnitude times (t₁ − t₀), the same number.
"""
from __future__ import annotations

import numpy as np

from .motion import Motion
from .motion_cli import outputs as run_outputs
from .motion_run import simulate

STUDY_TOL = (1e-8, 1e-10)        # rtol, atol of the study's runs


def family_label(choice) -> str:
    """``clamped_free``, ``weighted η=0.25``, ... for a family choice."""
    if isinstance(choice, tuple):
        return choice[0] if choice[1] is None else f"{choice[0]} η={choice[1]:g}"
    return choice


def convergence_index(model, p, segments, t, choices, direction, ns=(1, 2, 3), reference=4,
                      progress=None):
    """{label: [Jₙ for n in ns]} of the tip deflection in ``direction`` (v or w) for each
    family choice used in that direction — n functions there, the other directions with their
    configured family and ``reference`` functions — and the runs {label: {n: series}}."""
    say = progress or (lambda _m: None)
    motion = model.meta["motion"]
    name = next(o["name"] for o in motion["outputs"]
                if o["kind"] == f"tip_deflection_{direction}")
    table, runs = {}, {}
    for choice in choices:
        label = family_label(choice)
        runs[label] = {}
        for n in list(ns) + [reference]:
            say(f"convergence index ({direction}): {label}, {n} function(s)")
            counts = {d: (n if d == direction else reference) for d in motion["directions"]}
            r = simulate(Motion(model, {direction: choice}, counts), t, p, segments,
                         *STUDY_TOL)
            runs[label][n] = run_outputs(model, r)[name]
        ref = runs[label][reference]
        den = np.trapezoid(np.abs(ref), t)
        table[label] = [float(np.trapezoid(np.abs(runs[label][n] - ref), t) / den)
                        if den > 1e-12 * (t[-1] - t[0]) else float("nan") for n in ns]
    return table, runs
