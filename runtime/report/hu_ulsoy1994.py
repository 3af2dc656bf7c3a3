"""Report sections of the constrained rigid–flexible arm family (seed 003, Hu & Ulsoy 1994;
issue 12): the model and its parameters, the convergence index of the approximating
functions, the paper's run, conservation and constraint drift, the axial-force terms under
heavy contact, the linearised modes and the rotating-cantilever check. Every number is
computed here from the generated large-motion model (:mod:`flexsym.runtime.motion`).
"""
from __future__ import annotations

import tomllib

import numpy as np

from ..motion import BAUMGARTE, Motion
from ..motion_cli import outputs as run_outputs
from ..motion_linear import linearize, modes
from ..motion_plots import plot_run
from ..motion_run import simulate
from ..motion_studies import STUDY_TOL, convergence_index, family_label
from .. import plots
from .context import BaseContext
from .tables import _g, _table

ETAS = (0.0, 0.25, 0.5, 0.75, 1.0)
RUN_END = 1.0           # s: the paper's run (the bang-bang torque and 0.5 s of free motion)
LONG_RUN = 10.0         # s: conservation and constraint drift
PRESS = -40.0           # N·m on the elevation joint: heavy contact


class Context(BaseContext):
    """The arm's context: its galerkin model, the parameter vector, the paper's maneuver."""
    PREAMBLE = ("Source: Hu & Ulsoy, *Dynamic modeling of constrained flexible robot arms for "
                "controller design*, ASME J. Dyn. Sys. Meas. Control 116 (1994) (seed 003). "
                "Symbols: φ base angle, θ elevation [rad]; v, w the flexible member's tip "
                "deflections along the body y (vertical plane) and z (horizontal) axes [m]; "
                "λ the contact force [N] (the Lagrange multiplier of the tip-on-plane "
                "constraint g(q) = 0); η the weight of the clamped–hinged functions in the "
                "weighted family (1 − η)·CF + η·CH; Jₙ the convergence index (eq. 4.1); "
                "τ_φ, τ_θ joint torques [N·m]; γ = Ω√(ρAL⁴/EI).")

    def __init__(self, config_name, out_dir, progress):
        super().__init__(config_name, out_dir, progress)
        self.arm = self.model("galerkin", backend="casadi")
        self.values = self.arm.resolve_parameters(None, {})
        self.p = self.arm.params(self.values)
        self.inputs = [i["name"] for i in self.arm.meta["motion"]["inputs"]]
        man = next(iter(self.arm.meta["maneuvers"].values()))
        self.man = man
        self.segments = [(a, b, {self.inputs.index(man["input"]): u})
                         for a, b, u in man["segments"]]
        self.t = np.linspace(0.0, RUN_END, 401)
        motion = self.arm.meta["motion"]
        self.joints = [q["name"] for q in motion["coordinates"] if q["kind"] == "joint"]

    def role(self, ctype, role):
        """The parameter a component of type ``ctype`` holds in ``role`` (metadata), or None."""
        return next((comp["params"][role] for comp in
                     self.arm.meta["motion"]["components"].values()
                     if comp["type"] == ctype and role in comp["params"]), None)

    def output_of(self, kind):
        """The output of a kind (``tip_deflection_w``, ...)."""
        return next(o["name"] for o in self.arm.meta["motion"]["outputs"] if o["kind"] == kind)


def _params(c) -> str:
    sets = c.arm.meta["parameter_sets"][c.arm.default_set]
    rows = [[k, _g(v), sets["units"].get(k) or "—"] for k, v in sets["values"].items()]
    motion = c.arm.meta["motion"]
    dirs = ", ".join(f"{d}: {info['n']} functions ({info['family']})"
                     for d, info in motion["directions"].items())
    return ("## 1. Model and parameters\n\n"
            "Lagrange's equations M(q) q̈ + h(q, q̇) = Q u + Gᵀλ of the joints, the rigid member "
            "and the flexible member (second order in the deflection: Coriolis, centrifugal, "
            "gravity and the foreshortening that carries the axial-force effects), with the "
            "tip on the plane g(q) = n·r_tip + h = 0. Solved as an index-1 DAE by IDAS after "
            f"Baumgarte's stabilisation g̈ + 2αġ + β²g = 0 (α = {BAUMGARTE[0]:g}, β = "
            f"{BAUMGARTE[1]:g} 1/s), z = (q̈, λ); initial conditions computed (static "
            "equilibrium on the plane, θ solved from g = 0); the free arm as an ODE by "
            f"cvodes. Coordinates: {', '.join(c['name'] for c in motion['coordinates'])}; "
            f"{dirs}. The paper prints no parameter values: the laboratory set below "
            "(aluminium, documented in the configuration) is ours.\n\n"
            + _table(["parameter", "value", "unit"], rows))


