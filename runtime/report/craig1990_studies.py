"""Sections 7–8 of the hub–beam report (Craig, Mattice & Coleman 1990, seed 000): the
fundamental against the disk radius and inertia, and Sheth & Craig's lumped model.

Used by :mod:`.craig1990` (its :class:`~.craig1990.Context`); every number from the flexsym API.
"""
from __future__ import annotations

import numpy as np

from .. import plots
from .tables import _g, _hz, _table  # noqa: E402


# -- 7. parameter sweeps ------------------------------------------------------------------------
def section_sweeps(c):
    """Section 7: the fundamental against R and J."""
    m, p = c.exact, c.p
    cant = getattr(c, "lam_cantilever", None)
    f_cant = _hz(m, (cant if cant is not None else m.zeros("theta", 1, p).real)[0], p)[0]
    s = "## 7. Fundamental frequency vs disk radius and inertia\n\n"
    units = m.parameter_units()
    sweeps = {"R": (np.linspace(0.5, 30.0, 40), f"disk radius R [{units.get('R') or '-'}]",
                    "fundamental_vs_R.png", False),
              "J": (np.logspace(-2, 2, 40), f"disk inertia J [{units.get('J') or '-'}]",
                    "fundamental_vs_J.png", True)}
    for name, (vals, label, png, logx) in sweeps.items():
        c.progress(f"  sweep {name}: {len(vals)} points")
        f = np.empty(len(vals))
        for i, v in enumerate(vals):
            pv = m.params({name: float(v)})
            f[i] = _hz(m, m.eigenvalues(1, pv), pv)[0]
        fig, ax = plots.figure(size=(8, 4.2))
        (ax.semilogx if logx else ax.plot)(vals, f, "o-", ms=3, label="first system frequency")
        ax.axhline(f_cant, color="k", ls="--", label=f"cantilever fundamental ({f_cant:.4g} Hz)")
        ax.axvline(p[list(m.parameter_names).index(name)], color="gray", ls=":",
                   label=f"Appendix A {name}")
        ax.set(xlabel=label, ylabel="first system frequency f₁ [Hz]",
               title=f"Fundamental frequency vs {name}")
        plots.log_ticks(ax, "x")
        plots.legend(ax)
        plots.save(fig, c.out / png)
        idx = np.unique(np.r_[0, np.arange(0, len(vals), 8), len(vals) - 1])
        s += f"![{name}]({png})\n\n" + _table([label, "first system frequency (Hz)",
                                               "ratio to cantilever"],
                                              [[vals[i], f[i], f[i] / f_cant] for i in idx]) + "\n"
    s += (f"Cantilever fundamental (clamped beam, independent of R and J): {_g(f_cant)} Hz. "
          "The pinned system frequency is always above it and tends to it as J → ∞.\n")
    return s


def section_lumped(c):
    """Sheth & Craig's lumped model, built from rigid_link components (lumped_beam)."""
    import scipy.linalg as sla
    lumped = c.model("lumped", assumptions={"lumped_beam": True},
                          progress=c.progress)
    P = lumped.resolve_parameters()
    Mn, Kn = lumped.ritz(lumped.params(P))[:2]
    fixed = np.sqrt(sla.eigh(Kn[1:, 1:], Mn[1:, 1:], eigvals_only=True))
    free = np.sqrt(np.abs(sla.eigh(Kn, Mn, eigvals_only=True)))[1:]
    cant = c.exact.zeros("theta", 2, c.p).real
    w_cant = c.exact.omega(cant, c.p)
    w_sys = c.exact.omega(c.lam_exact[:2], c.p)
    rows = [[i + 1, fixed[i], w_cant[i], fixed[i] / w_cant[i] - 1, free[i], w_sys[i],
             free[i] / w_sys[i] - 1] for i in range(2)]
    s = "## 8. Lumped model (disk + extension a + 2 rigid links + 2 torsion springs)\n\n"
    s += (f"Links from the parameter set (a = {_g(P['a'])}, L₁ = {_g(P['L_1'])}, "
          f"L₂ = {_g(P['L_2'])}; centres of mass at mid-link), equations by Lagrange on the "
          "rigid_link components (assumption `lumped_beam`).\n\n")
    s += _table(["mode", "disk fixed ω (rad/s)", "exact cantilever ω", "rel. diff.",
                 "free disk ω (rad/s)", "exact system ω", "rel. diff."], rows)
    s += ("\nThe model is fitted to the clamped beam: it keeps the first two cantilever "
          "frequencies; on the free disk it only approximates the system modes.\n")
    return s


SECTIONS = [("parameter sweeps", section_sweeps), ("lumped model", section_lumped)]
