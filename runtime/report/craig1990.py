"""Report sections of the hub–beam family (Craig, Mattice & Coleman 1990, seed 000).

Every number is computed here from the flexsym API; nothing published is typed in. The only
external numbers are the printed Appendix C matrices, the configuration's reference data
(``reference = ...`` in its TOML, copied into generated/<name>/reference.toml); that column is
skipped when the configuration has none.
"""
from __future__ import annotations

import numpy as np

from .. import plots
from .context import BaseContext  # noqa: E402
from .tables import _g, _hz, _rate, _table, load_reference_matrices  # noqa: E402


# -- formatting helpers -------------------------------------------------------------------------
def paper_convention(M, K, B, halved=(2, 3)):
    """Rows of the printed Appendix B A: consistent θ̈ row, q̈ᵢ rows with the coupling halved.

    q̈ᵢ = −(K_ii/M_ii) qᵢ − c M_i0/M_ii θ̈,  c = ½ for i in ``halved`` (the report's slip).
    """
    A = -np.linalg.solve(M, K)
    Bc = np.linalg.solve(M, B).ravel()
    Ah, Bh = A.copy(), Bc.copy()
    for i in range(1, M.shape[0]):
        c = 0.5 if i in halved else 1.0
        Ah[i] = -c * M[i, 0] * A[0] / M[i, i]
        Ah[i, i] -= K[i, i] / M[i, i]
        Bh[i] = -c * M[i, 0] * Bc[0] / M[i, i]
    return Ah, Bh


def _paper_state_order(k):
    """Index permutation from our x = (q, q̇) to the paper's (θ, θ̇, q1, q̇1, ...)."""
    return np.array([j for i in range(k) for j in (i, k + i)])


class Context(BaseContext):
    """The hub–beam report's context: exact model, its parameters and roots."""
    PREAMBLE = ("Source: Craig, Mattice & Coleman (1990), the flexible arm on a motor-driven hub "
                "of the laboratory rig (seed 000). Symbols: λ the beam's dimensionless "
                "wavenumber, ω = λ² √(EI/ρAL⁴) [rad/s]; θ the hub angle [rad], y(L) = (R + L)θ + "
                "w(L) the tip [in]; u the hub torque [lbf·in]; R hub radius, J hub inertia, E, ρ, "
                "d, L the round aluminium beam (US customary units, lbf·in·s).")
    def __init__(self, config_name, out_dir, progress):
        super().__init__(config_name, out_dir, progress)
        self.p = self.exact.params()
        self.k = 4
        self.lam_exact = self.exact.eigenvalues(self.k, self.p)


# -- 1. exact roots ---------------------------------------------------------------------------
def section_exact(c: Context):
    """Section 1: exact roots, cantilever and system frequencies, tip zeros."""
    m, p, k = c.exact, c.p, c.k
    cant = m.zeros("theta", k, p).real
    tipz = m.zeros("tip", k, p)
    c.lam_cantilever = cant
    s = "## 1. Exact roots (Appendix A parameters)\n\n"
    units = m.parameter_units()
    s += "Parameters: " + ", ".join(f"{n} = {_g(v)}" + (f" {units[n]}" if units.get(n) else "")
                                   for n, v in zip(m.parameter_names, p)) + "\n\n"
    rows = []
    fc, fs = _hz(m, cant, p), _hz(m, c.lam_exact, p)
    for i in range(k):
        z = tipz[i] if i < len(tipz) else None
        rows.append([str(i + 1), cant[i], fc[i], c.lam_exact[i], fs[i],
                     _g(z) if z is not None else "—", abs(z) if z is not None else None])
    s += _table(["i", "cantilever λ (zeros of θ/u)", "cantilever Hz", "system λ", "system Hz",
                 "tip zero λ (complex)", "|tip zero λ|"], rows)
    s += ("\nCantilever roots are the zeros of θ/u; system roots are the flexible eigenvalues "
          "of the pinned hub–beam; the tip zeros y(L)/u lie near arg λ = π/4 "
          "(right-half-plane zeros in s: non-minimum phase).\n")
    return s


