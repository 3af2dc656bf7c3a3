"""Figures of large-motion runs: joint angles, tip deflections, contact force (one panel each,
units on every axis)."""
from __future__ import annotations

import numpy as np

from . import plots

UNITS = {"angle": ("rad", 1.0), "length": ("mm", 1e3), "force": ("N", 1.0)}


def _unit(model, name):
    o = next(o for o in model.meta["motion"]["outputs"] if o["name"] == name)
    return UNITS.get(o["unit"], (o["unit"], 1.0))


def plot_run(path, model, r, series: dict, title: str, overlay: dict | None = None,
             label: str = "model"):
    """One panel per output vs time [s]; ``overlay``: {label: (t, series dict)} drawn dashed;
    ``label``: the legend entry of the run itself."""
    names = list(series)
    fig, axes = plots.figure(len(names), 1, size=(7.5, 1.7 * len(names) + 1.2), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    for ax, name in zip(axes, names):
        unit, scale = _unit(model, name)
        ax.plot(r["t"], scale * np.asarray(series[name]), lw=1.2, label=label)
        for other_label, (t2, other) in (overlay or {}).items():
            ax.plot(t2, scale * np.asarray(other[name]), "--", lw=1.0, label=other_label)
        ax.set_ylabel(f"{name} [{unit}]")
    if overlay:
        plots.legend(axes[0])
    for ax in axes:
        ax.set_xlabel("t [s]" if ax is axes[-1] else "")
    fig.suptitle(title)
    plots.save(fig, path)
