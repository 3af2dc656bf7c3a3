"""The sampled closed loop (ZOH plant + discrete controller): matrix, poles (z and s), damping,
frequency response of the loop broken at the plant input, and margins.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .plant import Plant
from .realization import Realization

@dataclass
class ClosedLoop:
    A: np.ndarray          # discrete closed loop (plant ZOH + controller), no saturation
    B: np.ndarray          # reference input
    poles: np.ndarray      # z-plane
    s_poles: np.ndarray    # log(z)/ts
    stable: bool
    continuous_A: np.ndarray | None = None   # continuous-time controllers: analog loop
    continuous_poles: np.ndarray | None = None


def closed_loop(plant: Plant, real: Realization, ctrl_cont=None) -> ClosedLoop:
    Ad, Bd = plant.discrete(real.ts)
    Cy = plant.output_rows(real.inputs[1:])
    Dr, Dy = real.Dc[:1], real.Dc[1:]
    Br, By = real.Bc[:, :1], real.Bc[:, 1:]
    # u = Cc xc + Dr r + Dy Cy x ; with Baw (u - v) = 0 in the linear range
    A = np.block([[Ad + Bd @ Dy[None, :] @ Cy, Bd @ real.Cc[None, :]],
                  [By @ Cy, real.Ac]])
    B = np.vstack([Bd * Dr[0], Br])
    z = np.linalg.eigvals(A)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(z.astype(complex)) / real.ts     # z = 0 (delay states) -> -inf
    out = ClosedLoop(A, B, z, s, bool(np.max(np.abs(z)) < 1 - 1e-12))
    return out


def closed_loop_continuous(plant: Plant, design: Design, gains=None):
    """Analog loop of a continuous-time design: (A_cl, poles), plant x' = Ax + Bu, y = Cx,
    controller xc' = Ac xc + Bc w, u = Cc xc + Dc w (no saturation)."""
    Ac, Bc, Cc, Dc = design.analog(gains)
    Cy = plant.output_rows(design.outputs)
    Dy, By = Dc[:, 1:], Bc[:, 1:]
    A = np.block([[plant.A + plant.B @ Dy @ Cy, plant.B @ Cc], [By @ Cy, Ac]])
    return A, np.linalg.eigvals(A)


def damping(s_poles):
    """(ωn, ζ) of the s-plane poles, oscillatory ones sorted by ωn."""
    s = np.asarray(s_poles)
    osc = s[(s.imag > 1e-9) & np.isfinite(s)]
    osc = osc[np.argsort(np.abs(osc))]
    wn = np.abs(osc)
    return wn, -osc.real / wn


def flexible_damping(plant, cl, n_modes=1):
    """Damping of the closed-loop poles nearest the first n open-loop flexible modes."""
    ev = np.linalg.eigvals(plant.A)
    ev = ev[ev.imag > 1e-6]
    ev = ev[np.argsort(ev.imag)][:n_modes]
    s = cl.s_poles[(cl.s_poles.imag > 1e-9) & np.isfinite(cl.s_poles)]
    out = []
    for e in ev:
        if len(s) == 0:
            break
        j = int(np.argmin(np.abs(s - e)))
        out.append(float(-s[j].real / abs(s[j])))
    return out


def loop_response(plant: Plant, real: Realization, omega):
    """L(e^{iωT}) = -K(z) P(z) of the loop broken at the plant input (state space, no tf)."""
    Ad, Bd = plant.discrete(real.ts)
    Cy = plant.output_rows(real.inputs[1:])
    By, Dy = real.Bc[:, 1:], real.Dc[1:]
    out = np.empty(len(omega), complex)
    In, Ic = np.eye(len(Ad)), np.eye(real.nx)
    for k, w in enumerate(omega):
        z = np.exp(1j * w * real.ts)
        Pz = Cy @ np.linalg.solve(z * In - Ad, Bd[:, 0])
        Kz = real.Cc @ np.linalg.solve(z * Ic - real.Ac, By) + Dy if real.nx else Dy
        out[k] = -(Kz @ Pz)
    return out


def margins(plant: Plant, real: Realization, points=4000):
    """Gain/phase/stability margins of the loop broken at the plant input.

    The discrete loop L(e^{iωT}) is evaluated from the state space on a log grid up to the
    Nyquist frequency and handed to ``control.stability_margins`` as an FRD (a transfer-function
    conversion of a 20-state loop around a double integrator is too ill-conditioned)."""
    import control
    import warnings
    wmax = np.pi / real.ts
    omega = np.logspace(np.log10(wmax) - 5, np.log10(wmax) - 1e-6, points)
    L = loop_response(plant, real, omega)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, sm, wg, wp, ws = control.stability_margins(control.frd(L, omega, dt=real.ts))
    f = lambda v: None if v is None or not np.isfinite(v) else float(v)   # noqa: E731
    return {"gain_margin": f(gm),
            "gain_margin_db": f(20 * np.log10(gm)) if gm and np.isfinite(gm) and gm > 0 else None,
            "phase_margin_deg": f(pm), "stability_margin": f(sm),
            "w_gain_crossover": f(wp), "w_phase_crossover": f(wg),
            "note": "loop broken at the plant input; gain margin < 1 is a gain-reduction margin"}


def summary(plant, real, traj):
    cl = closed_loop(plant, real)
    tip = plant.tip or plant.hub
    it = plant.outputs.index(tip)
    e = traj.output(tip) - plant.y_ref[it] * traj.r
    return {"closed_loop_poles": [[float(z.real), float(z.imag)] for z in cl.poles],
            "stable": cl.stable, "spectral_radius": float(np.max(np.abs(cl.poles))),
            "flexible_damping": flexible_damping(plant, cl, 2),
            "ise_tip": float(real.ts * np.sum(e ** 2)), "u_peak": float(np.max(np.abs(traj.u))),
            "margins": margins(plant, real)}