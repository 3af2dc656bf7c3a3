"""Figures of large-motion runs: joint angles, tip deflections, contact force (one panel each,
units on every axis)."""
from __future__ import annotations

import numpy as np

from .plots import _plt, save

UNITS = {"angle": ("rad", 1.0), "length": ("mm", 1e3), "force": ("N", 1.0)}


def _unit(model, name):
    o = next(o for o in model.meta["motion"]["outputs"] if o["name"] == name)
    return UNITS.get(o["unit"], (o["unit"], 1.0))


def plot_run(path, model, r, series: dict, title: str, overlay: dict | None = None):
    """One panel per output vs time [s]; ``overlay``: {label: series dict} drawn dashed."""
    plt = _plt()
    names = list(series)
    fig, axes = plt.subplots(len(names), 1, sharex=True, figsize=(7.5, 1.7 * len(names) + 1.2))
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        unit, scale = _unit(model, name)
        ax.plot(r["t"], scale * np.asarray(series[name]), lw=1.2, label="model")
        for label, (t2, other) in (overlay or {}).items():
            ax.plot(t2, scale * np.asarray(other[name]), "--", lw=1.0, label=label)
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(alpha=0.3)
    if overlay:
        axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title)
    save(fig, path)
