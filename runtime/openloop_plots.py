"""Figures of open-loop runs and of the friction convergence study (PNG, units on the axes,
legends outside the data)."""
from __future__ import annotations

import numpy as np

from .files import save_figure_atomic


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_runs(path, runs, output, output_unit, input_name, input_unit, title):
    """``output`` of every run over time (top) and the applied input ``input_name`` (bottom)."""
    plt = _plt()
    fig, (ax, axu) = plt.subplots(2, 1, sharex=True, figsize=(8.5, 5.5),
                                  gridspec_kw={"height_ratios": [3, 1.3]})
    styles = ["-", "--", "-.", ":"]
    for k, r in enumerate(runs):
        ax.plot(r.t, r.y[:, r.outputs.index(output)], styles[k % 4], lw=1.2, label=r.label)
    ax.set_ylabel(f"{output} [{output_unit}]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    r0 = runs[0]
    axu.plot(r0.t, r0.u[:, r0.inputs.index(input_name)], "k-", lw=1.0)
    axu.set_ylabel(f"{input_name} [{input_unit}]")
    axu.set_xlabel("t [s]")
    axu.grid(alpha=0.3)
    fig.tight_layout()
    save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_convergence(path, study, unit, title):
    """Left: max |y_ε − y_sharpest| vs v_ε (log-log); right: the responses."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    e, d = study["eps"][:-1], study["deviation"][:-1]
    a1.loglog(e, d, "o-", label="max deviation from the sharpest run")
    a1.loglog(e, d[-1] * e / e[-1], "k:", lw=1, label="slope 1 (first order in v_eps)")
    a1.set_xlabel("friction regularisation v_eps [rad/s]")
    a1.set_ylabel(f"max |{study['output']} - {study['output']}_ref| [{unit}]")
    a1.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8, loc="lower right")
    a1.set_title(f"reference: v_eps = {study['eps'][-1]:g} rad/s; "
                 f"max |{study['output']}| = {study['scale']:.3g} {unit}", fontsize=9)
    for r in study["runs"]:
        a2.plot(r.t, r.y[:, r.outputs.index(study["output"])], lw=1, label=r.label)
    a2.set_xlabel("t [s]")
    a2.set_ylabel(f"{study['output']} [{unit}]")
    a2.grid(alpha=0.3)
    a2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return np.asarray(d)
