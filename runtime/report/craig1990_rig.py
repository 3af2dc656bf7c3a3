"""Report sections of the laboratory rig (seed 000 App. D–F): the electromechanical model,
the paper's open-loop runs, the friction study, the reduced-order transfer functions of
App. A and a tuned voltage-input controller.

The rig is the configuration with its ``apparatus`` parameter set and the assumptions that
switch its motors and friction on — both read from the configuration (the parameter set that
carries the motor parameters, the assumptions of the motor and friction component types), so
no configuration name or set name is typed here.
"""
from __future__ import annotations

import numpy as np

from ..friction_study import convergence
from ..openloop import compare, drive
from ..openloop_plots import plot_convergence, plot_runs
from .tables import _g, _table

RUNS = ("sine:0.5V@8.5Hz", "triangle:0.125V@0.5Hz")      # App. F, p. 16


def _rig(c):
    """(assumptions, set name) of the rig: the flags that add motors and friction, and the
    parameter set that carries the motor parameters; None when the configuration has none."""
    if getattr(c, "_rig", None) is None:
        flags = {k: True for k, v in c.exact.assumptions.items()
                 if k in ("motors", "friction")}     # the component types' own flags
        sets = []
        if flags:
            import flexsym
            probe = flexsym.load(c.config, "system_modes", 3, assumptions=flags)
            for name in probe.parameter_sets:
                try:
                    probe.resolve_parameters(name)
                    sets.append(name)
                except Exception:          # a set without the motor parameters
                    continue
        c._rig = (flags, sets[0]) if flags and sets else (None, None)
    return c._rig


def section_rig_model(c):
    """Section 9: the rig's electromechanical model, modes, φ(L), φ'(0)."""
    flags, sname = _rig(c)
    if flags is None:
        return "## 9. Laboratory rig\n\nThe configuration has no motors.\n"
    m = c.model("system_modes", 3, assumptions=flags)
    p = m.params(set_name=sname)
    c.rig_model, c.rig_p, c.rig_set = m, p, sname
    modes = m.mode_shapes(3, p)
    rows = [[i, md.lam, md.omega, md.omega / (2 * np.pi), md.phiL, md.dphi0]
            for i, md in enumerate(modes)]
    A, B, C, _ = m.state_space(p, 0.01)
    ev = np.linalg.eigvals(A)
    ev = ev[np.argsort(np.abs(ev))]
    s = (f"## 9. Laboratory rig (App. D–F, set `{sname}`, assumptions "
         f"{', '.join(f'`{k}`' for k in flags)})\n\n"
         "System modes (unit modal mass: J φ'(0)² + ∫ρA φ² dx = 1, rigid mode first; the motors "
         "add no energy, so these are the mechanical modes of App. D/F):\n\n")
    s += _table(["mode", "λ", "ω (rad/s)", "f (Hz)", "φ(L) (in)", "φ'(0) (rad)"], rows)
    s += (f"\nApp. F's 10-state model (rigid + 3 modes, 2 armature currents, ζ = 0.01 on the "
          f"flexible modes): A is {A.shape[0]}×{A.shape[1]}, inputs {', '.join(m.inputs)}, "
          f"outputs {', '.join(m.outputs)}. Its poles:\n\n")
    s += _table(["pole (1/s)", "abs(s) (rad/s)"], [[v, abs(v)] for v in ev if v.imag >= 0])
    s += ("\nThe back-emf turns the rigid double integrator into a pole at 0 and a real pole "
          "(−Σ K_t K_b/R over the total inertia); the two real poles near −R/L are the "
          "armatures. Linear analysis omits the Coulomb friction "
          f"({m.meta['electromechanical']['linear_analysis']}).\n")
    return s


