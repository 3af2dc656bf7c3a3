"""Report sections of the axial-force family (second-order beam theory; issue 10, BRIEF § E).

For any configuration whose beam declares a steady rate and/or an end load (metadata
``axial``: the parameter names in those roles; generated ``axial_scales``: EI, ρA, L): the
rotating cantilever's frequencies vs the dimensionless rate γ = Ω√(ρAL⁴/EI) for hub-radius
ratios δ = R/L, flapwise and in the plane of rotation, with the FEM / assumed-mode convergence
study; the frequencies of the end-loaded beam vs n = NL²/EI up to buckling, free and hinged
tip; the spin-up response with and without the foreshortening; the static sag under the weight
(assumption ``gravity``) by FEM and assumed modes against the cantilever's closed form. Variants are the configuration's own assumptions, generated on demand. Nothing published
is typed in: every number is computed here.
"""
from __future__ import annotations

import numpy as np

from .. import plots  # noqa: E402

from ..errors import ConfigError  # noqa: E402
from .context import BaseContext  # noqa: E402
from .tables import _g, _rate, _table  # noqa: E402

GAMMAS = np.linspace(0.0, 12.0, 13)
DELTAS = (0.0, 0.5, 1.0)
TABLE_GAMMAS = (0.0, 1.0, 2.0, 3.0, 5.0, 10.0, 12.0)
DIRECTIONS = (("flapwise", True), ("in-plane", False))
FEM_PLOT = 40
FEM_REFERENCE = 120
FEM_STUDY = (4, 8, 16, 32)
AM_STUDY = (3, 6, 9, 12)
K = 3


class Context(BaseContext):
    """The axial-force report's context: the configuration, its scales (EI, ρA, L) and rotating
    variants."""
    PREAMBLE = ("Sources: second-order beam theory as in Kane, Ryan & Banerjee (1987, the "
                "spin-up benchmark) and the axially loaded beam of seed 003 (Hu & Ulsoy 1994, "
                "eqs. 3.3–3.8, (3.4) corrected); published rotating-cantilever tables for "
                "comparison. Symbols: Ω the hub rate [rad/s], γ = Ω√(ρAL⁴/EI), δ = R/L, "
                "ω̄ = ω√(ρAL⁴/EI), λ = √ω̄; N the axial end load (compression positive), "
                "n = NL²/EI; N(x) the axial force along the beam; w the deflection in the "
                "rotating frame [m].")
    def __init__(self, config_name, out_dir, progress):
        super().__init__(config_name, out_dir, progress)
        self._models = {}
        base = self.model("fem", 4)
        self.roles = base.meta.get("axial")
        if not self.roles:
            raise ConfigError(f"{config_name}: its beam declares no rate or end load")

    def variant(self, method, n, **flags):
        """The configuration with assumptions switched (cached)."""
        key = (method, n, tuple(sorted(flags.items())))
        if key not in self._models:
            self._models[key] = self.model(method, n, assumptions=flags or None,
                                           progress=self.progress)
        return self._models[key]

    def scales(self, model, p):
        """EI, ρA, L of the beam at the default set."""
        EI, rhoA, L = np.asarray(model.function("axial_scales")(p).full()).ravel()
        return EI, rhoA, L

    def rotating(self, method, n, flapwise):
        """The configuration generated with the assumptions of a rotating beam (in-plane or
        flapwise)."""
        return self.variant(method, n, centrifugal_stiffening=True, prescribed_hub=True,
                            flapwise=flapwise, end_load=False, pinned_tip=False)

    def rotating_bar(self, model, gamma, delta, k=K):
        """ω̄ = ω√(ρAL⁴/EI) of the first k modes at (γ, δ)."""
        p = model.params()
        EI, rhoA, L = self.scales(model, p)
        s = np.sqrt(EI / (rhoA * L ** 4))
        over = {self.roles["rate"]: gamma * s}
        if self.roles.get("radius"):
            over[self.roles["radius"]] = delta * L
        elif delta:
            raise ConfigError("this configuration has no hub radius (δ = 0 only)")
        return model.natural_frequencies(k, over) / s


def _deltas(c):
    return DELTAS if c.roles.get("radius") else (0.0,)


