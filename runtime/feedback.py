"""Rate (velocity) feedback between any output and any input of a truncated model.

Seed 002's PMA law u = −K ẏ(L) generalised: u_j = −K dy_i/dt + (external inputs). On a model
ẋ = A x + B u, y = C x with no velocity feedthrough (C B = 0: outputs read positions only),
ẏ_i = C_i A x, so the closed loop is

    ẋ = (A − K b_j C_i A) x + B u_ext

(several outputs: K C_i → Σ Kᵢ Cᵢ, e.g. a proof-mass actuator's own stroke-rate loop, an
active dashpot, added to the tip-velocity loop).

Gain on one mode (seed 002 eqs. 20–21, derived): for the unit-modal-mass mode k of the system
modes, q̈ + 2ζ_s ωq̇ + ω²q = b u, y_i = c q with b = G_j z_k, c = C_i z_k; u = −K c q̇ gives the
damping ratio ζ_s + K b c/(2ω), so a design damping ζ_d needs

    K = 2 ω (ζ_d − ζ_s) / (b c).
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigError
from .pole_zero import finish_s_plane


def closed_loop(A, B, C, input_index, gains: dict):
    """A of the loop u_j = −Σᵢ Kᵢ ẏᵢ (``gains``: output index -> K; other inputs external)."""
    b = B[:, input_index]
    row = np.zeros(A.shape[0])
    for i, K in gains.items():
        if abs(C[i] @ b) > 1e-12 * (np.abs(C[i]).max() * np.abs(b).max()):
            raise ConfigError("rate feedback needs an output without velocity feedthrough "
                              "(C B = 0)")
        row += K * C[i]
    return A - np.outer(b, row @ A)


def modal_gain(model, input, output, zeta_design, zeta_structural=0.0, mode=1, params=None):
    """K = 2ω(ζ_d − ζ_s)/(b c) on flexible mode ``mode`` (1: the fundamental)."""
    modes = model.sibling("system_modes", max(mode, 1)).mode_shapes(max(mode, 1), params)
    flexible = [m for m in modes if m.omega > 0]
    md = flexible[mode - 1]
    bc = md.inputs[input] * md.outputs[output]
    if bc == 0:
        raise ConfigError(f"mode {mode}: {output} does not see {input} (b c = 0)")
    return 2.0 * md.omega * (zeta_design - zeta_structural) / bc, md.omega


def damping_ratios(A):
    """(ω, ζ) of the oscillatory eigenvalues of A (upper half plane), sorted by ω."""
    ev = np.linalg.eigvals(A)
    ev = ev[ev.imag > 1e-9]
    w = np.abs(ev)
    order = np.argsort(w)
    return w[order], -ev.real[order] / w[order]


def root_locus(A, B, C, input_index, gains: dict, scales):
    """Closed-loop eigenvalues (upper half plane, sorted by |s|) for gains × each scale."""
    out = []
    for a in scales:
        ev = np.linalg.eigvals(closed_loop(A, B, C, input_index,
                                           {i: a * K for i, K in gains.items()}))
        ev = ev[ev.imag > 1e-9]
        out.append(ev[np.argsort(np.abs(ev))])
    return out


def plot_root_locus(path, loci, scales, title="Root locus", limit=None):
    """PNG of the closed-loop poles as the gain scale grows (colour: scale)."""
    from . import plots
    fig, ax = plots.figure(size=(7, 5))
    n = min(len(ev) for ev in loci)
    pts = np.array([ev[:n] for ev in loci])
    shown = [k for k in range(n) if limit is None or abs(pts[0, k]) <= limit]
    for k in shown:
        sc = ax.scatter(pts[:, k].real, pts[:, k].imag, c=scales, s=10, cmap="viridis")
    ax.plot(pts[0, shown].real, pts[0, shown].imag, "kx", label="open loop")
    fig.colorbar(sc, ax=ax, label="gain / design gain [-]")
    if limit is not None:
        ax.set_ylim(0, limit)
    finish_s_plane(fig, ax, path, title)
