"""What the controller verbs print, plot and write: human summaries, PNGs, the tuned TOML."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .closed_loop import closed_loop, flexible_damping, ise, poles_json
from .controllers import Controller
from .requirements import Requirements, assess


def summary(plant, real, traj, req: Requirements | None = None, output=None) -> dict:
    """Closed-loop figures of a simulated slew (or maneuver): poles, stability, damping, ISE
    (of ``output``, default the tip), margins."""
    cl = closed_loop(plant, real)
    return {"closed_loop_poles": poles_json(cl),
            "stable": cl.stable, "spectral_radius": float(np.max(np.abs(cl.poles))),
            "flexible_damping": flexible_damping(plant, cl, 2),
            "ise_tip": ise(plant, traj, output), "ise_output": output or plant.tip or plant.hub,
            "u_peak": float(np.max(np.abs(traj.u))),
            "margins": assess(plant, real, req or Requirements())}


def margin_line(m) -> str:
    """One line of margins: min abs(1 + L) and where, gain and phase margins, least damping below
    the bandwidth, decay."""
    gm = "inf" if m["gain_margin_db"] is None else f"{m['gain_margin_db']:.2f}"
    pm = "inf" if m["phase_margin_deg"] is None else f"{m['phase_margin_deg']:.1f}"
    z = "-" if m["zeta_min"] is None else f"{m['zeta_min']:.4f} at {m['w_zeta_min']:.4g} rad/s"
    return (f"margins: min|1+L| {m['min_return_difference']:.4f} at "
            f"{m['w_min_return_difference']:.4g} rad/s, gain {gm} dB, phase {pm} deg; "
            f"min damping below the bandwidth {z}; decay {m['decay']:.4g} 1/s")


def print_closed_loop(s):
    """Human summary of a closed-loop run."""
    print(f"controller {s['controller']} ({s['kind']}), Ts = {s['sample_time']:g} s, "
          f"u_max = {s['u_max']}")
    print("gains: " + ", ".join(f"{k} = {v:.6g}" for k, v in s["gains"].items()))
    r = s["reference"]
    if r["profile"] == "maneuver":
        print(f"excitation: maneuver {r['maneuver']}, horizon {r['horizon']:g} s "
              f"({s['reference_source']})")
    else:
        print(f"reference: {r['profile']} {r['amplitude']:g} rad in {r['move_time']:g} s, "
              f"horizon {r['horizon']:g} s ({s['reference_source']})")
    print(f"stable: {s['stable']} (spectral radius {s['spectral_radius']:.6f}); damping of the "
          f"first flexible modes: {', '.join(f'{z:.4f}' for z in s['flexible_damping'])}")
    print(margin_line(s["margins"]))
    if s["margins"]["violations"]:
        print("  requirements NOT met: " + ", ".join(
            f"{k} by {v:.3g}" for k, v in s["margins"]["violations"].items()))
    if "continuous_poles" in s:
        sp = np.array([complex(*v) for v in s["continuous_poles"]])
        print(f"analog loop (before Tustin): max Re(s) = {sp.real.max():.4f} 1/s")
    print(f"{s['ise_output']} ISE {s['ise_tip']:.9g} (length²·s), peak command "
          f"{s['u_peak']:.6g}, saturated {100 * s['saturated_fraction']:.1f} % of samples")


def print_tune(out):
    """Human summary of a tuning result: status, objective, requirements, gains with bounds and
    which sit on one."""
    ev = out["evaluations"]
    print(f"{out['status']} after {out['iterations']} IPOPT iterations ({out['wall_time']:.2f} s;"
          f" {ev.get('n_call_nlp_f', 0)} objective, {ev.get('n_call_nlp_grad_f', 0)} gradient "
          f"evaluations)")
    print(f"objective {out['objective']}: {out['objective_initial']:.6g} -> "
          f"{out['objective_final']:.6g}; tip ISE {out['ise_tip']:.9g}")
    req = out["requirements"]
    print(f"requirements: min|1+L| >= {req['min_margin']:g}, damping >= {req['min_damping']:g} "
          f"below {req['damping_bandwidth']:.4g} rad/s, decay >= {req['min_decay']:g} 1/s")
    if not out["start_met_requirements"]:
        print("  (no backed-off start met the requirements: IPOPT restored feasibility)")
    for k in out["gains"]:
        lo, hi = out["bounds"].get(k, (None, None))
        rng = f"  [{lo:.4g}, {hi:.4g}]" if lo is not None else ""
        flag = "  ON BOUND" if k in out["on_bounds"] else ""
        print(f"  {k:>10} {out['gains_initial'][k]:>14.6g} -> {out['gains'][k]:.6g}{rng}{flag}")
    for name, ch in zip(out["robust_plants"], out["checks"]):
        print(f"  {name}: stable {ch['stable']} (rho {ch['spectral_radius']:.6f}), "
              f"peak torque {ch['u_peak']:.4g}")
        print("    " + margin_line(ch))
    print("on bounds: " + (", ".join(out["on_bounds"]) or "none"))


def write_toml(path, ctrl: Controller, gains: dict, reference: dict):
    """The tuned controller, with the reference profile it was tuned for."""
    lines = ['# tuned by flexsym tune', f'name = "{ctrl.name}"', f'kind = "{ctrl.kind}"',
             f'time_domain = "{ctrl.time_domain}"', f"sample_time = {ctrl.sample_time!r}"]
    if math.isfinite(ctrl.u_max):
        lines.append(f"u_max = {ctrl.u_max!r}")
    lines.append(f'anti_windup = "{ctrl.anti_windup}"')
    if ctrl.input:
        lines.append(f'input = "{ctrl.input}"')
    if ctrl.outputs:
        lines.append("outputs = [" + ", ".join(f'"{o}"' for o in ctrl.outputs) + "]")
    if ctrl.tune:
        lines.append("tune = [" + ", ".join(f'"{t}"' for t in ctrl.tune) + "]")
    lines.append("\n[gains]")
    lines += [f"{k} = {float(v)!r}" for k, v in gains.items()]
    if ctrl.options:
        lines.append("\n[options]")
        lines += [f"{k} = {float(v)!r}" for k, v in ctrl.options.items()]
    lines.append("\n[reference]          # what it was tuned for: closed-loop and export-c use it")
    lines.append(f'profile = "{reference["profile"]}"')
    if reference["profile"] == "maneuver":
        lines.append(f'maneuver = "{reference["maneuver"]}"')
        lines.append(f"horizon = {float(reference['horizon'])!r}")
    else:
        lines += [f"{k} = {float(reference[k])!r}" for k in ("amplitude", "move_time", "horizon")]
    tmp = Path(str(path) + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def plot_slews(path, P, series, title, outputs=None):
    """Tip, hub and command vs time; ``outputs``: a regulator's fed-back outputs instead."""
    from .. import plots
    if outputs:
        return _plot_regulation(path, P, series, title, outputs)
    fig, axes = plots.figure(3, 1, sharex=True, size=(7, 7))
    for label, tr in series:
        axes[0].plot(tr.t, tr.output(P.tip or P.hub), label=label)
        axes[1].plot(tr.t, tr.output(P.hub), label=label)
        axes[2].step(tr.t, tr.u, where="post", label=label)
    tr = series[0][1]
    axes[0].plot(tr.t, P.y_ref[P.outputs.index(P.tip or P.hub)] * tr.r, "k:", lw=0.8,
                 label="reference")
    axes[1].plot(tr.t, tr.r, "k:", lw=0.8)
    m = P.model
    first = P.tip or P.hub
    for ax, lab in zip(axes, [f"{first} [{m.output_unit(first)}]", f"{P.hub} [rad]",
                              (f"command {', '.join(P.command)} [{m.input_unit(P.command[0])}]"
                               if m.electrical_states else f"torque [{m.unit_of('torque')}]")]):
        ax.set_ylabel(lab)
    plots.legend(axes[0])
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    plots.save(fig, path)


def _plot_regulation(path, P, series, title, outputs):
    from .. import plots
    m = P.model
    fig, axes = plots.figure(len(outputs) + 1, 1, sharex=True,
                             size=(7, 2.4 * len(outputs) + 2.4))
    for label, tr in series:
        for ax, o in zip(axes, outputs):
            ax.plot(tr.t, tr.output(o), label=label)
        axes[-1].step(tr.t, tr.u, where="post", label=label)
    for ax, o in zip(axes, outputs):
        ax.set_ylabel(f"{o} [{m.output_unit(o)}]")
    axes[-1].set_ylabel(f"{P.actuator} [{m.input_unit(P.actuator)}]")
    plots.legend(axes[0])
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    plots.save(fig, path)


def plot_poles(path, cl0, cl1, ts=None):
    """z-plane poles of the initial and tuned loops (:func:`flexsym.runtime.plots.z_poles`)."""
    from ..plots import z_poles
    z_poles(path, {"initial": cl0.poles, "tuned": cl1.poles}, ts=ts)
