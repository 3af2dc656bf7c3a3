"""Figures of open-loop runs and of the friction convergence study (PNG, units on the axes,
legends outside the data)."""
from __future__ import annotations

import numpy as np

from . import plots


def plot_runs(path, runs, output, output_unit, input_name, input_unit, title):
    """``output`` of every run over time (top) and the applied input ``input_name`` (bottom)."""
    fig, (ax, axu) = plots.figure(2, 1, sharex=True, size=(8.5, 5.5),
                                  gridspec_kw={"height_ratios": [3, 1.3]})
    styles = ["-", "--", "-.", ":"]
    for k, r in enumerate(runs):
        ax.plot(r.t, r.y[:, r.outputs.index(output)], styles[k % 4], lw=1.2, label=r.label)
    ax.set_ylabel(f"{output} [{output_unit}]")
    ax.set_title(title)
    plots.legend(ax)
    r0 = runs[0]
    axu.plot(r0.t, r0.u[:, r0.inputs.index(input_name)], "k-", lw=1.0)
    axu.set_ylabel(f"{input_name} [{input_unit}]")
    axu.set_xlabel("t [s]")
    plots.save(fig, path)


def plot_convergence(path, study, unit, title):
    """Left: max |y_ε − y_sharpest| vs v_ε (log-log); right: the responses."""
    fig, (a1, a2) = plots.figure(2, 1, size=(8.5, 7.5))
    e, d = study["eps"][:-1], study["deviation"][:-1]
    a1.loglog(e, d, "o-", label="max deviation from the sharpest run")
    plots.reference_slope(a1, e[::-1], d[-1], -1, label="reference slope 1 (first order)")
    a1.set_xlabel("friction regularisation v_ε [rad/s]")
    a1.set_ylabel(f"max |{study['output']} − {study['output']}_ref| [{unit}]")
    plots.legend(a1)
    a1.set_title(f"{title}\nreference: v_ε = {study['eps'][-1]:g} rad/s; "
                 f"max |{study['output']}| = {study['scale']:.3g} {unit}")
    for r in study["runs"]:
        a2.plot(r.t, r.y[:, r.outputs.index(study["output"])], lw=1, label=r.label)
    a2.set_xlabel("t [s]")
    a2.set_ylabel(f"{study['output']} [{unit}]")
    a2.set_title("responses")
    plots.legend(a2)
    plots.save(fig, path)
    return np.asarray(d)
