"""Pole–zero map of any exact transfer function output/input, in the s-plane (PNG).

Poles are the roots λₖ of D(λ) = det M(λ), zeros the roots of det[[M, b], [c, 0]]
(:mod:`.zeros`, complex λ in the first quadrant). Both map to s through the reference field's
dispersion relation ω(λ) = √(ω²(1)) λ^(power/2) (λ⁴ ∝ ω² for a beam): s = iω(λ) and its
conjugate. With modal damping ζ (e.g. seed 002's structural 0.002) a real λ maps to
s = ω(−ζ ± i√(1 − ζ²)). Rigid-body poles (s = 0, double) are drawn when the configuration has a
rigid coordinate that is not prescribed.
"""
from __future__ import annotations

import numpy as np


def _s_of(model, lam, p, zeta):
    """s-plane points (upper and lower) of complex eigenvalues λ."""
    lam = np.asarray(lam, complex)
    w2 = float(model.function("frequency")(1.0, p))
    w = np.sqrt(w2) * lam ** (model.meta["lambda_power"] / 2)      # complex for complex λ
    real = np.abs(w.imag) <= 1e-12 * np.abs(w)
    s = np.where(real, w.real * (-zeta + 1j * np.sqrt(1 - zeta ** 2)), 1j * w)
    return np.concatenate([s, np.conj(s)])


def pole_zero(model, output, input=None, k=4, params=None, zeta=0.0):
    """(poles, zeros) in s of ``output``/``input``: the first k of each, with conjugates."""
    p = model.params(params)
    poles = _s_of(model, model.exact_roots(k, p), p, zeta)
    prescribed = {r["coordinate"] for r in model.meta["fem"].get("prescribed", [])}
    if any(c["rigid"] and i not in prescribed
           for i, c in enumerate(model.meta["coordinates"])):
        poles = np.concatenate([[0.0, 0.0], poles])
    zeros = _s_of(model, model.zeros(output, k, p, input=input), p, zeta)
    return poles, zeros


def plot(path, maps: dict, title: str = "Pole-zero map"):
    """Write a PNG: ``maps`` = {label: (poles, zeros)}, one marker colour per label."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 5))
    for (label, (poles, zeros)), colour in zip(maps.items(), ("C0", "C3", "C2", "C1")):
        ax.plot(poles.real, poles.imag, "x", color=colour, ms=8, label=f"poles, {label}")
        ax.plot(zeros.real, zeros.imag, "o", mfc="none", color=colour, ms=8,
                label=f"zeros, {label}")
    ax.axhline(0, color="k", lw=0.5)
    finish_s_plane(fig, ax, path, title)


def finish_s_plane(fig, ax, path, title):
    """Axes of the s-plane (units), title, grid, legend; write the PNG and close."""
    import matplotlib.pyplot as plt
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Real axis [1/s]")
    ax.set_ylabel("Imaginary axis [rad/s]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