# -- 2. Appendix B ----------------------------------------------------------------------------
def section_appendix_b(c: Context):
    """Section 2: Appendix B's assumed-mode model in the paper's printed convention."""
    p, n = c.p, 3
    am = c.model("assumed_modes", n)
    M, K, Bq, _ = am.ritz(p)
    M0 = am.ritz(am.params({"R": 1e-12}))[0]
    J = p[list(am.parameter_names).index("J")]
    s = "## 2. Appendix B: three cantilever-mode model\n\n"
    s += f"F1 = M[0,0] − J = {_g(M[0, 0] - J)}\n\n"
    rows = []
    for i in range(1, n + 1):
        F3 = 2 * M0[0, i]
        F2 = 2 * M[0, i] - F3
        rows.append([str(i), F2, F3, M[i, i], K[i, i]])
    s += _table(["i", "F2i (R part of 2M[0,i])", "F3i (2M[0,i] at R→0)", "F4i = M[i,i]",
                 "F5i = K[i,i]"], rows)
    A, B, _, _ = am.state_space(p)
    perm = _paper_state_order(n + 1)
    Ap, Bp = A[np.ix_(perm, perm)], B[perm]
    names = []
    for i in range(n + 1):
        q = "θ" if i == 0 else f"q{i}"
        names += [q, q + "̇"]
    s += "\nState space ẋ = A x + B u, x = (θ, θ̇, q1, q̇1, q2, q̇2, q3, q̇3):\n\n"
    s += _table(["row"] + names + ["B"],
                [[names[r]] + [_g(v) for v in Ap[r]] + [_g(Bp[r, 0])] for r in range(len(perm))])

    # paper convention: q2, q3 rows carry half the rigid–flexible coupling
    Ah, Bh = paper_convention(M, K, Bq)
    Bh = Bh.reshape(-1, 1)
    ev = np.linalg.eigvals(Ah)
    w_h = np.sort(np.sqrt(np.abs(ev.real[np.abs(ev) > 1e-8 * np.max(np.abs(ev))])))
    lam_h = am.lam_from_omega(w_h, p)
    lam_c = am.eigenvalues(n, p)
    s += ("\nThe printed Appendix B A matrix has its q2 and q3 rows built with half the "
          "rigid–flexible coupling of the q1 row (the corresponding B entries are halved too). "
          "The \"paper-convention\" variant below reproduces that (to the printed digits): "
          "q̈ᵢ = −(F5ᵢ/F4ᵢ) qᵢ − c (F2ᵢ+F3ᵢ)/(2F4ᵢ) θ̈ with the consistent θ̈ row and c = ½ for "
          "i = 2, 3 (c = 1 for q1). It no longer derives from a symmetric mass matrix, so it is "
          "not a Ritz model any more: a consistent Ritz "
          "(Rayleigh–Ritz) model can only give eigenvalues at or above the exact ones, and the "
          "inconsistent one can fall below.\n\n")
    s += "B′ (paper order, flexible rows): " + ", ".join(
        f"q̇{i}: {_g(Bh[i, 0])} (consistent {_g(np.linalg.solve(M, Bq)[i, 0])})"
        for i in range(1, n + 1)) + "\n\n"
    rows = []
    for i in range(n):
        lh = lam_h[i] if i < len(lam_h) else None
        rows.append([str(i + 1), c.lam_exact[i], lam_c[i], lam_c[i] - c.lam_exact[i],
                     lh, (lh - c.lam_exact[i]) if lh is not None else None,
                     "below exact" if lh is not None and lh < c.lam_exact[i] else "above exact"])
    s += _table(["i", "exact λ", "consistent 3-mode λ", "consistent − exact",
                 "paper-convention λ", "paper − exact", "paper vs exact"], rows)
    return s


