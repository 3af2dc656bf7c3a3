"""Report sections of the rotor – torsion shaft – hub – beam – payload family (Kural & Ozkaya,
seed 001).

Used by :func:`flexsym.runtime.report.write_report`. Every number is computed here from the
flexsym API (exact method, FEM, system modes, sweeps, and the symbolic rigid-beam / lumped-shaft
variants); nothing published is typed in.
"""
from __future__ import annotations

import math

import numpy as np

from .. import plots  # noqa: E402


from .context import BaseContext  # noqa: E402
from .tables import _g, _rate, _table  # noqa: E402
TABLE1_MU = [0.1, 0.2, 0.4, 0.6, 0.8, 1, 2, 5, 10, 15, 20, 25]
SWEEP_BASE = {"R_c": 1000.0, "R_d": 1000.0, "R_e": 0.0, "R_f": 0.0, "r_bar": 0.001}
SWEEP_VALUES = np.logspace(-2, 2, 40)
SWEEP_OTHERS = [0.01, 0.1, 1.0, 10.0]
SWEEP_K = 5


class Context(BaseContext):
    """The driveline report's context: the exact model and, on demand, the rigid-beam variant."""
    PREAMBLE = ("Source: Kural & Ozkaya (2001), rotor – torsion shaft – hub – beam – payload "
                "(seed 001). Symbols: λ the beam wavenumber, η = √β λ² the shaft's, β = R_b/(3 "
                "R_c); the groups R_a … R_f, r̄ are the paper's dimensionless ratios (set "
                "`table2` is given in them: frequencies are then in units of the set's time "
                "scale); μ = J_s/J_D the shaft-to-disk inertia ratio of Table 1.")
    def __init__(self, config_name, out_dir, progress):
        super().__init__(config_name, out_dir, progress)
        self._rigid = None

    def rigid_beam(self):
        """The rigid-beam variant (η = the shaft wavenumber is its λ), generated on demand."""
        if self._rigid is None:
            self._rigid = self.model("exact", assumptions={"rigid_beam": True},
                                       progress=self.progress)
        return self._rigid


# -- 1. Table 2 -----------------------------------------------------------------------------------
def section_table2(c: Context):
    """Section 1: Table 2 eigenvalues of the full model and the rigid-beam roots."""
    k = 6
    g = c.exact.groups("table2")
    p = c.exact.params(set_name="table2")
    lam_ = c.exact.eigenvalues(k, p)
    sb = math.sqrt(g["R_b"] / (3 * g["R_c"]))
    eta = sb * lam_ ** 2
    rb = c.rigid_beam()
    eta_rb = rb.exact_roots(k, rb.params(g))
    c.table2 = (lam_, eta, eta_rb)
    s = "## 1. Table 2: eigenvalues of the full model (set `table2`)\n\n"
    s += "Groups: " + ", ".join(f"{n} = {_g(v)}" for n, v in g.items()) + "\n\n"
    s += f"√β = √(R_b / (3 R_c)) = {_g(sb)}\n\n"
    rows = []
    for i in range(k):
        r = eta_rb[i] if i < len(eta_rb) else None
        rows.append([str(i + 1), lam_[i], eta[i], r,
                     (eta[i] - r) / r if r is not None and r != 0 else None])
    s += _table(["i", "λ (6×6 exact)", "√β λ²", "rigid-beam η (2×2 exact)",
                 "relative difference"], rows)
    s += ("\nThe rigid-beam roots are those of the rigid-beam variant's 2×2 boundary matrix "
          "(assumption `rigid_beam`, generated on demand) with the same groups; its closed form "
          "is eq. (14) (checked in the tests). With the stiff beam of this set the shaft "
          "wavenumber √β λ² of the full model follows them.\n")
    return s


