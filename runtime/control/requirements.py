"""What every tuned (and preset) loop must satisfy, how it is checked, and the gain bounds.

A loop is *shippable* (:func:`assess`) when, for the sampled loop of the ZOH plant and the
discrete controller, with the loop broken at the plant input, L(z) = -K(z) P(z):

- **stability margin**: min over 0 < ω < π/T of |1 + L(e^{jωT})| ≥ ``min_margin`` (default
  0.5: the sensitivity peak is ≤ 2, hence a gain margin ≥ 1/(1 - 0.5) = 6 dB and a phase margin
  ≥ 2 arcsin(0.25) = 29°; Skogestad & Postlethwaite, *Multivariable Feedback Control*, §2.4.3);
- **damping**: every closed-loop pole whose s-plane equivalent s = ln(z)/T has
  |s| < ``bandwidth`` has ζ = -Re s / |s| ≥ ``min_damping`` (default 0.05). The default
  bandwidth is 2 ω₁ (ω₁: first flexible mode of the plant; for a rate regulator the fastest
  mode its gains target): it holds the rigid-body loop poles,
  the controller's own poles and the first flexible mode, where the loop has authority; higher
  modes keep (about) their open-loop damping, which no controller of this bandwidth changes;
- **decay rate**: spectral radius ρ(A_cl) ≤ exp(-σ_min T), i.e. every mode decays at least as
  exp(-σ_min t) (default σ_min = 0.1 1/s: time constants ≤ 10 s).

Gain bounds (:func:`gain_bounds`) come from the plant's rigid inertia J [torque·s²/rad] and ω₁:
a hub loop J s² + kd s + kp with crossover ωc in [ω₁/1000, 2 ω₁] and damping ratio in
[0.05, 2] gives kp ∈ [J ω_lo², J ω_hi²], kd ∈ [0.1 J ω_lo, 4 J ω_hi]; ki ∈ [J ω_lo³/10,
J ω_hi³] (integral corner ki/kp ≤ ω_hi); tip-deflection gains |kt| ≤ J ω_hi² / |c|,
|ktd| ≤ 4 J ω_hi / |c| (c: tip displacement of a unit rigid rotation [length/rad]). LQR
weights have no physical scale: they stay within a factor 100 of their start (r is fixed).
Rate gains kᵢ (u = -Σ kᵢ dyᵢ/dt) keep the sign of the one-mode formula and add at most
ΔΖ = 1 to the mode they damp best: 0 ≤ kᵢ r/(2ω) ≤ 1 (:func:`.lqg.dominant_mode`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .closed_loop import closed_loop, margins

WEIGHT_SPAN = 100.0


@dataclass
class Requirements:
    """Defaults of the constraints every tuned loop satisfies (see the module docstring)."""
    min_margin: float = 0.5        # min |1 + L| (dimensionless)
    min_damping: float = 0.05      # ζ of every pole below the bandwidth
    bandwidth: float | None = None  # [rad/s]; None: 2 ω₁ of the nominal plant
    min_decay: float = 0.1         # σ_min [1/s]

    def band(self, plant) -> float:
        """[rad/s]: the given bandwidth, else 2 ω₁ (a regulator: 2 × the fastest mode its gains
        target, ``plant.omega_band``)."""
        if self.bandwidth:
            return float(self.bandwidth)
        return 2.0 * (plant.omega_band or plant.omega1)

    def describe(self, plant) -> dict:
        """The requirements as numbers (the damping bandwidth resolved for ``plant``) [rad/s, 1/s]."""
        return {"min_margin": self.min_margin, "min_damping": self.min_damping,
                "damping_bandwidth": self.band(plant), "min_decay": self.min_decay}


def assess(plant, real, req: Requirements, classical=True):
    """Achieved margins of a loop and whether it meets ``req``.

    Returns {"min_return_difference", "w_min_return_difference" [rad/s], "gain_margin_db",
    "phase_margin_deg", "zeta_min" (poles below the bandwidth), "w_zeta_min", "decay"
    (σ = -ln ρ / T [1/s]), "spectral_radius", "ok", "violations"}. The margin is the minimum
    on :func:`.closed_loop.margin_grid` (the tuning grid, denser at the modes, plus 1000
    log-spaced points up to Nyquist)."""
    gm = margins(plant, real, classical=classical)
    cl = closed_loop(plant, real)
    rho = float(np.max(np.abs(cl.poles)))
    s = cl.s_poles[np.isfinite(cl.s_poles)]
    band = s[np.abs(s) < req.band(plant)]
    zeta = -band.real / np.maximum(np.abs(band), 1e-300)
    j = int(np.argmin(zeta)) if len(zeta) else None
    decay = -math.log(rho) / real.ts if rho > 0 else math.inf
    out = {"min_return_difference": gm["min_return_difference"],
           "w_min_return_difference": gm["w_min_return_difference"],
           "gain_margin_db": gm["gain_margin_db"], "phase_margin_deg": gm["phase_margin_deg"],
           "zeta_min": float(zeta[j]) if j is not None else None,
           "w_zeta_min": float(abs(band[j])) if j is not None else None,
           "decay": float(decay), "spectral_radius": rho, "stable": bool(rho < 1)}
    viol = {}
    if not out["min_return_difference"] >= req.min_margin:
        viol["margin"] = float(req.min_margin - out["min_return_difference"])
    if j is not None and not zeta[j] >= req.min_damping:
        viol["damping"] = float(req.min_damping - zeta[j])
    if not decay >= req.min_decay:
        viol["decay"] = float(req.min_decay - decay)
    out["violations"] = viol
    out["ok"] = not viol
    return out


# back-off exponents: kp ~ J ω², kd ~ J ω; ki ~ ω^2.5 (ki ~ J ω³ would slow the integral
# corner with the bandwidth and break the decay requirement first)
POWER = {"kp": 2, "kd": 1, "ki": 2.5, "kt": 2, "ktd": 1,
         **{f"k{i}": 0 for i in range(1, 5)}}   # rate gains: damping, not bandwidth


def gain_bounds(design) -> dict:
    """{gain: (lower, upper)} in the configuration's units (see the module docstring)."""
    P = design.plant
    J, w1 = P.inertia, P.omega1
    lo, hi = w1 / 1000, 2 * w1
    c = abs(float(P.y_ref[P.outputs.index(P.tip)])) if P.tip else 1.0
    c = c or 1.0
    phys = {"kp": (J * lo ** 2, J * hi ** 2), "kd": (0.1 * J * lo, 4 * J * hi),
            "ki": (J * lo ** 3 / 10, J * hi ** 3),
            "kt": (-J * hi ** 2 / c, J * hi ** 2 / c), "ktd": (-4 * J * hi / c, 4 * J * hi / c)}
    out = {}
    if design.ctrl.kind == "rate":
        from .plant import dominant_mode
        for i, o in enumerate(design.outputs):
            w, r = dominant_mode(P, o)
            top = 2.0 * w / r
            out[f"k{i + 1}"] = (min(0.0, top), max(0.0, top))
        return out
    for k in design.gain_names:
        if k in phys:
            out[k] = phys[k]
        else:   # LQR weights / state-feedback entries: a span around the start
            v = float(design.gains[k])
            out[k] = (v / WEIGHT_SPAN, v * WEIGHT_SPAN) if v > 0 else \
                (-WEIGHT_SPAN * (abs(v) or 1.0), WEIGHT_SPAN * (abs(v) or 1.0))
    return out