# -- 3. Appendix C ----------------------------------------------------------------------------
def section_appendix_c(c: Context):
    """Section 3: the printed Appendix C matrices' eigenvalues beside our FEM."""
    import scipy.linalg as sla
    p = c.p
    fem = c.model("fem", 6)
    M, K = fem.ritz(p)[:2]
    w2 = np.sort(sla.eigh(K, M, eigvals_only=True))[:7]
    lam_f = fem.lam_from_omega(np.sqrt(np.clip(w2, 0, None)), p)
    ref, note = None, ""
    try:
        ref, note = load_reference_matrices(c.exact.folder)
    except Exception as e:  # bad file: report and skip
        note = f"could not read the reference data: {e!r} — column skipped."
    w2r = lamr = None
    if ref is not None:
        Mr, Kr = ref
        w2r = np.sort(np.real(sla.eigvals(Kr, Mr)))[:7]
        lamr = fem.lam_from_omega(np.sqrt(np.clip(w2r, 0, None)), p)
        note += (f" Printed model size {Mr.shape[0]}×{Mr.shape[0]} (ours {M.shape[0]}×"
                 f"{M.shape[0]}); its smallest ω² is {_g(w2r[0])} rather than 0 because of the "
                 "rounding of the printed entries (λ shown from |ω|, clipped at 0).")
    exact_lam = np.r_[0.0, c.lam_exact, [np.nan] * 2]
    try:
        exact_lam = np.r_[0.0, c.exact.eigenvalues(6, p)]
    except Exception:
        pass
    exact_w2 = c.exact.omega(exact_lam, p) ** 2
    s = "## 3. Appendix C: six-element finite-element model\n\n"
    header = ["mode", "FEM ω² (rad²/s²)", "FEM λ", "exact ω²", "exact λ"]
    if ref is not None:
        header += ["printed App. C ω²", "printed App. C λ"]
    rows = []
    for i in range(7):
        r = [str(i), w2[i], lam_f[i], exact_w2[i], exact_lam[i]]
        if ref is not None:
            r += [w2r[i] if i < len(w2r) else None, lamr[i] if i < len(lamr) else None]
        rows.append(r)
    s += _table(header, rows)
    s += f"\nSource: {note}\n"
    n_cmp = min(6, len(exact_w2) - 1)
    ours = w2[1:n_cmp + 1] / exact_w2[1:n_cmp + 1] - 1
    s += ("\nWhy they differ. Our model is a consistent Hermite-cubic Ritz discretization of the "
          "same energies, so every FEM ω² lies above the exact one (here by "
          f"{_g(ours.min() * 100)} % to {_g(ours.max() * 100)} % for modes 1–{n_cmp}) and the "
          "error falls as h⁴ (section 4). ")
    if ref is not None:
        dev = w2r[1:n_cmp + 1] / exact_w2[1:n_cmp + 1] - 1
        below = [str(i + 1) for i, d in enumerate(dev) if d < 0]
        s += (f"The printed matrices keep only the {Mr.shape[0] - 1} lateral node displacements "
              "(the slopes were condensed out, by a formulation the report does not give); their "
              f"ω² differ from the exact by {_g(dev.min() * 100)} % to {_g(dev.max() * 100)} %"
              + (f", and mode(s) {', '.join(below)} fall *below* the exact value — which no "
                 "consistent Ritz model can do, so they are not a consistent-mass discretization "
                 "of this beam." if below else ".")
              + " We therefore test our FEM by its convergence to the exact roots, not by these "
                "digits.\n")
    return s