# -- 2. Table 1 -----------------------------------------------------------------------------------
def section_table1(c: Context):
    """Section 2: Table 1, the lumped against the distributed shaft, with the error explained."""
    g = {"R_a": 1.0, "R_b": 1.0, "R_c": 1.0, "R_d": 1.0, "R_e": 0.0, "R_f": 0.0, "r_bar": 0.0}
    rb = c.rigid_beam()
    lm = c.model("lumped", assumptions={"rigid_beam": True, "lumped_shaft": True},
                      progress=c.progress)
    exact1, lumped = [], []
    for mu in TABLE1_MU:
        P = rb.resolve_parameters(overrides=g)
        P["rho_B"] = 3e-9                           # a very light rigid arm
        P["J_H"] = 1.0 / mu - P["rho_B"] * P["A_B"] / 3.0   # disk J_D = J_s / μ, J_s = 1
        P["J_R"] = 0.0                              # free shaft end
        exact1.append(rb.exact_roots(1, rb.params(P))[0])
        Mn, Kn = lm.ritz(lm.params(P))[:2]
        w2 = np.linalg.eigvals(np.linalg.solve(Mn, Kn))
        w = math.sqrt(float(np.max(w2.real)))
        lumped.append(w * P["L_s"] * math.sqrt(P["rho_s"] / P["G"]))
    exact1, lumped = np.array(exact1), np.array(lumped)
    err = (lumped - exact1) / exact1 * 100
    fig, (ax, ae) = plots.figure(2, 1, sharex=True, size=(8, 6),
                                 gridspec_kw={"height_ratios": [2, 1]})
    ax.semilogx(TABLE1_MU, exact1, "o-", label="distributed shaft (exact η₁)")
    ax.semilogx(TABLE1_MU, lumped, "s--", label="lumped shaft (η̃)")
    ax.axhline(np.pi / 2, color="gray", ls=":", lw=0.8, label="π/2 (clamped–free, μ → 0)")
    ax.set(ylabel="first eigenvalue η [-]",
           title="First torsional eigenvalue: lumped vs distributed shaft")
    plots.legend(ax)
    ae.semilogx(TABLE1_MU, err, "o-", color="C3", label="lumped error")
    ae.axhline(0.0, color="k", lw=0.6)
    ae.set(xlabel="μ = J_s / J_D [-]", ylabel="(η̃ − η₁)/η₁ [%]")
    plots.log_ticks(ae, "x")
    plots.save(fig, c.out / "table1_lumped.png")
    s = "## 2. Table 1: lumped vs distributed shaft\n\n![table1](table1_lumped.png)\n\n"
    s += ("Free shaft end (J_R = 0) carrying a disk J_D at the hub (rigid beam with a very light "
          "arm, ρ_B = 3·10⁻⁹); exact η₁ from the distributed shaft (first root of the "
          "rigid-beam 2×2 boundary matrix), η̃ = ω L_s √(ρ_s/G) from the lumped spring–inertia "
          "model (assumption `lumped_shaft`, method `lumped`).\n\n")
    s += _table(["μ = J_s/J_D", "exact η₁", "lumped η̃", "error %"],
                [[mu, exact1[i], lumped[i], _g(err[i], 4)] for i, mu in enumerate(TABLE1_MU)])
    mus = np.array(TABLE1_MU, float)
    two_mass = float(np.max(np.abs(lumped ** 2 - (1 + mus))))
    flip = np.flatnonzero(np.sign(err[:-1]) != np.sign(err[1:]))
    cross = ""
    if len(flip):
        k = int(flip[0])          # log-linear interpolation of the sign change
        f = err[k] / (err[k] - err[k + 1])
        cross = f" The two agree near μ ≈ {_g(mus[k] * (mus[k + 1] / mus[k]) ** f, 3)}."
    s += ("\nWhy the lumped error runs from "
          f"{_g(err.min(), 3)} % to {_g(err.max(), 3)} %: the lumped model is two inertias on "
          "one spring (the shaft's J_s at the rotor end, k = G I_s/L_s), so η̃² = 1 + μ "
          f"(here to {_g(two_mass, 2)}). With a heavy disk (μ → 0) the disk holds its end "
          "still and the distributed shaft tends to the clamped–free value π/2 while η̃ → 1 "
          f"(error → 1 − 2/π = {_g(100 * (1 - 2 / math.pi) * -1, 3)} %); with a light disk "
          "(μ → ∞) the distributed shaft tends to the free–free value π while η̃ grows as √μ."
          f"{cross} A lumped shaft is a model of the first mode only where the shaft's own "
          "inertia is small against the disk's.\n")
    return s


# -- 3. sweeps ------------------------------------------------------------------------------------
def section_sweeps(c: Context):
    """Section 3: eigenvalue sweeps over R_a and R_b with MAC tracking (veering)."""
    from ..sweep import sweep
    s = ("## 3. Eigenvalues vs R_a and R_b (R_c = R_d = 1000, r̄ = 0.001, R_e = R_f = 0)\n\n"
         f"First {SWEEP_K} λ over {len(SWEEP_VALUES)} log-spaced points in [10⁻², 10²]; "
         "sorted roots are the markers, the MAC-tracked branches the lines. The minimum MAC "
         "between neighbouring points along each tracked branch is listed: a low value marks "
         "curve veering (modes exchanging shape).\n\n")
    mac_rows = []
    for name, other in (("R_a", "R_b"), ("R_b", "R_a")):
        fig, axs = plots.figure(2, 2, size=(11, 8), sharex=True)
        for ax, ov in zip(axs.ravel(), SWEEP_OTHERS):
            c.progress(f"  sweep {name} with {other} = {ov:g}")
            base = dict(SWEEP_BASE)
            base[other] = float(ov)
            base[name] = 1.0
            res = sweep(c.exact.folder, name, SWEEP_VALUES, base, k=SWEEP_K, jobs=2,
                        progress=False)
            csv = f"sweep_{name}_{other}_{ov:g}.csv"
            res.write_csv(c.out / csv)
            for i in range(SWEEP_K):
                line, = ax.loglog(res.values, res.tracked[:, i], "-", lw=1.2,
                                  label=f"branch {i + 1}")
                ax.loglog(res.values, res.sorted[:, i], ".", ms=3, color=line.get_color())
            ax.set(title=f"{other} = {ov:g}", xlabel=f"{name} [-]", ylabel="λ [-]")
            plots.log_ticks(ax)
            mins = res.mac.min(axis=0)
            where = res.values[np.argmin(res.mac, axis=0)]
            mac_rows.append([f"{name} ({other} = {ov:g})", f"[{csv}]({csv})"]
                            + [f"{mins[i]:.3f} @ {where[i]:.3g}" for i in range(SWEEP_K)])
        handles, labels = axs[0, 0].get_legend_handles_labels()
        fig.suptitle(f"First {SWEEP_K} eigenvalues vs {name} (lines: MAC-tracked branches, "
                     "dots: sorted roots)")
        plots.legend(fig, handles, labels)           # one legend for all panels, off the data
        png = f"sweep_{name}.png"
        plots.save(fig, c.out / png)
        s += f"![{name}]({png})\n\n"
    s += "Minimum MAC along each tracked branch (value @ swept parameter):\n\n"
    s += _table(["sweep", "CSV"] + [f"branch {i + 1}" for i in range(SWEEP_K)], mac_rows)
    return s