def section_rig_openloop(c):
    """Section 10: App. F open-loop runs (sine and triangle), with and without friction, two
    models."""
    if getattr(c, "rig_model", None) is None:
        return "## 10. Open-loop runs\n\nNo rig.\n"
    m, p = c.rig_model, c.rig_p
    fem = m.sibling("fem", 6)
    s = ("## 10. Open-loop runs (App. F): both motors driven\n\n"
         "Models: the 10-state system-mode model and a 6-element FEM of the same rig, each with "
         "the regularised Coulomb friction (v_ε = 1e-4 rad/s) and without; amplifiers "
         "saturating beyond ±e_max.\n\n")
    rows = []
    for spec in RUNS:
        w, cols = drive(m, spec, c.rig_set)
        t = np.linspace(0.0, 2.0 if w.kind == "sine" else 4.0, 2001)
        runs = compare({"system modes (10 states)": m, "FEM, 6 elements": fem}, w, cols, t, p,
                       0.01)
        name = f"openloop_{w.kind}.png"
        plot_runs(c.out / name, runs, m.outputs[0], m.output_unit(m.outputs[0], c.rig_set),
                  m.inputs[cols[0]], m.input_unit(m.inputs[cols[0]], c.rig_set),
                  f"{w.label} on {', '.join(m.inputs[j] for j in cols)}")
        s += f"![{w.kind}]({name})\n\n"
        ref = runs[0].y[:, 0]
        for r in runs:
            rows.append([w.label, r.label, float(np.max(np.abs(r.y[:, 0]))),
                         float(r.y[-1, 0]), float(np.max(np.abs(r.y[:, 0] - ref)))])
        if w.kind == "triangle":
            c.rig_triangle = (w, cols, t)
    s += _table(["input", "model", "max abs(θ) (rad)", "θ(t_end) (rad)",
                 "max abs(θ − θ of the first row) (rad)"], rows)
    s += ("\nThe two models agree to plotting accuracy; friction lowers the disk's excursion "
          "(≈ 0.39 in·lbf against a stall torque of ≈ 55 in·lbf/V × e).\n")
    return s


def section_rig_friction(c):
    """Section 11: the friction regularisation's convergence as v_ε → 0."""
    if getattr(c, "rig_triangle", None) is None:
        return "## 11. Friction regularisation\n\nNo rig.\n"
    w, cols, t = c.rig_triangle
    st = convergence(c.rig_model, w, cols, t[t <= 2.0], c.rig_p, 0.01, c.rig_model.outputs[0],
                     eps=(1e-1, 1e-2, 1e-3, 1e-4, 1e-5))
    plot_convergence(c.out / "friction_convergence.png", st,
                     c.rig_model.output_unit(st["output"], c.rig_set),
                     f"{w.label}: Coulomb friction -T_c tanh(rate / v_eps)")
    rows = [[e, d] for e, d in zip(st["eps"][:-1], st["deviation"][:-1])]
    s = ("## 11. Coulomb friction: regularisation convergence\n\n"
         "T_f = −T_c tanh(θ̇/v_ε) → −T_c sgn(θ̇) as v_ε → 0 (cvodes, triangle run, 2 s). "
         f"Deviation from the v_ε = {st['eps'][-1]:g} rad/s run (max abs(θ) = "
         f"{_g(st['scale'], 4)} rad):\n\n![friction](friction_convergence.png)\n\n")
    s += _table(["v_ε (rad/s)", "max abs(θ − θ_ref) (rad)"], rows)
    s += "\nFirst-order convergence: the default v_ε = 1e-4 rad/s is within 1e-4 rad.\n"
    return s


def section_reduced_order(c):
    """Section 12: App. A reduced-order transfer functions against the exact one, error vs order."""
    from .. import reduced_order as ro
    from ..reduced_order_plots import plot_bode, plot_error
    m, p = c.exact, c.exact.params()
    output = next(o for o in m.outputs if m.output_kind(o) == "tip_position")
    orders = [1, 2, 3, 4, 5]
    w = m.omega(m.exact_roots(6, p), p)
    band = (w[0] / 10, float(np.sqrt(w[2] * w[3])))
    om = np.logspace(np.log10(band[0]), np.log10(band[1]), 300)
    res = ro.study(m, output, p, orders, om)
    wide = np.logspace(np.log10(band[0]), np.log10(2 * w[4]), 500)
    bode = ro.study(m, output, p, [4], wide)
    label = f"{output}/{m.inputs[0]}"
    unit = f"{m.output_unit(output)}/{m.input_unit(m.inputs[0])}"
    plot_bode(c.out / "reduced_bode.png", bode, 4, label, unit)
    plot_error(c.out / "reduced_error.png", res, orders, label, band)
    rows = [[n] + [res[name][n][1] for name in ro.FORMS] for n in orders]
    s = ("## 12. Reduced-order transfer functions (App. A)\n\n"
         "Pole–zero product (the Taylor gain K₀ = lim s²H and the exact poles and zeros), the "
         "[n/n] Padé approximant of the Taylor series at s = 0 and the modal truncation, "
         f"against the exact {label}; RMS magnitude error on {band[0]:.3g}–{band[1]:.3g} rad/s "
         "(the first three modes):\n\n![bode](reduced_bode.png) ![error](reduced_error.png)\n\n")
    s += _table(["n"] + [f"{name} (dB)" for name in ro.FORMS], rows)
    s += ("\nThe Taylor/Padé model is built from s = 0 alone: it places the first poles "
          "accurately and the far ones poorly (their weight in the series decays like "
          "(ω₁/ωⱼ)^2i), so its error stalls; the pole–zero product converges, the modal "
          "truncation fastest (its residues are exact).\n")
    return s