# -- 4. convergence -----------------------------------------------------------------------------
def section_convergence(c: Context):
    """Section 4: convergence of every method against the exact roots, with h⁴ reference."""
    p, k, ex = c.p, c.k, c.lam_exact
    fem_ns = [2, 3, 4, 6, 8, 12, 16, 24]
    am_ns = list(range(1, 13))
    fem_err = {}
    for n in fem_ns:
        lam = c.model("fem", n).eigenvalues(k, p)
        fem_err[n] = np.abs(lam - ex) / ex
    am_err = {}
    for n in am_ns:
        kk = min(k, n)
        lam = c.model("assumed_modes", n).eigenvalues(kk, p)
        e = [None] * k
        for i in range(kk):
            e[i] = abs(lam[i] - ex[i]) / ex[i]
        am_err[n] = e
    fig, axs = plots.figure(1, 2, size=(11, 4.6))
    for i in range(k):
        axs[0].loglog(fem_ns, [fem_err[n][i] for n in fem_ns], "o-", label=f"λ{i + 1}")
        nn = [n for n in am_ns if am_err[n][i] is not None]
        axs[1].loglog(nn, [max(am_err[n][i], 1e-17) for n in nn], "s-", label=f"λ{i + 1}")
    # reference slopes through λ1's first error: n⁻⁴ (h⁴, cubic Hermite elements) and, for
    # the assumed modes, the observed rate of λ1 rounded to an integer
    plots.reference_slope(axs[0], fem_ns, fem_err[fem_ns[0]][0], 4,
                          label="reference slope n⁻⁴ (h⁴)")
    am_rate = _rate(am_ns, [am_err[n][0] for n in am_ns])
    seen = [n for n in am_ns if am_err[n][0] is not None and am_err[n][0] > 1e-12]
    if am_rate is not None and round(-am_rate) > 0 and seen:    # through λ1's last point
        plots.reference_slope(axs[1], seen[::-1], am_err[seen[-1]][0], round(-am_rate),
                              label=f"reference slope n{plots.superscript(-round(-am_rate))} "
                                    "(λ1's rate)")
    axs[0].set(title="FEM (Hermite elements)", xlabel="elements n [-]",
               ylabel="relative error of λ [-]")
    axs[1].set(title="Assumed (cantilever) modes", xlabel="modes n [-]",
               ylabel="relative error of λ [-]")
    for a, ticks in zip(axs, (fem_ns, [1, 2, 3, 4, 6, 8, 12])):
        plots.fixed_ticks(a, ticks)
        plots.legend(a)
    fig.suptitle("Convergence of the first roots λ against the exact ones")
    plots.save(fig, c.out / "convergence.png")
    s = "## 4. Convergence of λ1..λ4 (relative error vs exact)\n\n![convergence](convergence.png)\n\n"
    s += "FEM:\n\n" + _table(["n"] + [f"λ{i + 1}" for i in range(k)],
                             [[str(n)] + [_g(fem_err[n][i], 3) for i in range(k)]
                              for n in fem_ns])
    s += "\nObserved rate (slope of log error vs log n, last 3 points above 1e-12): " + ", ".join(
        f"λ{i + 1}: {_g(_rate(fem_ns, [fem_err[n][i] for n in fem_ns]), 3)}"
        for i in range(k)) + "\n\n"
    s += "Assumed modes:\n\n" + _table(["n"] + [f"λ{i + 1}" for i in range(k)],
                                       [[str(n)] + [_g(am_err[n][i], 3) for i in range(k)]
                                        for n in am_ns])
    s += "\nObserved rate (same rule): " + ", ".join(
        f"λ{i + 1}: {_g(_rate(am_ns, [am_err[n][i] for n in am_ns]), 3)}"
        for i in range(k)) + "\n"
    return s


