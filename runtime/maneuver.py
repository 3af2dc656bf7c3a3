"""Named input profiles of a configuration (``[maneuvers.<name>]``) and their response.

A maneuver holds one input at u on each segment t₀ ≤ t < t₁ (seed 002's rest-to-rest attitude
maneuvers: θ̈ = ±0.0167 rad/s², Table 2). The response of a linear model ẋ = A x + B u,
y = C x (open, or closed by :mod:`.feedback`) is computed by the exact zero-order-hold step
x_{k+1} = e^{A dt} x_k + ∫₀^{dt} e^{Aτ} dτ B u_k (:mod:`.linear_response`) on a grid that contains every segment end,
so a piecewise-constant profile is integrated without truncation error.
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigError


def profile(model, name):
    """(u(t) → input vector, end time) of the configuration's maneuver ``name``."""
    table = model.meta.get("maneuvers", {})
    if name not in table:
        raise ConfigError(f"{model.name}: unknown maneuver {name!r} "
                          f"(known: {', '.join(table) or 'none'})")
    spec = table[name]
    j = model.input_index(spec["input"])
    segments = np.asarray(spec["segments"], float)
    n_in = len(model.inputs)

    def u(t):
        out = np.zeros(n_in)
        hit = (segments[:, 0] <= t) & (t < segments[:, 1])
        if hit.any():
            out[j] = segments[hit, 2][0]
        return out
    return u, float(segments[-1, 1])


def respond(A, B, C, u, t_final, dt):
    """(t, y) on t = 0, dt, ..., t_final from rest; u sampled at mid-step (held over it), the
    exact held-input response of :mod:`.linear_response`."""
    from .linear_response import held_runs
    steps = int(round(t_final / dt))
    U = np.array([u((k + 0.5) * dt) for k in range(steps + 1)], float)
    Y, _X = held_runs(A, B, C, np.zeros((C.shape[0], B.shape[1])), dt, U[None])
    return np.arange(steps + 1) * dt, Y[0]


def residual(model, name, A, B, C, output, after=30.0, dt=0.01):
    """Largest |output| over ``after`` seconds once the maneuver has ended."""
    u, t_end = profile(model, name)
    t, y = respond(A, B, C, u, t_end + after, dt)
    yi = y[:, model.output_index(output)]
    return float(np.max(np.abs(yi[t >= t_end - 1e-9]))), t, yi