def back_off(design, plants, req: Requirements, gains=None, steps=24, factor=0.7):
    """Gains that meet ``req`` on every plant, found by lowering the loop bandwidth.

    PD/PID/tip gains scale as f^POWER (crossover ωc → f ωc at constant damping ratio), LQR
    state weights as f⁴ (ωc ~ (q/r)^¼ for a double integrator), f = factor^k, k = 0..steps,
    stopping at the first k that meets ``req``. Returns (gains, assessments, met); when no k
    does, the stable candidate with the smallest total violation and ``met = False`` (the
    tuner then starts IPOPT from it: its restoration phase takes over)."""
    base = dict(gains or design.gains)
    best = None
    for k in range(steps + 1):
        f = factor ** k
        g = {n: v * f ** POWER[n] if n in POWER else v * f ** 4 if n.startswith("q_") else v
             for n, v in base.items()}
        try:
            real = design.realize(g)
        except ConfigError:
            continue
        checks = [assess(P, real, req, classical=False) for P in plants]
        if all(c["ok"] for c in checks):
            return g, checks, True
        if all(c["stable"] for c in checks):
            total = sum(sum(c["violations"].values()) for c in checks)
            if best is None or total < best[0]:
                best = (total, g, checks)
    if best is None:
        raise ConfigError(f"controller {design.ctrl.name}: no stable loop down to "
                          f"{factor ** steps:.2g} x the start's bandwidth; give gains in a "
                          f"controller file")
    return best[1], best[2], False