# -- 5. step response ---------------------------------------------------------------------------
def section_step(c: Context):
    """Section 5: step-torque responses by every method."""
    t = np.linspace(0.0, 0.05, 501)
    runs = {
        "system modes, 30 (reference)": c.model("system_modes", 30),
        "assumed modes, 4": c.model("assumed_modes", 4),
        "system modes, 4": c.model("system_modes", 4),
        "FEM, 6 elements": c.model("fem", 6),
    }
    res = {}
    for name, m in runs.items():
        c.progress(f"  step: {name}")
        _, y, _ = m.simulate(1.0, t, params=c.p)
        res[name] = y
    ref = res["system modes, 30 (reference)"]
    fig, axs = plots.figure(2, 1, size=(8, 6.5), sharex=True)
    m4 = runs["assumed modes, 4"]
    ith, itip = m4.outputs.index("theta"), m4.outputs.index("tip")
    for name, y in res.items():
        ls = "-" if "reference" in name else "--"
        axs[0].plot(t * 1e3, y[:, itip], ls, label=name)
        axs[1].plot(t * 1e3, y[:, ith], ls, label=name)
    axs[0].set(ylabel=f"tip y(L) [{m4.output_unit('tip')}]",
               title=f"Unit step torque (1 {m4.input_unit(m4.inputs[0])})")
    axs[1].set(ylabel=f"hub angle θ [{m4.output_unit('theta')}]", xlabel="t [ms]")
    plots.legend(axs[0])
    plots.save(fig, c.out / "step.png")
    early = t <= 0.005 + 1e-12
    rows = []
    for name, y in res.items():
        i = int(np.argmin(y[early, itip]))
        mn = y[early, itip][i]
        rows.append([name, mn, f"{t[early][i] * 1e3:.3g}", "negative" if mn < 0 else "non-negative",
                     float(np.min(y[:, itip])), f"{t[int(np.argmin(y[:, itip]))] * 1e3:.3g}",
                     y[-1, itip], y[-1, ith],
                     np.max(np.abs(y[:, itip] - ref[:, itip])),
                     np.max(np.abs(y[:, ith] - ref[:, ith]))])
    s = "## 5. Step response (unit step torque, t ∈ [0, 0.05] s, 501 points)\n\n![step](step.png)\n\n"
    s += _table(["model", "min tip y, first 5 ms (in)", "at t (ms)", "sign", "min tip y, 0–50 ms",
                 "at t (ms)", "tip y(0.05)",
                 "θ(0.05)", "max |Δtip| vs ref", "max |Δθ| vs ref"], rows)
    s += ("\nA negative early minimum means the tip first moves opposite to the torque "
          "(non-minimum-phase tip response). In the first 5 ms the tip has barely moved (the "
          "bending response has not yet built up), so the early minimum is tiny; the pronounced "
          "opposite-direction dip of the whole window is listed beside it.\n")
    return s


# -- 6. Bode ----------------------------------------------------------------------------------
def section_bode(c: Context):
    """Section 6: frequency responses of θ/u and y(L)/u by every method."""
    w = np.logspace(0, 4, 800)
    models = {"exact": c.exact, "system modes, 4": c.model("system_modes", 4),
              "assumed modes, 4": c.model("assumed_modes", 4), "FEM, 6 elements": c.model("fem", 6)}
    fig, axs = plots.figure(2, 2, size=(11, 6.5), sharex=True)
    rows = []
    ex = c.exact
    u_unit = ex.input_unit(ex.inputs[0])
    for name, m in models.items():
        ls = "-" if name == "exact" else "--"
        db = {}
        for col, out in enumerate(("theta", "tip")):
            h = m.frequency_response(w, output=out, params=c.p)
            db[out] = 20 * np.log10(np.abs(h) + 1e-300)
            plots.bode_axes(axs[0, col], axs[1, col], w, h, name, ls=ls, lw=1)
        rows.append([name] + [db[o][i] for o in ("theta", "tip") for i in (0, 399, 799)])
    for col, (out, sym) in enumerate((("theta", "θ/u"), ("tip", "y(L)/u"))):
        axs[0, col].set(ylabel=f"|{sym}| [dB re 1 {ex.output_unit(out)}/({u_unit})]",
                        title=f"{sym}: magnitude and phase", ylim=(-200, 40))
        axs[1, col].set(ylabel=f"phase of {sym} [deg]", xlabel="ω [rad/s]")
    plots.legend(axs[0, 1])
    fig.suptitle("Frequency response (undamped: the phase jumps by 180° at each pole and zero)")
    plots.save(fig, c.out / "bode.png")
    s = ("## 6. Bode magnitude and phase (ω = 10⁰..10⁴ rad/s, 800 points, undamped)\n\n"
         "![bode](bode.png)\n\n")
    s += _table(["model"] + [f"{o} dB @ {_g(w[i], 4)} rad/s" for o in ("θ/u", "y(L)/u")
                             for i in (0, 399, 799)], rows)
    return s


SECTIONS = [("exact roots", section_exact), ("Appendix B", section_appendix_b),
            ("Appendix C", section_appendix_c), ("convergence", section_convergence),
            ("step response", section_step), ("Bode", section_bode)]
from .craig1990_studies import SECTIONS as STUDY_SECTIONS  # noqa: E402
from .craig1990_rig import SECTIONS as RIG_SECTIONS  # noqa: E402

SECTIONS = SECTIONS + STUDY_SECTIONS + RIG_SECTIONS
