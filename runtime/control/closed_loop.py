"""The sampled closed loop (ZOH plant + discrete controller): matrix, poles (z and s), damping,
frequency response of the loop broken at the plant input, and margins.
"""
from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from .plant import Plant
from .realization import Realization


@dataclass
class ClosedLoop:
    """The sampled closed loop in its linear range: matrices, z-plane poles and s = ln(z)/T,
    stability."""
    A: np.ndarray          # discrete closed loop (plant ZOH + controller), no saturation
    B: np.ndarray          # reference input
    poles: np.ndarray      # z-plane
    s_poles: np.ndarray    # log(z)/ts
    stable: bool


def closed_loop(plant: Plant, real: Realization) -> ClosedLoop:
    """Sampled closed loop [x; xc]_{k+1} = A [x; xc]_k + B r_k of the ZOH plant and the
    controller in its linear range (u = v), its z-plane poles and s = ln(z)/T."""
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
    return ClosedLoop(A, B, z, s, bool(np.max(np.abs(z)) < 1 - 1e-12))


def closed_loop_continuous(plant: Plant, design: Design, gains=None):
    """Analog loop of a continuous-time design: (A_cl, poles), plant x' = Ax + Bu, y = Cx,
    controller xc' = Ac xc + Bc w, u = Cc xc + Dc w (no saturation)."""
    Ac, Bc, Cc, Dc = design.analog(gains)
    Cy = plant.output_rows(design.outputs)
    Dy, By = Dc[:, 1:], Bc[:, 1:]
    A = np.block([[plant.A + plant.B @ Dy @ Cy, plant.B @ Cc], [By @ Cy, Ac]])
    return A, np.linalg.eigvals(A)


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


def plant_modes(plant):
    """(ω, ζ) of the plant's oscillatory open-loop poles, ascending ω."""
    ev = np.linalg.eigvals(plant.A)
    ev = ev[ev.imag > 1e-6 * max(1.0, plant.omega1)]
    ev = ev[np.argsort(np.abs(ev))]
    return np.abs(ev), -ev.real / np.abs(ev)


def frequency_grid(plant, ts, points=160, per_mode=33):
    """ω grid on (0, π/T) [rad/s]: log-spaced from ω₁/1000, linear over the last 20 % below
    Nyquist, and ``per_mode`` points across ±4 half-power widths of each plant mode below
    Nyquist (|1 + L| changes over ζω there)."""
    wn = math.pi / ts
    w = [np.logspace(math.log10(plant.omega1 / 1000), math.log10(wn * 0.999), points),
         np.linspace(0.8 * wn, wn * (1 - 1e-4), 40)]
    for om, ze in zip(*plant_modes(plant)):
        if om < wn:
            half = max(ze, 0.002) * om
            w.append(om + np.linspace(-4, 4, per_mode) * half)
    w = np.unique(np.concatenate(w))
    return w[(w > 0) & (w < wn)]


def _resolvents(A, B, z):
    """(z_i I - A)⁻¹ B for every z_i: (len(z), n, m) complex, one batched LAPACK solve."""
    n = A.shape[0]
    M = z[:, None, None] * np.eye(n)[None] - A[None]
    return np.linalg.solve(M, np.broadcast_to(B.astype(complex), (len(z),) + B.shape))


def plant_response(plant: Plant, outputs, ts, omega):
    """P(e^{jωT}) of the ZOH plant, torque -> ``outputs``: (len(ω), ny) complex. Cached on the
    plant per (T, ω grid, outputs): the plant is fixed while a controller is tuned."""
    omega = np.asarray(omega, float)
    key = (float(ts), tuple(outputs), omega.tobytes())
    cache = plant.__dict__.setdefault("_response_cache", {})
    if key not in cache:
        if len(cache) > 16:
            cache.clear()
        Ad, Bd = plant.discrete(ts)
        X = _resolvents(Ad, Bd, np.exp(1j * omega * ts))[:, :, 0]
        cache[key] = X @ plant.output_rows(list(outputs)).T
    return cache[key]


