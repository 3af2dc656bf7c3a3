"""Every figure flexsym writes, in one style: units on every axis, a title, legends outside the
data, Bode as magnitude and phase, z-plane pole maps with the unit circle and a zoom on the
lightly damped region near z = 1, s-plane maps with a zoom near the imaginary axis.

A figure is made by :func:`figure` (shared rcParams :data:`STYLE`, constrained layout) and
written by :func:`save` (atomic), which first checks it with :func:`problems` and refuses a
figure a reviewer would reject (an axis without a label and unit, no title, a legend over the
data). Nothing is computed here.
"""
from __future__ import annotations

import re

import numpy as np

STYLE = {"figure.dpi": 110, "savefig.dpi": 110, "font.size": 9, "axes.titlesize": 10,
         "axes.labelsize": 9, "xtick.labelsize": 8, "ytick.labelsize": 8,
         "legend.fontsize": 8, "legend.framealpha": 0.9, "figure.titlesize": 11,
         "axes.grid": True, "axes.grid.which": "both", "grid.alpha": 0.3,
         "grid.linewidth": 0.6, "lines.linewidth": 1.3, "lines.markersize": 4,
         "axes.formatter.use_mathtext": True, "axes.formatter.limits": (-3, 4)}
"""The shared matplotlib rcParams (applied by :func:`figure`)."""

UNIT = re.compile(r"\[[^\]]+\]\s*$")
LOG_MAJOR = (1.0, 2.0, 5.0)


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend with :data:`STYLE` applied."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update(STYLE)
    return plt


def figure(nrows=1, ncols=1, *, size=None, squeeze=True, **kwargs):
    """A new figure in the shared style (constrained layout).

    Parameters
    ----------
    nrows, ncols : int
        Grid of axes.
    size : (float, float), optional
        Figure size [in]; default 7 × (1.6 + 2.4 nrows), at most 10 in high.
    squeeze : bool
        As :func:`matplotlib.pyplot.subplots`.
    **kwargs
        Passed to :func:`matplotlib.pyplot.subplots` (``sharex``, ``gridspec_kw``, ...).

    Returns
    -------
    (Figure, Axes or array of Axes)
    """
    plt = pyplot()
    size = size or (7.0 if ncols == 1 else 5.0 * ncols, min(10.0, 1.6 + 2.4 * nrows))
    return plt.subplots(nrows, ncols, figsize=size, squeeze=squeeze, layout="constrained",
                        **kwargs)


def legend(target, handles=None, labels=None, **kwargs):
    """A legend outside the data: right of ``target`` (an Axes, or a Figure for one legend of
    all panels), upper corner; never drawn over a curve."""
    kw = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if not hasattr(target, "transAxes"):                  # a Figure: one shared legend
        kw = dict(loc="outside right upper")
    kw.update(kwargs)
    if handles is None:
        return target.legend(**kw)
    return target.legend(handles, labels, **kw)


