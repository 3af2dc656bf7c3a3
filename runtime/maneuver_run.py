"""A configuration's maneuver flown with and without a regulator, as engineers look at it:
outputs, modal contributions and the residual vibration after the maneuver (seed 002, Figs. 5–13).

    flexsym simulate CONFIG --maneuver NAME [--controller FILE|NAME] [--method system_modes]
        [--modes N] [--zeta Z] [--after S] [--out FILE.png] [--json]

The plant is the regulator plant of the controller (:func:`.control.plant.make_plant`: the
states its input reaches; a prescribed hub angle is the maneuver itself), sampled exactly (ZOH
by the matrix exponential: the maneuver is piecewise constant with breakpoints on the sample
grid, the command is held) with the discrete controller
(:func:`.control.simulation.simulate_discrete`), once with the loop open (u = 0: the actuator
passive) and once closed. For modal models the tip
deflection is split into its modal contributions φ_n(t) = c_n q_n(t) (c_n: the output row on
mode n), i.e. the modal coordinates of modes normalised to a unit value at that output — the
paper's Yₙ(L) = 1 normalisation; w(L) = Σ φ_n.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigError

MODAL_METHODS = ("system_modes", "assumed_modes")


@dataclass
class ManeuverRun:
    """Open- and closed-loop runs of one maneuver."""
    t: np.ndarray
    t_end: float                 # end of the maneuver [s]
    output: str                  # the residual output (the loop's first)
    open: object                 # control.simulation.Trajectory, u = 0
    closed: object | None        # with the controller
    contributions: dict          # "open"/"closed" -> (len(t), n_modes) φ_n(t); {} if not modal
    gains: dict
    actuator: str
    mode_frequencies: np.ndarray | None = None   # ω_n of the modal coordinates [rad/s]

    def residual(self, which="open"):
        """max |output| once the maneuver is over."""
        tr = self.open if which == "open" else self.closed
        y = tr.output(self.output)
        return float(np.max(np.abs(y[self.t >= self.t_end - 1e-9])))


def run(model, params, maneuver, controller="pma_velocity", zeta=0.0, after=30.0,
        progress=None) -> ManeuverRun:
    """Fly ``maneuver`` with the loop open and closed (``controller``: a rate regulator)."""
    from . import control as C
    from .control.simulation import excitation
    from .control.tuning import Slew
    from .maneuver import profile
    ctrl = C.load_controller(controller)
    if not ctrl.regulator:
        raise ConfigError(f"--controller {ctrl.name}: a maneuver is flown against a regulator "
                          f"(kind rate), not a {ctrl.kind} loop")
    P = C.make_plant(model, params, zeta=zeta, input=ctrl.input, regulator=True)
    d = C.design(ctrl, P)
    _u, t_end = profile(model, maneuver)
    ref = Slew(0.0, t_end, t_end + after, "maneuver", maneuver)
    ex = excitation(P, ref, ctrl.sample_time)
    real = d.realize()
    passive = d.realize({k: 0.0 for k in d.gain_names})
    if progress:
        progress(f"maneuver {maneuver}: {len(ex.t) - 1} samples, loop open and closed")
    tr_open = C.simulate_discrete(P, passive, ex.r, d=ex.d)
    tr_closed = C.simulate_discrete(P, real, ex.r, d=ex.d)
    out = d.outputs[0]
    contrib = {}
    if model.method in MODAL_METHODS:
        contrib = {k: modal_contributions(model, P, tr, out)
                   for k, tr in (("open", tr_open), ("closed", tr_closed))}
    return ManeuverRun(ex.t, t_end, out, tr_open, tr_closed, contrib, dict(real.gains),
                       P.actuator, _modal_frequencies(P) if contrib else None)


def _modal_frequencies(P):
    """ω_n of uncoupled modal coordinates (diagonal stiffness block of A), else None."""
    h = P.nx // 2
    S = -P.A[h:, :h]
    if np.abs(S - np.diag(np.diag(S))).max() > 1e-9 * np.abs(S).max():
        return None
    return np.sqrt(np.abs(np.diag(S)))


def modal_contributions(model, P, traj, output):
    """φ_n(t) = C[output, q_n] q_n(t) for the coordinates q_n the plant keeps (the model state
    is x = (q, q̇); the regulator plant cuts a coordinate with its rate, so its first half are
    still positions)."""
    h = P.nx // 2
    keep = P.keep if P.keep is not None else np.arange(P.nx)
    if len(keep) != 2 * h or len(set(keep[h:] - keep[:h])) != 1:
        raise ConfigError("modal contributions need a state x = (q, q') with whole "
                          "coordinates cut")
    row = P.output_rows([output])[0]
    return traj.x[:, :h] * row[:h][None, :]


def plot(path, run_: ManeuverRun, model, title):
    """Tip deflection open/closed and, for modal models, the modal contributions (PNG)."""
    from . import plots
    panels = 2 if run_.contributions else 1
    fig, axes = plots.figure(panels + 1, 1, sharex=True, size=(7.5, 3.0 * (panels + 1)))
    unit = model.output_unit(run_.output)
    ax = axes[0]
    ax.plot(run_.t, run_.open.output(run_.output), label="loop open (actuator passive)")
    ax.plot(run_.t, run_.closed.output(run_.output), label="loop closed")
    ax.axvline(run_.t_end, color="k", lw=0.6, ls=":")
    ax.set_ylabel(f"{run_.output} [{unit}]")
    plots.legend(ax)
    if run_.contributions:
        omega = run_.mode_frequencies
        for k, which in enumerate(("open", "closed")):
            phi = run_.contributions[which]
            show = np.argsort(-np.max(np.abs(phi), axis=0))[:3]
            for j in sorted(show):
                w = f" ({omega[j]:.3g} rad/s)" if omega is not None else ""
                axes[1].plot(run_.t, phi[:, j], ls="-" if which == "open" else "--",
                             color=f"C{j % 10}", label=f"mode {j + 1}{w}, {which}")
        axes[1].set_ylabel(f"modal contribution φₙ [{unit}]")
        axes[1].set_title("largest modal contributions (solid: open, dashed: closed)")
        plots.legend(axes[1])
    axes[-1].step(run_.t, run_.closed.u, where="post", color="C1")
    axes[-1].set_ylabel(f"{run_.actuator} (loop closed) [{model.input_unit(run_.actuator)}]")
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    plots.save(fig, path)