# -- 1. rotating cantilever vs γ ------------------------------------------------------------
def section_rotating(c: Context):
    """Rotating-cantilever frequencies vs γ for δ = 0, 0.5, 1, flapwise and in-plane."""
    if not c.roles.get("rate"):
        return "## 1. Rotating cantilever\n\nThe beam declares no steady rate.\n"
    s = ("## 1. Rotating cantilever: ω̄ = ω√(ρAL⁴/EI) vs γ = Ω√(ρAL⁴/EI)\n\n"
         "Beam clamped at radius R = δL to a hub turning steadily at Ω (assumptions "
         "`centrifugal_stiffening`, `prescribed_hub`), geometric stiffness of the centrifugal "
         "force N(x) = ρAΩ²∫ₓᴸ(R + s)ds; in the plane of rotation also the softening −ρAΩ²w "
         f"(`flapwise = false`). FEM, {FEM_PLOT} Hermite elements (the exact method does not "
         "apply: N varies along x).\n\n")
    fig, axs = plots.figure(1, 2, size=(11, 4.5), sharey=True)
    rows = []
    for ax, (label, flap) in zip(axs, DIRECTIONS):
        fem = c.rotating("fem", FEM_PLOT, flap)
        for delta in _deltas(c):
            c.progress(f"  {label}, δ = {delta:g}")
            lam = np.array([c.rotating_bar(fem, g, delta) for g in GAMMAS])
            for i in range(K):
                ax.plot(GAMMAS, lam[:, i], ["-", "--", ":"][i], color=f"C{_deltas(c).index(delta)}",
                        label=f"δ = {delta:g}" if i == 0 else None)
        ax.set(title=label, xlabel="γ = Ω√(ρAL⁴/EI) [-]", ylabel="ω̄ = ω√(ρAL⁴/EI) [-]")
        for g in TABLE_GAMMAS:
            rows.append([label, g] + list(c.rotating_bar(fem, g, 0.0)))
    plots.legend(axs[1])
    fig.suptitle("Rotating cantilever: first three frequencies (modes 1–3: solid, dashed, dotted)")
    plots.save(fig, c.out / "rotating_frequencies.png")
    s += "![rotating](rotating_frequencies.png)\n\nδ = 0:\n\n"
    s += _table(["bending", "γ"] + [f"ω̄{i + 1}" for i in range(K)], rows)
    s += ("\nIn the plane of rotation ω̄² = ω̄²_flap − γ² mode by mode (the softening shifts "
          "K by −ρAΩ² M): max |ω̄²_in − (ω̄²_flap − γ²)|/ω̄²_in over the table = "
          f"{_g(_relation_gap(rows), 3)}.\n")
    return s


def _relation_gap(rows):
    flap = {r[1]: np.array(r[2:]) for r in rows if r[0] == "flapwise"}
    inpl = {r[1]: np.array(r[2:]) for r in rows if r[0] == "in-plane"}
    return max(float(np.max(np.abs(inpl[g] ** 2 - (flap[g] ** 2 - g * g)) / inpl[g] ** 2))
               for g in flap)


# -- 2. convergence -------------------------------------------------------------------------
def section_convergence(c: Context):
    """FEM and assumed-mode convergence under axial load, with rates."""
    if not c.roles.get("rate"):
        return ""
    cases = [(12.0, _deltas(c)[-1]), (5.0, 0.0)]
    s = ("## 2. Convergence: FEM and cantilever assumed modes under centrifugal stiffening\n\n"
         f"Relative error of ω̄₁..₃ against FEM with {FEM_REFERENCE} elements; observed rate = "
         "slope of log error vs log n (last three points above 1e-12). Hermite elements "
         "converge like h⁴ in frequency; cantilever modes, which do not satisfy the loaded "
         "tip's natural condition and carry no axial-force information, converge slowly.\n\n")
    for label, flap in DIRECTIONS:
        ref_model = c.rotating("fem", FEM_REFERENCE, flap)
        for gamma, delta in cases:
            ref = c.rotating_bar(ref_model, gamma, delta)
            rows = []
            for method, ns in (("fem", FEM_STUDY), ("assumed_modes", AM_STUDY)):
                err = np.array([np.abs(c.rotating_bar(c.rotating(method, n, flap), gamma, delta)
                                       / ref - 1) for n in ns])
                for i in range(K):
                    rows.append([method, f"ω̄{i + 1} = {_g(ref[i], 7)}"]
                                + [_g(e, 3) for e in err[:, i]]
                                + [_g(_rate(ns, err[:, i]), 3)])
            s += f"### {label}, γ = {gamma:g}, δ = {delta:g}\n\n"
            s += _table(["method", "mode", "n₁", "n₂", "n₃", "n₄", "rate"], rows)
            s += f"\n(n = {FEM_STUDY} elements for FEM, {AM_STUDY} modes for assumed modes.)\n\n"
    return s