def _convergence(c) -> str:
    weighted = [("weighted", e) for e in ETAS]
    fig, axes = plots.figure(1, 2, size=(11, 4.2), sharey=True)
    text = ("## 2. Convergence index Jₙ\n\n"
            f"The paper's run (τ_θ = 0; τ_φ segments {c.man['segments']} [s, s, N·m]), "
            f"0 ≤ t ≤ {RUN_END:g} s (rtol {STUDY_TOL[0]:g}). Jₙ(v): n functions of the family "
            "in v, the configured functions (4) in w; Jₙ(w) alike. η = 0 is the clamped–free "
            "family, η = 1 the clamped–hinged one; the axially loaded family is the beam "
            "under a compressive end load (n = NL²/EI from [methods.galerkin] load_ratio; "
            "hinged end in v, free end in w). A family whose every function has ψ(1) = 0 "
            "(clamped–hinged in v, the hinged loaded family) keeps the body-frame tip "
            "deflection at 0 by construction: Jₙ is undefined (—).\n\n")
    tables = {}
    for ax, d in zip(axes, ("v", "w")):
        choices = weighted + ["axially_loaded"]
        table, _runs = convergence_index(c.arm, c.p, c.segments, c.t, choices, d,
                                         progress=c.progress)
        tables[d] = table
        rows = [[lab, *vals, "yes" if np.all(np.diff(vals) < 0) else
                 ("—" if np.isnan(vals).any() else "no")] for lab, vals in table.items()]
        text += (f"Jₙ({d}):\n\n" + _table(["functions", "J₁", "J₂", "J₃", "decreasing"], rows)
                 + "\n")
        for k in range(3):
            ax.semilogy(ETAS, [table[family_label(w)][k] for w in weighted], "o-",
                        color=f"C{k}", label=f"n = {k + 1}, weighted")
            ax.axhline(table["axially_loaded"][k], ls=":", color=f"C{k}",
                       label=f"n = {k + 1}, axially loaded")
        ax.set_xlabel("η, weight of clamped–hinged [-]")
        ax.set_title(f"Jₙ({d}) of the tip deflection {d}(L)")
    for ax in axes:
        ax.set_ylabel("Jₙ vs the 4-function model [-]")
    plots.legend(axes[1])
    fig.suptitle("Convergence index of the approximating functions (seed 003 eq. 4.1)")
    plots.save(fig, c.out / "convergence_index.png")
    lam = {e: _cantilever_root(c, "w", e) for e in (0.0, 0.5)}
    worse = [f"{d}: {lab}" for d, tab in tables.items() for lab, vals in tab.items()
             if not np.isnan(vals).any() and not np.all(np.diff(vals) < 0)]
    verdict = ("Jₙ decreases with n for every family in both directions (where defined)."
               if not worse else "Jₙ does not decrease for " + ", ".join(worse) + ".")
    return text + (
        f"{verdict} The weighted family is a poor basis for the free tip in w: the "
        "Rayleigh–Ritz root λ₁ of the plain cantilever with its 4 functions is "
        f"{lam[0.5]:.4f} at η = 0.5 ({lam[0.0]:.4f} at η = 0; exact 1.8751), so there the "
        "4-function reference is itself far from converged and Jₙ(w) measures the distance "
        "to an unconverged model, which grows with the run's length as phase errors "
        "accumulate.\n\n![convergence index](convergence_index.png)\n")


def _cantilever_root(c, d, eta):
    """λ₁ of a plain cantilever (ρA, EI, no arm) by Rayleigh–Ritz on the sampled functions."""
    from scipy.linalg import eigh
    fam = c.arm.meta["motion"]["families"][d]
    a, b = fam["clamped_free"], fam["clamped_hinged"]
    wq = np.asarray(a["weights"])
    psi = (1 - eta) * np.asarray(a["psi"]) + eta * np.asarray(b["psi"])
    dd = (1 - eta) * np.asarray(a["ddpsi"]) + eta * np.asarray(b["ddpsi"])
    return float(eigh((dd * wq) @ dd.T, (psi * wq) @ psi.T, eigvals_only=True)[0] ** 0.25)


