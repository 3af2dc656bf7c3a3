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
    """Write a PNG: ``maps`` = {label: (poles, zeros)}, one marker colour per label; left the
    whole map, right a zoom on the lightly damped poles (real parts on their own scale)."""
    from . import plots
    fig, (ax, zoom) = plots.figure(1, 2, size=(11, 4.6))
    for a in (ax, zoom):
        for (label, (poles, zeros)), colour in zip(maps.items(), ("C0", "C3", "C2", "C1")):
            a.plot(poles.real, poles.imag, "x", color=colour, ms=8, label=f"poles, {label}")
            a.plot(zeros.real, zeros.imag, "o", mfc="none", color=colour, ms=8,
                   label=f"zeros, {label}")
    plots.s_plane(ax, title)
    plots.s_zoom(zoom, np.concatenate([pz[0] for pz in maps.values()]))
    plots.legend(zoom)
    plots.save(fig, path)


def finish_s_plane(fig, ax, path, title):
    """Axes of the s-plane (units), title, legend outside; write the PNG and close."""
    from . import plots
    plots.s_plane(ax, title)
    plots.legend(ax)
    plots.save(fig, path)
