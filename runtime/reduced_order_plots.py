"""Figures of the reduced-order study: Bode overlay at one order, error vs order (PNG)."""
from __future__ import annotations

import numpy as np

from .files import save_figure_atomic
from .reduced_order import FORMS


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_bode(path, result, n, label, unit):
    """Bode overlay of the exact TF and its reduced-order forms at one order (PNG)."""
    plt = _plt()
    w = result["omega"]
    fig, (am, ap) = plt.subplots(2, 1, sharex=True, figsize=(8.5, 6))
    curves = [("exact", result["exact"], "k-")]
    curves += [(f"{name}, n = {n}", result[name][n][0], st)
               for name, st in zip(FORMS, ["--", "-.", ":"])]
    for lab, H, st in curves:
        am.semilogx(w, 20 * np.log10(np.abs(H)), st, lw=1.2, label=lab)
        # undamped: H is real up to rounding; phase in [-360, 0) so that ±180 coincide
        ap.semilogx(w, (np.degrees(np.angle(H)) + 360.0) % 360.0 - 360.0, st, lw=1.2,
                    label=lab)
    am.set_ylabel(f"|{label}| [dB re 1 {unit}]")
    ap.set_ylabel("phase [deg]")
    ap.set_xlabel("omega [rad/s]")
    for a in (am, ap):
        a.grid(True, which="both", alpha=0.3)
    am.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    am.set_title(f"{label}: exact and reduced-order transfer functions")
    fig.tight_layout()
    save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_error(path, result, orders, label, band):
    """RMS magnitude error [dB] of each reduced form against the order, on the stated band (PNG)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, mk in zip(FORMS, ["o-", "s--", "^-."]):
        ax.semilogy(orders, [result[name][n][1] for n in orders], mk, label=name)
    ax.set_xticks(list(orders))
    ax.set_xlabel("order n (flexible poles kept)")
    ax.set_ylabel("RMS magnitude error [dB]")
    ax.set_title(f"{label}: error vs order on {band[0]:.3g}-{band[1]:.3g} rad/s", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")
    plt.close(fig)