def log_ticks(ax, which="xy"):
    """Plain numbers (1, 2, 5 per decade) on log axes, no "2×10⁰" minor labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    for name in which:
        axis = ax.xaxis if name == "x" else ax.yaxis
        if axis.get_scale() != "log":
            continue
        lo, hi = (ax.get_xlim() if name == "x" else ax.get_ylim())
        if hi / max(lo, 1e-300) > 1e4:         # many decades: the default 10ⁿ labels
            continue
        axis.set_major_locator(LogLocator(subs=LOG_MAJOR))
        axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


def fixed_ticks(ax, ticks):
    """Exactly ``ticks`` (plain numbers, e.g. the element counts) on a log x axis, no minor
    labels: tick labels that cannot overlap."""
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator, ScalarFormatter
    ax.xaxis.set_major_locator(FixedLocator(list(ticks)))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_minor_formatter(NullFormatter())


def reference_slope(ax, x, y0, order, label=None, **kwargs):
    """The line y0 (x/x₀)^(−order) through (x₀, y0), x₀ = x[0]: the rate a convergence plot is
    judged by (dashed black)."""
    x = np.asarray(x, float)
    kw = dict(color="k", ls="--", lw=0.9)
    kw.update(kwargs)
    return ax.loglog(x, y0 * (x / x[0]) ** (-order),
                     label=label or f"reference slope n{superscript(-order)}", **kw)


def _labelled(text):
    return bool(text.strip()) and bool(UNIT.search(text))


def _data_points(ax):
    pts = []
    for line in ax.get_lines():
        if line.get_visible() and not line.get_label() == "unit circle":
            xy = np.asarray(line.get_xydata(), float)
            if xy.size:
                pts.append(ax.transData.transform(xy[np.all(np.isfinite(xy), axis=1)]))
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def problems(fig) -> list[str]:
    """What a reviewer would reject in ``fig``: an axis without a label ending in a bracketed
    unit (``[rad/s]``, ``[-]``), a figure without a title, a legend over plotted data.

    Returns
    -------
    list of str
        One line per problem (empty: the figure passes).
    """
    fig.canvas.draw()
    out = []
    axes = [a for a in fig.axes if a.get_visible() and a.axison
            and not hasattr(a, "_colorbar")]
    cbars = [a for a in fig.axes if hasattr(a, "_colorbar")]
    titled = bool(fig._suptitle and fig._suptitle.get_text()) or any(
        a.get_title() for a in axes)
    if not titled:
        out.append("no title")
    for i, a in enumerate(axes):
        shared_x = [b for b in a.get_shared_x_axes().get_siblings(a) if b in axes]
        if not any(_labelled(b.get_xlabel()) for b in shared_x):
            out.append(f"axes {i}: x label without a unit: {a.get_xlabel()!r}")
        if not _labelled(a.get_ylabel()):
            out.append(f"axes {i}: y label without a unit: {a.get_ylabel()!r}")
        leg = a.get_legend()
        if leg is not None:
            box, frame = leg.get_window_extent(), a.get_window_extent()
            pts = _data_points(a)
            if len(pts):                       # only what is drawn (inside the axes)
                pts = pts[(pts[:, 0] >= frame.x0) & (pts[:, 0] <= frame.x1)
                          & (pts[:, 1] >= frame.y0) & (pts[:, 1] <= frame.y1)]
            inside = ((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0)
                      & (pts[:, 1] < box.y1)) if len(pts) else np.zeros(0, bool)
            if inside.any():
                out.append(f"axes {i}: the legend covers {int(inside.sum())} data points")
    for c in cbars:
        if not _labelled(c.get_ylabel() or c.get_xlabel()):
            out.append("colour bar without a label and unit")
    return out


def save(fig, path):
    """Check ``fig`` (:func:`problems`), write the PNG atomically and close the figure.

    Raises
    ------
    ValueError
        When the figure has a problem (the message lists them); nothing is written.
    """
    from .files import save_figure_atomic
    plt = pyplot()
    found = problems(fig)
    if found:
        plt.close(fig)
        raise ValueError(f"figure {path}: " + "; ".join(found))
    save_figure_atomic(fig, path, dpi=STYLE["savefig.dpi"], bbox_inches="tight")
    plt.close(fig)
    return path


def phase_deg(H):
    """Phase of H [deg] along the frequency axis, starting in (−360, 0].

    Damped: the unwrapped angle. Undamped (H real up to rounding) the angle only says the
    sign, so each sign change is read as a pole (|H| peaks there: −180°) or a zero (|H| dips:
    +180°), as the lightly damped response would turn.
    """
    H = np.asarray(H, complex)
    a = np.abs(H)
    if len(H) > 3 and np.all(np.abs(H.imag) <= 1e-9 * np.maximum(a, 1e-300)):
        sign = np.sign(H.real)
        turn = np.zeros(len(H))
        for i in np.flatnonzero(sign[1:] * sign[:-1] < 0) + 1:
            lo, hi = max(i - 2, 0), min(i + 1, len(H) - 1)
            turn[i] = -180.0 if a[i - 1] + a[i] > a[lo] + a[hi] else 180.0
        ph = (0.0 if sign[0] > 0 else -180.0) + np.cumsum(turn)
    else:
        ph = np.degrees(np.unwrap(np.angle(H)))
    finite = np.isfinite(ph)
    if finite.any():
        ph = ph - 360.0 * np.ceil(ph[finite][0] / 360.0)
    return ph


def superscript(k) -> str:
    """``-4`` → ``⁻⁴`` (exponents in labels)."""
    return str(k).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))


def bode_axes(mag, ph, omega, H, label, **kwargs):
    """One curve on a magnitude [dB] axis and a phase [deg] axis (semilog ω)."""
    with np.errstate(divide="ignore"):
        mag.semilogx(omega, 20 * np.log10(np.abs(H)), label=label, **kwargs)
    ph.semilogx(omega, phase_deg(H), label=label, **kwargs)


def bode(path, omega, series: dict, title: str, unit: str, ratio: str):
    """Magnitude [dB re 1 ``unit``] and phase [deg] of ``series`` {label: H(iω)} vs ω [rad/s].

    Parameters
    ----------
    path : path-like
        PNG to write.
    omega : (n,) array
        Frequencies [rad/s].
    series : dict
        ``{label: (n,) complex array}``.
    title : str
    unit : str
        Unit of the ratio (e.g. ``in/(lbf*in)``).
    ratio : str
        What is plotted (e.g. ``tip/u``).
    """
    fig, (mag, ph) = figure(2, 1, sharex=True, size=(7, 5.5))
    for label, H in series.items():
        bode_axes(mag, ph, omega, H, label)
    mag.set_ylabel(f"|{ratio}| [dB re 1 {unit}]")
    ph.set_ylabel("phase [deg]")
    ph.set_xlabel("ω [rad/s]")
    mag.set_title(title)
    if len(series) > 1:
        legend(mag)
    save(fig, path)


def _half_width(centre, pts, pad=1.3):
    """Half-width of a square window about ``centre`` that holds every point of ``pts``."""
    d = np.asarray(pts, complex) - centre
    return max(float(np.max(np.abs(d.real))), float(np.max(np.abs(d.imag))), 1e-9) * pad


def z_poles(path, sets: dict, title="closed-loop poles (z-plane)", ts=None):
    """Pole map {label: z-plane poles} with the unit circle, and a zoom on the poles nearest
    z = 1 (the slow, lightly damped modes of a fast-sampled loop); axes Re z, Im z [-]."""
    fig, (ax, zoom) = figure(1, 2, size=(10.5, 4.6))
    th = np.linspace(0, 2 * np.pi, 721)
    near = np.concatenate([p[np.abs(p - 1) < 0.2] for p in sets.values()] or [np.zeros(0)])
    for a in (ax, zoom):
        a.plot(np.cos(th), np.sin(th), "k", lw=0.6, label="unit circle")
        for (label, p), marker in zip(sets.items(), ("x", "o", "s", "^")):
            a.plot(p.real, p.imag, marker, mfc="none", ms=7, label=label)
        a.set_xlabel("Re z [-]")
        a.set_ylabel("Im z [-]")
    ax.set_aspect("equal")
    ax.set_title(title)
    if len(near):
        dx = _half_width(1.0, near)
        zoom.set_xlim(1 - dx, 1 + 0.3 * dx)
        zoom.set_ylim(-dx, dx)
    zoom.set_title("zoom near z = 1" + (f" (T = {ts:g} s)" if ts else ""))
    legend(zoom)
    save(fig, path)


def s_plane(ax, title):
    """Axes of an s-plane map: the real and imaginary axes drawn, labels with units, title."""
    ax.axvline(0, color="k", lw=0.5)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("Re s [1/s]")
    ax.set_ylabel("Im s [rad/s]")
    ax.set_title(title)


def s_zoom(zoom, pts, title="zoom on the lowest lightly damped poles", count=3):
    """Limit ``zoom`` to the ``count`` lowest lightly damped points of ``pts`` (complex s,
    upper half-plane), where the modes crowd: the window spans their imaginary parts and a
    real part a few times theirs (undamped: a thin strip about the imaginary axis)."""
    pts = np.asarray(pts, complex)
    pts = pts[np.isfinite(pts) & (pts.imag > 0)]
    s_plane(zoom, title)
    if not len(pts):
        return
    zeta = -pts.real / np.abs(pts)
    light = pts[zeta <= max(0.05, float(np.min(zeta)) * 5)]
    light = light[np.argsort(light.imag)][:count]
    hi = float(np.max(light.imag)) * 1.1
    left = min(float(np.min(light.real)) * 3, -1e-3 * hi)
    zoom.set_xlim(left, -0.5 * left)
    zoom.set_ylim(0, hi)
