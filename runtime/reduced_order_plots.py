"""Figures of the reduced-order study: Bode overlay at one order, error vs order (PNG)."""
from __future__ import annotations

import numpy as np

from . import plots
from .reduced_order import FORMS


def plot_bode(path, result, n, label, unit):
    """Bode overlay of the exact TF and its reduced-order forms at one order (PNG)."""
    w = result["omega"]
    fig, (am, ap) = plots.figure(2, 1, sharex=True, size=(8.5, 6))
    curves = [("exact", result["exact"], "k-")]
    curves += [(f"{name}, n = {n}", result[name][n][0], st)
               for name, st in zip(FORMS, ["--", "-.", ":"])]
    for lab, H, st in curves:
        am.semilogx(w, 20 * np.log10(np.abs(H)), st, lw=1.2, label=lab)
        # undamped: H is real up to rounding; each sign change read as a pole or a zero
        ap.semilogx(w, plots.phase_deg(H), st, lw=1.2, label=lab)
    am.set_ylabel(f"|{label}| [dB re 1 {unit}]")
    ap.set_ylabel("phase [deg]")
    ap.set_xlabel("ω [rad/s]")
    plots.legend(am)
    am.set_title(f"{label}: exact and reduced-order transfer functions")
    plots.save(fig, path)


def plot_error(path, result, orders, label, band):
    """RMS magnitude error [dB] of each reduced form against the order, on the stated band (PNG)."""
    fig, ax = plots.figure(size=(7, 4))
    for name, mk in zip(FORMS, ["o-", "s--", "^-."]):
        ax.semilogy(orders, [result[name][n][1] for n in orders], mk, label=name)
    ax.set_xticks(list(orders))
    ax.set_xlabel("order n (flexible poles kept) [-]")
    ax.set_ylabel("RMS magnitude error [dB]")
    ax.set_title(f"{label}: error vs order on {band[0]:.3g}–{band[1]:.3g} rad/s")
    plots.legend(ax)
    plots.save(fig, path)