def _run(c) -> str:
    mo = Motion(c.arm)
    r = simulate(mo, c.t, c.p, c.segments)
    series = run_outputs(c.arm, r)
    plot_run(c.out / "run.png", c.arm, r, series,
             f"{c.config}: the paper's run ({', '.join(family_label(f) for f in mo.functions.values())})")
    eta = c.values.get(c.role("flexible_member", "weight_v"), 0.0)
    tip_w = c.output_of("tip_deflection_w")
    return ("## 3. The paper's run\n\n"
            f"Functions: v {family_label(mo.functions['v'])} (η from the set: "
            f"{eta:g}), w {family_label(mo.functions['w'])}. "
            f"Contact force {r['lam'].min():.4g} … {r['lam'].max():.4g} N; max |{tip_w}| "
            f"{1e3 * np.abs(series[tip_w]).max():.4g} mm; constraint residual max "
            f"{r['constraint_residual_max']:.2e}; work–energy balance error "
            f"{r['energy_drift']:.2e}.\n\n![run](run.png)\n")


def _drift(c) -> str:
    t = np.linspace(0.0, LONG_RUN, 201)
    free = simulate(Motion(c.arm, constrained=False), t, c.p)
    held = simulate(Motion(c.arm), t, c.p, c.segments)
    rows = [["free arm, unforced (cvodes)", free["energy_drift"], "—",
             np.ptp(free["q"][:, 1])],
            ["on the plane, the paper's torque (IDAS)", held["energy_drift"],
             held["constraint_residual_max"], np.ptp(held["q"][:, 0])]]
    fig, ax = plots.figure(size=(7.5, 3.4))
    for r, lab in ((free, "free arm"), (held, "on the plane")):
        e = r["energy"] - r["energy"][0] - r["work"]
        ax.plot(r["t"], e, label=lab)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("E(t) − E(0) − W(t) [J]")
    ax.set_title(f"work–energy balance over {LONG_RUN:g} s (rtol 1e-9)")
    plots.legend(ax)
    plots.save(fig, c.out / "energy_drift.png")
    return (f"## 4. Conservation and constraint drift ({LONG_RUN:g} s)\n\n"
            "energy drift = max |E(t) − E(0) − ∫uᵀQᵀq̇ dt| / (the largest kinetic or "
            "potential energy exchanged); constraint residual = max |g(q)| on the output "
            "grid.\n\n" + _table(["run", "energy drift", "max |g| [m]", "joint range [rad]"],
                                 rows) + "\n![energy](energy_drift.png)\n")


def _axial(c) -> str:
    drop = c.model("galerkin", backend="casadi", assumptions={"axial_force": False})
    # the pressing torque: the torque input the maneuver does not use (the elevation joint)
    j = next(k for k, i in enumerate(c.arm.meta["motion"]["inputs"])
             if i["kind"] == "torque" and i["name"] != c.man["input"])
    segs = c.segments + [(0.0, RUN_END + 1.0, {j: PRESS})]
    runs = {}
    for lab, model in (("axial-force terms kept", c.arm), ("dropped", drop)):
        r = simulate(Motion(model), c.t, c.p, segs)
        runs[lab] = (r, run_outputs(model, r))
    (r0, s0), (r1, s1) = runs.values()
    plot_run(c.out / "axial_force.png", c.arm, r0, s0,
             f"heavy contact (τ_θ = {PRESS:g} N·m): axial-force terms kept (solid) vs "
             "dropped (dashed)", overlay={"dropped": (r1["t"], s1)}, label="kept")
    rows = []
    for tau in (0.0, PRESS / 4, PRESS / 2, PRESS):
        u0 = np.zeros(len(c.inputs))
        u0[j] = tau
        w = []
        for model in (c.arm, drop):
            M, C, K, info = linearize(Motion(model), c.p, u0)
            w.append(modes(M, C, K)["omega"][:2])
        rows.append([tau, float(info["lam0"][0]), *w[0], *w[1]])
    tip_w = c.output_of("tip_deflection_w")
    dw = np.abs(s0[tip_w] - s1[tip_w]).max()
    return ("## 5. Axial-force terms under heavy contact (§ 5.2)\n\n"
            f"The run of § 3 with the elevation joint pressing the tip on the plane "
            f"(τ_θ = {PRESS:g} N·m): contact force ≈ {r0['lam'].mean():.4g} N. Keeping vs "
            "dropping the foreshortening (assumption axial_force) changes the horizontal tip "
            f"deflection by up to {1e3 * dw:.3g} mm (of {1e3 * np.abs(s0[tip_w]).max():.3g}"
            " mm). Linearised frequencies on the plane vs the pressing torque:\n\n"
            + _table(["τ_θ [N·m]", "λ₀ [N]", "ω₁ kept [rad/s]", "ω₂ kept", "ω₁ dropped",
                      "ω₂ dropped"], rows) + "\n![axial](axial_force.png)\n")


