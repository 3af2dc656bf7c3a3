"""What the controller verbs print, plot and write: human summaries, PNGs, the tuned TOML."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .closed_loop import closed_loop, flexible_damping, ise, poles_json
from .controllers import Controller
from .requirements import Requirements, assess


def summary(plant, real, traj, req: Requirements | None = None) -> dict:
    """Closed-loop figures of a simulated slew: poles, stability, damping, ISE, margins."""
    cl = closed_loop(plant, real)
    return {"closed_loop_poles": poles_json(cl),
            "stable": cl.stable, "spectral_radius": float(np.max(np.abs(cl.poles))),
            "flexible_damping": flexible_damping(plant, cl, 2),
            "ise_tip": ise(plant, traj), "u_peak": float(np.max(np.abs(traj.u))),
            "margins": assess(plant, real, req or Requirements())}


def margin_line(m) -> str:
    gm = "inf" if m["gain_margin_db"] is None else f"{m['gain_margin_db']:.2f}"
    pm = "inf" if m["phase_margin_deg"] is None else f"{m['phase_margin_deg']:.1f}"
    z = "-" if m["zeta_min"] is None else f"{m['zeta_min']:.4f} at {m['w_zeta_min']:.4g} rad/s"
    return (f"margins: min|1+L| {m['min_return_difference']:.4f} at "
            f"{m['w_min_return_difference']:.4g} rad/s, gain {gm} dB, phase {pm} deg; "
            f"min damping below the bandwidth {z}; decay {m['decay']:.4g} 1/s")


def print_closed_loop(s):
    print(f"controller {s['controller']} ({s['kind']}), Ts = {s['sample_time']:g} s, "
          f"u_max = {s['u_max']}")
    print("gains: " + ", ".join(f"{k} = {v:.6g}" for k, v in s["gains"].items()))
    r = s["reference"]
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
    print(f"tip ISE {s['ise_tip']:.9g} (length²·s), peak torque {s['u_peak']:.6g}, "
          f"saturated {100 * s['saturated_fraction']:.1f} % of samples")


def print_tune(out):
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
    if ctrl.outputs:
        lines.append("outputs = [" + ", ".join(f'"{o}"' for o in ctrl.outputs) + "]")
    if ctrl.tune:
        lines.append("tune = [" + ", ".join(f'"{t}"' for t in ctrl.tune) + "]")
    lines.append("\n[gains]")
    lines += [f"{k} = {float(v)!r}" for k, v in gains.items()]
    if ctrl.options:
        lines.append("\n[options]")
        lines += [f"{k} = {float(v)!r}" for k, v in ctrl.options.items()]
    lines.append("\n[reference]          # the slew tuned for: closed-loop and export-c use it")
    lines.append(f'profile = "{reference["profile"]}"')
    lines += [f"{k} = {float(reference[k])!r}" for k in ("amplitude", "move_time", "horizon")]
    tmp = Path(str(path) + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def plot_slews(path, P, series, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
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
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_poles(path, cl0, cl1):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k", lw=0.6)
    ax.plot(cl0.poles.real, cl0.poles.imag, "x", label="initial")
    ax.plot(cl1.poles.real, cl1.poles.imag, "o", mfc="none", label="tuned")
    ax.set_aspect("equal")
    ax.legend()
    ax.set_title("closed-loop poles (z)")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