# -- 3. end load ----------------------------------------------------------------------------
def _critical_loads():
    """n_cr: free tip π²/4 (sin of the buckled cantilever), hinged tip (tan x = x)²."""
    from scipy.optimize import brentq
    return {"free": np.pi ** 2 / 4,
            "hinged": brentq(lambda z: np.sin(z) - z * np.cos(z), 4.0, 4.6, xtol=1e-14) ** 2}


def section_end_load(c: Context):
    """Frequencies vs end load to buckling, free and hinged tip."""
    if not c.roles.get("end_load"):
        return "## 3. End load\n\nThe beam declares no end load.\n"
    s = ("## 3. Frequencies vs a dead axial end load n = NL²/EI (compression positive)\n\n"
         "Exact solution (constant N: wavenumbers δ² = n/2 + √(n²/4 + λ⁴), "
         "ε² = −n/2 + √(n²/4 + λ⁴)), clamped root, free or hinged tip (`pinned_tip`). λ₁ → 0 "
         "at buckling; the buckling load is estimated by extrapolating λ₁⁴, linear in n there, "
         "to zero.\n\n")
    ncr = _critical_loads()
    fig, axs = plots.figure(1, 2, size=(11, 4.5))
    rows = []
    for ax, tip in zip(axs, ("free", "hinged")):
        m = c.variant("exact", None, end_load=True, centrifugal_stiffening=False,
                      prescribed_hub=True, pinned_tip=tip == "hinged")
        p = m.params()
        EI, rhoA, L = c.scales(m, p)
        ns = np.concatenate([np.linspace(-10.0, 0.95 * ncr[tip], 50),
                             ncr[tip] * (1 - np.logspace(-1.3, -3.5, 12))])
        lam = np.array([m.eigenvalues(K, {c.roles["end_load"]: n * EI / L ** 2}) for n in ns])
        for i in range(K):
            ax.plot(ns, lam[:, i], label=f"λ{i + 1}")
        ax.axvline(ncr[tip], color="k", lw=0.8, ls=":", label="n_cr (buckling)")
        ax.set(title=f"{tip} tip", xlabel="end load n = NL²/EI [-]", ylabel="λ [-]")
        plots.legend(ax)
        near = ns[-2:], lam[-2:, 0] ** 4
        est = near[0][0] - near[1][0] * (near[0][1] - near[0][0]) / (near[1][1] - near[1][0])
        slope = (m.eigenvalues(1, {c.roles["end_load"]: 1e-3 * EI / L ** 2})[0] ** 4
                 - m.eigenvalues(1, {c.roles["end_load"]: -1e-3 * EI / L ** 2})[0] ** 4) / 2e-3
        rows.append([tip, ncr[tip], est, _g(est / ncr[tip] - 1, 3), lam[0, 0], slope])
    fig.suptitle("Frequencies vs a dead axial end load (compression positive)")
    plots.save(fig, c.out / "end_load.png")
    s += "![end load](end_load.png)\n\n"
    s += _table(["tip", "n_cr (theory)", "n_cr (λ₁⁴ → 0)", "rel. diff", "λ₁ at n = −10",
                 "dλ₁⁴/dn at n = 0"], rows)
    return s


# -- 4. spin-up ------------------------------------------------------------------------------
SPINUP_RATE, SPINUP_PERIOD, SPINUP_HORIZON, SPINUP_MODES = 6.0, 15.0, 30.0, 4