def _modes(c) -> str:
    rows = []
    for lab, mo in (("on the plane", Motion(c.arm)), ("free (no surface)",
                                                       Motion(c.arm, constrained=False))):
        M, C, K, info = linearize(mo, c.p)
        res = modes(M, C, K)
        rows.append([lab, *[w / 2 / np.pi for w in res["omega"][:5]], res["zero"],
                     res["divergent"]])
    return ("## 6. Linearised modes\n\n"
            "About the static equilibrium (joints held by the torques that balance gravity; "
            "on the plane, the constraint eliminated by a null-space basis of G): the first "
            "frequencies [Hz], and the counts of zero (the free base) and divergent "
            "eigenvalues.\n\n"
            + _table(["model", "f₁", "f₂", "f₃", "f₄", "f₅", "zero", "divergent"], rows))


def _rotating(c) -> str:
    fm = {r: c.role("flexible_member", r) for r in ("modulus", "second_moment_v", "density",
                                                      "area", "length")}
    zero = [c.role("gravity", "acceleration"), c.role("tip_mass", "mass"),
            c.role("rigid_member", "length")] + [q["initial"] for q in
                                                  c.arm.meta["motion"]["coordinates"]
                                                  if q["kind"] == "joint"]
    v = dict(c.values, **{name: 0.0 for name in zero if name})
    p = c.arm.params(v)
    EI = v[fm["modulus"]] * v[fm["second_moment_v"]]
    rA, L = v[fm["density"]] * v[fm["area"]], v[fm["length"]]
    scale = np.sqrt(EI / (rA * L ** 4))
    path = c.arm.folder / "reference.toml"
    ref = tomllib.loads(path.read_text()) if path.exists() else None
    rows, errs = [], []
    for gamma in (0.0, 3.0, 6.0, 9.0, 12.0):
        mo = Motion(c.arm, {"v": "clamped_free", "w": "clamped_free"}, constrained=False,
                    hold={j: (gamma * scale if k == 0 else 0.0)
                          for k, j in enumerate(c.joints)})
        M, C, K, _i = linearize(mo, p)
        w = modes(M, C, K)["omega"] / scale
        rows.append([gamma, *w[:5]])
        if ref and gamma in ref["gamma"]:
            for published in ref["flapwise"][ref["gamma"].index(gamma)]:
                near = min(w, key=lambda x: abs(x - published))
                errs.append([gamma, published, near, (near - published) / published])
    text = ("## 7. Rotating-cantilever check\n\n"
            "The base spinning steadily at Ω = γ√(EI_z/ρAL⁴) (the joints held), the arm "
            "horizontal, g = 0, no tip mass, no rigid member: the flexible member's "
            "frequencies ω√(ρAL⁴/EI_z) with 4 clamped–free functions per direction (v is "
            "flapwise, w bends in the plane of rotation; both scaled by EI_z).\n\n"
            + _table(["γ", "ω̄₁", "ω̄₂", "ω̄₃", "ω̄₄", "ω̄₅"], rows))
    if errs:
        text += (f"\nAgainst the published flapwise values ({ref['source']}; 4 functions "
                 "converge slowly under axial load — the axial-force report has the rates):"
                 "\n\n" + _table(["γ", "published", "4 functions", "relative error"], errs))
    return text


SECTIONS = [("1. Model and parameters", _params), ("2. Convergence index", _convergence),
            ("3. The paper's run", _run), ("4. Conservation and drift", _drift),
            ("5. Axial-force terms", _axial), ("6. Linearised modes", _modes),
            ("7. Rotating-cantilever check", _rotating)]
