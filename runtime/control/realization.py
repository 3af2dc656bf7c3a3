"""The discrete controller every consumer shares (simulation, tuning, C export)::

    w  = (r, y_1 .. y_ny)                 reference hub angle [rad] and the measured outputs
    v  = Cc xc + Dc w                     unsaturated command
    u  = clip(v, -u_max, u_max)           applied torque
    xc' = Ac xc + Bc w + Baw (u - v)      (back-calculation / observer fed with the applied u)

and, with ``anti_windup = "clamping"``, the integrator states (``int_mask``) keep their value
when the command is saturated and their increment would push it further.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

@dataclass
class Realization:
    """The discrete controller every consumer shares (see the module docstring)."""
    name: str
    kind: str
    ts: float
    u_max: float
    anti_windup: str
    inputs: list               # ["r", output names...]
    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    Baw: np.ndarray
    int_mask: np.ndarray       # bool per controller state (clamping)
    gains: dict
    state_names: list

    @property
    def nx(self):
        """Number of controller states."""
        return self.Ac.shape[0]

    @property
    def nw(self):
        """Number of controller inputs (reference + measured outputs)."""
        return self.Bc.shape[1]

    def init(self):
        """The controller state at rest (zeros)."""
        return np.zeros(self.nx)

    def step(self, xc, w):
        """One sample, in the same operation order as the generated C: (u, v, xc_next)."""
        xc = np.asarray(xc, float)
        w = np.asarray(w, float)
        v = 0.0
        for j in range(self.nx):
            v += self.Cc[j] * xc[j]
        for j in range(self.nw):
            v += self.Dc[j] * w[j]
        u = min(max(v, -self.u_max), self.u_max)
        nxt = np.empty(self.nx)
        for i in range(self.nx):
            acc = 0.0
            for j in range(self.nx):
                acc += self.Ac[i, j] * xc[j]
            for j in range(self.nw):
                acc += self.Bc[i, j] * w[j]
            acc += self.Baw[i] * (u - v)
            if self.int_mask[i] and u != v and (acc - xc[i]) * self.Cc[i] * (v - u) > 0:
                acc = xc[i]      # clamping: no integration further into saturation
            nxt[i] = acc
        return u, v, nxt

    def step_single(self, xc, w):
        """The generated C in single precision (``export-c --precision single``), emulated
        operation by operation in float32: bit-identical to the C on IEEE hardware."""
        f = np.float32
        if not hasattr(self, "_f32"):
            self._f32 = tuple(np.asarray(m, np.float32) for m in
                              (self.Ac, self.Bc, self.Cc, self.Dc, self.Baw))
        Ac, Bc, Cc, Dc, Baw = self._f32
        xc = np.asarray(xc, np.float32)
        w = np.asarray(w, np.float32)
        umax = f(self.u_max) if math.isfinite(self.u_max) else None
        v = f(0.0)
        for j in range(self.nx):
            v = f(v + f(Cc[j] * xc[j]))
        for j in range(self.nw):
            v = f(v + f(Dc[j] * w[j]))
        u = v
        if umax is not None:
            if u > umax:
                u = umax
            elif u < -umax:
                u = f(-umax)
        has_aw = bool(np.any(self.Baw != 0))
        nxt = np.empty(self.nx, np.float32)
        for i in range(self.nx):
            acc = f(0.0)
            for j in range(self.nx):
                acc = f(acc + f(Ac[i, j] * xc[j]))
            for j in range(self.nw):
                acc = f(acc + f(Bc[i, j] * w[j]))
            if has_aw:
                acc = f(acc + f(Baw[i] * f(u - v)))
            if self.int_mask[i] and u != v and f(f(f(acc - xc[i]) * Cc[i]) * f(v - u)) > 0:
                acc = xc[i]
            nxt[i] = acc
        return float(u), float(v), nxt

    def step_fast(self, xc, w):
        """Vectorized step (numpy); equal to :meth:`step` up to rounding."""
        v = float(self.Cc @ xc + self.Dc @ w)
        u = min(max(v, -self.u_max), self.u_max)
        nxt = self.Ac @ xc + self.Bc @ w + self.Baw * (u - v)
        if u != v and self.int_mask.any():
            frozen = self.int_mask & ((nxt - xc) * self.Cc * (v - u) > 0)
            nxt[frozen] = xc[frozen]
        return u, v, nxt