def section_spinup(c: Context):
    """Kane, Ryan & Banerjee's spin-up: θ̇ from 0 to Ω_s in T (prescribed θ̈), the beam's
    stiffness following θ̇(t), with and without the foreshortening (geometric stiffness)."""
    from ..varying import simulate_varying, spinup_profile
    if not c.roles.get("rate"):
        return ""
    rate_dot, rate_ddot = spinup_profile(SPINUP_RATE, SPINUP_PERIOD)
    t = np.linspace(0.0, SPINUP_HORIZON, int(20 * SPINUP_HORIZON) + 1)
    s = ("## 4. Spin-up: tip deflection, stiffened vs first-order model\n\n"
         f"θ̇(t) = (Ω_s/T)(t − (T/2π) sin(2πt/T)) for t < T, Ω_s after; Ω_s = {SPINUP_RATE:g} "
         f"rad/s, T = {SPINUP_PERIOD:g} s; the hub angle prescribed (input θ̈), the beam's "
         f"matrices at Ω = θ̇(t) ({SPINUP_MODES} assumed modes, in-plane; cvodes, the matrices quadratic in Ω). "
         "`first_order_kinematics = true` drops the foreshortening: the softening −ρAθ̇²w is "
         "left alone, and once θ̇ exceeds the first clamped frequency the deflection "
         "diverges.\n\n")
    fig, ax = plots.figure(size=(8, 4.5))
    rows = []
    for label, first in (("stiffened (second order)", False), ("first-order kinematics", True)):
        m = c.variant("assumed_modes", SPINUP_MODES, centrifugal_stiffening=True,
                      prescribed_hub=True, flapwise=False, end_load=False, pinned_tip=False,
                      first_order_kinematics=first)
        c.progress(f"  spin-up, {label}")
        tt, y = simulate_varying(m, t, lambda tau: {c.roles["rate"]: rate_dot(tau)},
                                 lambda tau: [rate_ddot(tau)])
        name = "tip_deflection" if "tip_deflection" in m.outputs \
            else m.outputs[m.meta["sign_output"]]
        tip, c_unit = y[:, m.outputs.index(name)], m.output_unit(name)
        ax.plot(tt, tip, label=label)
        rows.append([label, float(np.abs(tip).max()), float(tip[-1])])
    peak = rows[0][1]
    ax.set_ylim(-3 * peak, 3 * peak)      # the stiffened response's scale; the other leaves it
    ax.set(xlabel="t [s]", ylabel=f"tip deflection w(L), rotating frame [{c_unit}]",
           title=f"Spin-up to Ω_s = {SPINUP_RATE:g} rad/s in T = {SPINUP_PERIOD:g} s")
    plots.legend(ax)
    plots.save(fig, c.out / "spinup.png")
    s += "![spin-up](spinup.png)\n\n"
    s += _table(["model", "max abs w(L)", f"w(L) at t = {SPINUP_HORIZON:g} s"], rows)
    return s


def section_large_motion(c: Context):
    """The spin-up by the large-motion model (derive/motion.py: the hub angle large, the
    deflection to second order): the hub angle prescribed, and a free hub under the torque
    that would spin the rigid arm along the same profile, with and without the
    foreshortening."""
    if "galerkin" not in c.model("fem", 4).meta["methods"] or not c.roles.get("rate"):
        return ""
    import casadi as ca
    from ..motion import Motion
    from ..motion_run import simulate
    from ..varying import spinup_profile
    _rate, rate_ddot = spinup_profile(SPINUP_RATE, SPINUP_PERIOD)
    t = np.linspace(0.0, SPINUP_HORIZON, int(10 * SPINUP_HORIZON) + 1)
    fig, axes = plots.figure(1, 2, size=(11, 4.5), sharey=True)
    rows, peak = [], None
    for ax, prescribed in zip(axes, (True, False)):
        for label, first in (("stiffened (second order)", False),
                             ("first-order kinematics", True)):
            m = c.variant("galerkin", None, centrifugal_stiffening=True,
                          prescribed_hub=prescribed, flapwise=False, end_load=False,
                          pinned_tip=False, first_order_kinematics=first)
            mo = Motion(m)
            p = m.params()
            k = mo.index(next(cd["name"] for cd in m.meta["motion"]["coordinates"]
                              if cd["kind"] == "joint"))
            if prescribed:
                gain = 1.0
            else:     # the rigid arm's inertia about the axis, M_θθ at rest
                e = mo.expressions(p)
                gain = float(ca.Function("M", [e["q"]], [e["M"]])(np.zeros(len(mo.names)))[k, k])
            c.progress(f"  large-motion spin-up, {'prescribed' if prescribed else 'free'} "
                       f"hub, {label}")
            r = simulate(mo, t, p, signal=lambda tau: [gain * rate_ddot(tau)], rtol=1e-8,
                         atol=1e-10)
            names = [o["name"] for o in m.meta["motion"]["outputs"]]
            tip = r["y"][:, names.index("tip_deflection")]
            ax.plot(r["t"], tip, label=label)
            end = r["diverged_at"]
            rows.append(["prescribed θ(t)" if prescribed else f"free hub, τ = {gain:.4g}·θ̈(t)",
                         label, float(np.abs(tip).max()),
                         "diverged (solver stopped) at %.4g s" % end if end else
                         f"{float(r['qd'][-1, k]):.4g}"])
            peak = peak or float(np.abs(tip).max())
        ax.set(xlabel="t [s]", title="hub angle prescribed" if prescribed else
               "free hub under torque")
        ax.set_ylim(-3 * peak, 3 * peak)
    for ax in axes:
        ax.set_ylabel("tip deflection w(L), rotating frame [m]")
    plots.legend(axes[1])
    fig.suptitle("Spin-up, large-motion model (4 clamped–free functions, cvodes)")
    plots.save(fig, c.out / "spinup_large_motion.png")
    return ("## 4b. Spin-up by the large-motion model\n\n"
            "The nonlinear equations (the hub angle large, Coriolis and centrifugal terms of "
            "the deflection kept): the hub angle prescribed along the profile above, and a "
            "free hub driven by the torque J_eff·θ̈(t) with J_eff the rigid arm's inertia "
            "about the axis (M_θθ at rest), with and without the foreshortening.\n\n"
            "![large-motion spin-up](spinup_large_motion.png)\n\n"
            + _table(["hub", "model", "max abs w(L) [m]", "final hub rate [rad/s]"], rows))


