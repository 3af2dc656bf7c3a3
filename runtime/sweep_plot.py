"""Figures of parameter studies: λ along a sweep, λ₁ over a 2-D grid, Monte Carlo histograms.

Each takes computed results and writes one PNG atomically (nothing is computed here).
"""
from __future__ import annotations

import numpy as np

from . import plots


def _axis_label(name, units):
    unit = (units or {}).get(name, "")
    return f"{name} [{unit}]" if unit and unit != "1" else f"{name} [-]"


def sweep_png(path, res, log_axes, units=None):
    """λ₁..λ_k against the swept parameter (1-D), or λ₁ as colour over a 2-D grid."""
    fig, ax = plots.figure(size=(7, 4.5))
    if len(res.names) == 1:
        for i in range(res.sorted.shape[1]):
            ax.plot(res.values, res.sorted[:, i], "-", lw=1.2, label=f"λ{i + 1}")
        ax.set_xscale("log" if log_axes[0] else "linear")
        ax.set_ylabel("λ [-]")
        ax.set_title(f"first {res.sorted.shape[1]} roots λ vs {res.names[0]}")
        plots.legend(ax)
    else:
        a, b = np.unique(res.points[:, 0]), np.unique(res.points[:, 1])
        z = res.sorted[:, 0].reshape(len(a), len(b), -1)[:, :, 0]
        mesh = ax.pcolormesh(b, a, z, shading="nearest")
        fig.colorbar(mesh, ax=ax, label="λ₁ [-]")
        ax.set_xscale("log" if log_axes[1] else "linear")
        ax.set_yscale("log" if log_axes[0] else "linear")
        ax.set_ylabel(_axis_label(res.names[0], units))
        ax.set_title(f"λ₁ over the ({res.names[0]}, {res.names[1]}) grid"
                     + (f" (first {len(a) * len(b)} points)" if len(res.names) > 2 else ""))
    ax.set_xlabel(_axis_label(res.names[-1], units))
    plots.log_ticks(ax)
    plots.save(fig, path)


def histogram_png(path, values, ok, quantity, unit, title):
    """One histogram per mode of ``values`` (n, k) over the rows with ``ok``, with the 5 %,
    50 % and 95 % quantiles marked; x axis ``quantity [unit]``."""
    k = values.shape[1]
    fig, axes = plots.figure(k, 1, size=(7, 1.9 * k + 0.6), squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        v = values[ok, i]
        ax.hist(v, bins=min(60, max(10, int(np.sqrt(v.size)))), color="0.6",
                label=f"mode {i + 1} (n = {v.size})")
        for q, style in ((0.05, ":"), (0.5, "-"), (0.95, ":")):
            if v.size:
                ax.axvline(np.quantile(v, q), color="C3", ls=style, lw=1.2,
                           label=f"{round(q * 100)} % quantile")
        ax.set_xlabel(f"{quantity}{i + 1} [{unit}]")
        ax.set_ylabel("count [-]")
        plots.legend(ax)
    axes[0, 0].set_title(title)
    plots.save(fig, path)