def controller_response(real: Realization, omega):
    """K(e^{jωT}) = Cc (zI - Ac)⁻¹ By + Dy, measured outputs -> command: (len(ω), ny)."""
    z = np.exp(1j * np.asarray(omega, float) * real.ts)
    By, Dy = real.Bc[:, 1:], real.Dc[1:]
    if real.nx == 0:
        return np.broadcast_to(Dy.astype(complex), (len(z), len(Dy)))
    return np.einsum("j,wjk->wk", real.Cc, _resolvents(real.Ac, By, z)) + Dy[None, :]


def loop_response(plant: Plant, real: Realization, omega):
    """L(e^{jωT}) = -K(z) P(z) of the loop broken at the plant input (state space, no tf)."""
    P = plant_response(plant, real.inputs[1:], real.ts, omega)
    return -np.sum(controller_response(real, omega) * P, axis=1)


def margin_grid(plant: Plant, ts, points=1000):
    """The ω grid [rad/s] margins are evaluated on: the tuning grid (modes refined, see
    :func:`frequency_grid`) plus ``points`` log-spaced up to Nyquist."""
    wn = np.pi / ts
    w = np.r_[frequency_grid(plant, ts, per_mode=97),
              np.logspace(np.log10(wn) - 5, np.log10(wn * (1 - 1e-6)), points)]
    return np.unique(w)


def margins(plant: Plant, real: Realization, omega=None, classical=True):
    """Gain/phase/stability margins of the loop broken at the plant input.

    The discrete loop L(e^{jωT}) is evaluated from the state space on :func:`margin_grid`
    and handed to ``control.stability_margins`` as an FRD (a transfer-function conversion of
    a 20-state loop around a double integrator is too ill-conditioned); ``min_return_difference``
    is min |1 + L| on the same grid and ``w_min_return_difference`` where it occurs [rad/s].
    ``classical=False`` skips the gain/phase margins (None)."""
    import warnings
    omega = margin_grid(plant, real.ts) if omega is None else np.asarray(omega, float)
    L = loop_response(plant, real, omega)
    rd = np.abs(1 + L)
    i = int(np.argmin(rd))
    gm = pm = sm = wg = wp = None
    if classical:
        import control
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gm, pm, sm, wg, wp, _ws = control.stability_margins(
                control.frd(L, omega, dt=real.ts))
    f = lambda v: None if v is None or not np.isfinite(v) else float(v)   # noqa: E731
    return {"gain_margin": f(gm),
            "gain_margin_db": f(20 * np.log10(gm)) if gm and np.isfinite(gm) and gm > 0 else None,
            "phase_margin_deg": f(pm), "stability_margin": f(sm),
            "min_return_difference": float(rd[i]), "w_min_return_difference": float(omega[i]),
            "w_gain_crossover": f(wp), "w_phase_crossover": f(wg),
            "note": "loop broken at the plant input; gain margin < 1 is a gain-reduction margin"}


def poles_json(cl: ClosedLoop) -> dict:
    """Closed-loop poles for JSON: z-plane values and their s-plane equivalents
    s = ln(z)/T as natural frequency ω = |s| [rad/s] and damping ζ = -Re s/|s| (None for the
    poles at z = 0 of pure delays)."""
    s_plane = []
    for s in cl.s_poles:
        ok = np.isfinite(s) and abs(s) > 0
        s_plane.append({"omega": float(abs(s)) if ok else None,
                        "zeta": float(-s.real / abs(s)) if ok else None})
    return {"domain": "z", "values": [[float(z.real), float(z.imag)] for z in cl.poles],
            "s_plane": s_plane}


def ise(plant: Plant, traj, output=None) -> float:
    """Σ_{k<N} e_k² T of e = y - c r (c: the output of a unit rigid rotation), the rectangle
    rule the tuner's objective uses [length²·s]; default output: the tip (else the hub)."""
    name = output or plant.tip or plant.hub
    it = plant.outputs.index(name)
    e = traj.output(name) - plant.y_ref[it] * traj.r
    return float(traj.t[1] * np.sum(e[:-1] ** 2)) if len(e) > 1 else 0.0