# -- 5. static sag under the weight ---------------------------------------------------------
SAG_FEM, SAG_AM, SAG_REFERENCE, SAG_TILT = (1, 2, 4, 8), (2, 3, 4, 6, 8, 12), 120, 30.0


def section_static(c: Context):
    """Static sag under the weight: FEM and assumed modes vs w(L) = qL⁴/(8EI) (beam held
    horizontally), and with an axial component (beam inclined, in tension) against FEM."""
    from ..static import static_response
    g_ax, g_n = c.roles.get("gravity"), c.roles.get("gravity_transverse")
    if not (g_ax and g_n):
        return "## 5. Static sag\n\nThe beam declares no gravity roles.\n"
    flags = dict(gravity=True, centrifugal_stiffening=False, prescribed_hub=True,
                 end_load=False, pinned_tip=False, flapwise=False)
    base = c.variant("fem", SAG_REFERENCE, **flags)
    p = base.params()
    EI, rhoA, L = c.scales(base, p)
    g = float(dict(zip(base.parameter_names, p))[g_n]) or -9.81
    tilt = np.radians(SAG_TILT)
    cases = [("horizontal", {g_ax: 0.0, g_n: g}, g * rhoA * L ** 4 / (8 * EI)),
             (f"inclined {SAG_TILT:g}° (tension)", {g_ax: abs(g) * np.sin(tilt),
                                                    g_n: g * np.cos(tilt)}, None)]
    s = ("## 5. Static sag under the weight (assumption `gravity`)\n\n"
         "K q = F, F = −∂V₁/∂q of the weight's potential V₁ = −∫ρA gₙ y dx (generated "
         "`fem_load_w`, `assumed_modes_load`), the hub held (`prescribed_hub`). Horizontal: "
         "against the closed form w(L) = qL⁴/(8EI), q = ρA gₙ; Hermite elements with consistent "
         "loads are exact at the nodes (errors at rounding, no rate). Inclined, the axial "
         "weight's tension (geometric stiffness) reduces the sag; reference FEM with "
         f"{SAG_REFERENCE} elements. Rate = slope of log error vs log n.\n\n")
    rows = []
    for label, over, closed in cases:
        ref = closed if closed is not None else static_response(
            base, base.params(over))["tip_deflection"]
        rows.append([label, "reference", "closed form" if closed is not None
                     else f"FEM {SAG_REFERENCE}", _g(ref, 9), "", ""])
        for method, ns in (("fem", SAG_FEM), ("assumed_modes", SAG_AM)):
            errs = []
            for n in ns:
                m = c.variant(method, n, **flags)
                errs.append(abs(static_response(m, m.params(over))["tip_deflection"] / ref - 1))
            rate = _rate(ns, errs)
            rows += [[label, method, n, "", _g(e, 3), _g(rate, 3) if i == len(ns) - 1 and
                      rate is not None else ""] for i, (n, e) in enumerate(zip(ns, errs))]
    s += _table(["case", "method", "n", "w(L) [m]", "rel. error", "rate"], rows)
    return s


SECTIONS = [("Rotating cantilever", section_rotating), ("Convergence", section_convergence),
            ("End load", section_end_load), ("Spin-up", section_spinup),
            ("Large-motion spin-up", section_large_motion),
            ("Static sag", section_static)]