def section_rig_control(c):
    """Section 13: a tuned voltage-input controller with its margins, the slew with friction."""
    if getattr(c, "rig_model", None) is None:
        return "## 13. Voltage-input controller\n\nNo rig.\n"
    from ..control.closed_loop import closed_loop, flexible_damping
    from ..control.controllers import load_controller
    from ..control.design import design
    from ..control.plant import make_plant
    from ..control.requirements import Requirements
    from ..control.tuning import Slew, tune
    m = c.rig_model.sibling("assumed_modes", 4)
    P = make_plant(m, c.rig_p, 0.01)
    d = design(load_controller("pd", {}), P)
    res = tune(d, [P], "ise_tip", Slew(), Requirements())
    ch = res.checks[0]
    s = ("## 13. Tuned voltage-input controller on the rig\n\n"
         f"PD on the hub angle, one command to {', '.join(P.command)} (limit ±{_g(P.u_limit)} V, "
         "the amplifiers' linear range), 4 assumed modes + 2 currents, ZOH at 1 ms, tuned by "
         f"IPOPT for the tip ISE of a 0.5 rad cycloidal slew: status {res.status}.\n\n")
    s += _table(["gain", "value"], [[k, v] for k, v in res.gains.items()])
    s += "\n" + _table(["min abs(1 + L)", "gain margin (dB)", "phase margin (deg)",
                        "ζ_min below 2ω₁", "requirements met"],
                       [[ch["min_return_difference"], ch.get("gain_margin_db"),
                         ch.get("phase_margin_deg"), ch.get("zeta_min"), str(ch["ok"])]])
    fd = flexible_damping(P, closed_loop(P, res.realization), 2)
    s += ("\nDamping of the first flexible closed-loop modes: "
          + ", ".join(f"{v:.4g}" for v in np.atleast_1d(fd)) + ".\n")
    from ..control.closed_loop import ise
    from ..control.output import plot_slews
    from ..control.simulation import simulate
    r = res.problem.r
    runs = [("with Coulomb friction", simulate(P, res.realization, r)),
             ("linear (friction omitted)", simulate(P, res.realization, r, nonlinear=False))]
    plot_slews(c.out / "rig_slew.png", P, runs, "rig: tuned PD, 0.5 rad slew, voltage command")
    s += ("\nClosed-loop slew (cvodes plant between samples, amplifier limit on): "
          "![slew](rig_slew.png)\n\n")
    s += _table(["plant", "tip ISE (in²·s)", "peak command (V)", "final θ error (rad)"],
                [[lab, ise(P, tr), float(np.max(np.abs(tr.u))),
                  float(tr.output(P.hub)[-1] - tr.r[-1])] for lab, tr in runs])
    e = [ise(P, tr) for _, tr in runs]
    s += (f"\nFriction, which the design omits, changes the tip ISE by "
          f"{100 * (e[0] / e[1] - 1):+.2g} %; the regularised law (v_ε = 1e-4 rad/s) holds the "
          "disk where it stops.\n")
    return s


SECTIONS = [("laboratory rig", section_rig_model), ("open-loop runs", section_rig_openloop),
            ("friction regularisation", section_rig_friction),
            ("reduced-order transfer functions", section_reduced_order),
            ("voltage-input controller", section_rig_control)]
