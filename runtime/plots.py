"""Figures an engineer puts in a review, in one style: units on every axis, a title, legends
outside the data, Bode as magnitude and phase, z-plane pole maps with the unit circle and a
zoom on the lightly damped region near z = 1.
"""
from __future__ import annotations

import numpy as np

STYLE = {"figure.dpi": 110, "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8,
         "axes.titlesize": 11}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update(STYLE)
    return plt


def save(fig, path):
    """Write the PNG atomically and close the figure."""
    from .files import save_figure_atomic
    save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")
    _plt().close(fig)


def bode(path, omega, series: dict, title: str, unit: str, ratio: str):
    """Magnitude [dB re 1 ``unit``] and phase [deg] of ``series`` {label: H(iω)} vs ω [rad/s].

    Parameters
    ----------
    omega : (n,) array, rad/s
    series : {label: (n,) complex array}
    unit : str, unit of the ratio (e.g. ``in/(lbf*in)``)
    ratio : str, what is plotted (e.g. ``tip/u``)
    """
    plt = _plt()
    fig, (mag, ph) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    for label, H in series.items():
        with np.errstate(divide="ignore"):
            mag.semilogx(omega, 20 * np.log10(np.abs(H)), label=label)
        ph.semilogx(omega, np.degrees(np.unwrap(np.angle(H))), label=label)
    mag.set_ylabel(f"|{ratio}| [dB re 1 {unit}]")
    ph.set_ylabel("phase [deg]")
    ph.set_xlabel("ω [rad/s]")
    mag.set_title(title)
    if len(series) > 1:
        mag.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, path)


def z_poles(path, sets: dict, title="closed-loop poles (z-plane)", ts=None):
    """Pole map {label: z-plane poles} with the unit circle, and a zoom on the poles nearest
    z = 1 (the slow, lightly damped modes of a fast-sampled loop); axes Re z, Im z."""
    plt = _plt()
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 4.8))
    th = np.linspace(0, 2 * np.pi, 721)
    near = np.concatenate([p[np.abs(p - 1) < 0.2] for p in sets.values()] or [np.zeros(0)])
    for a in (ax, zoom):
        a.plot(np.cos(th), np.sin(th), "k", lw=0.6, label="unit circle")
        for (label, p), marker in zip(sets.items(), ("x", "o", "s", "^")):
            a.plot(p.real, p.imag, marker, mfc="none", ms=7, label=label)
        a.set_xlabel("Re z")
        a.set_ylabel("Im z")
    ax.set_aspect("equal")
    ax.set_title(title)
    if len(near):
        dx = max(np.max(np.abs(near.real - 1)), np.max(np.abs(near.imag)), 1e-6) * 1.3
        zoom.set_xlim(1 - dx, 1 + 0.3 * dx)
        zoom.set_ylim(-dx, dx)
    zoom.set_title("zoom near z = 1" + (f" (T = {ts:g} s)" if ts else ""))
    fig.subplots_adjust(wspace=0.35)
    zoom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, path)