# -- 4. FEM cross-check ---------------------------------------------------------------------------
def section_fem(c: Context):
    """Section 4: the FEM of the same energies against the exact roots, with convergence rates."""
    k, ns = 6, [10, 20, 40]
    s = ("## 4. FEM cross-check (n beam Hermite + n shaft linear elements)\n\n")
    fems = {n: c.model("fem", n) for n in ns}
    for set_name in ("figures", "lab"):
        p = c.exact.params(set_name=set_name)
        ex = c.exact.eigenvalues(k, p)
        lf = {n: fems[n].eigenvalues(k, p) for n in ns}
        err = {n: np.abs(lf[n] - ex) / ex for n in ns}
        s += f"### set `{set_name}`\n\n"
        rows = [[f"λ{i + 1}", ex[i]] + [lf[n][i] for n in ns] + [_g(err[n][i], 3) for n in ns]
                + [_g(_rate(ns, [err[n][i] for n in ns]), 3)] for i in range(k)]
        s += _table(["mode", "exact"] + [f"FEM n={n}" for n in ns]
                    + [f"rel. err n={n}" for n in ns] + ["observed rate"], rows)
        problems = c.exact.verify_root_count(ex, p, elements=40)
        s += ("\n`verify_root_count(roots, p, elements=40)`: "
              + ("[] — the FEM finds no root the exact search missed.\n\n" if not problems else
                 "; ".join(str(x) for x in problems) + "\n\n"))
    s += ("Observed rate: slope of log relative error vs log n (points with error > 1e-12).\n")
    return s


# -- 5. mode shapes -------------------------------------------------------------------------------
def section_modes(c: Context):
    """Section 5: system mode shapes (plot)."""
    nflex = 4
    sm = c.model("system_modes", nflex + 1)
    p = sm.params(set_name="figures")
    modes = [m for m in sm.mode_shapes(nflex + 1, p) if m.lam > 0][:nflex]
    xi = np.linspace(0.0, 1.0, 201)
    fig, axs = plots.figure(1, 2, size=(12, 4.5))
    rows = []
    for i, md in enumerate(modes):
        phi = sm.shape(md, xi, p, field="phi")
        y = sm.shape(md, xi, p)
        axs[0].plot(xi, phi, label=f"mode {i + 1}: λ = {md.lam:.4g}")
        axs[1].plot(xi, y, label=f"mode {i + 1}: λ = {md.lam:.4g}")
        rows.append([str(i + 1), md.lam, md.omega, phi[0], phi[-1], y[-1]])
    axs[0].set(title="shaft twist φ", xlabel="x / L_s [-]",
               ylabel="φ, unit modal mass [-]")
    axs[1].set(title="beam inertial displacement y", xlabel="x / L_B [-]",
               ylabel="y, unit modal mass [-]")
    plots.legend(axs[1])
    fig.suptitle("System mode shapes (set figures, first 4 flexible modes)")
    plots.save(fig, c.out / "mode_shapes.png")
    s = ("## 5. Mode shapes (set `figures`, first 4 flexible modes, unit modal mass)\n\n"
         "![modes](mode_shapes.png)\n\n")
    s += _table(["mode", "λ", "ω", "φ(0) (rotor)", "φ(L_s) (hub)", "y(L_B) (tip)"], rows)
    return s


SECTIONS = [("Table 2", section_table2), ("Table 1", section_table1),
                      ("eigenvalue sweeps", section_sweeps), ("FEM cross-check", section_fem),
                      ("mode shapes", section_modes)]
