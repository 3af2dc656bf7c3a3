"""A controller against a plant: preset gains from the plant, the discrete matrices as a CasADi
function of the gains (the tuner differentiates through them), Tustin for continuous designs,
and the numeric :class:`Realization`.

Kinds (all built from the plant's own data, so presets work on any configuration with a torque
input and a hub-angle output; ``pd_tip`` and the default ``lqg`` also need a tip output):

- ``pd``:  u = kp (r - θ) - kd dθ/dt       derivative on the measurement, first-order filter tf
- ``pid``: + ki ∫(r - θ) dt                 anti-windup: none | clamping | back_calculation (tt)
- ``pd_tip``: pd + feedback of the tip deflection δ = tip - c θ (c = tip of a unit rigid
  rotation): - kt δ - ktd dδ/dt
- ``lqg``: LQR state feedback on the plant state and a steady-state Kalman predictor on the
  chosen outputs; controller state = observer state; the observer is fed the saturated torque.
- ``rate``: a regulator on any input (the controller's ``input``), u = -Σ kᵢ dyᵢ/dt with the
  same filtered derivative per output (seed 002's proof-mass law u = -K ẏ(L), plus e.g. the
  actuator's own stroke-rate loop); the reference r is not used (its column of Dc is zero).

``time_domain = "discrete"`` designs directly in discrete time (backward-difference derivative,
forward-Euler integral, ZOH plant for LQG); ``"continuous"`` designs in s and discretizes the
controller with the bilinear (Tustin) transform at ``sample_time``.
"""
from __future__ import annotations

import math
import re
from dataclasses import replace

import casadi as ca
import numpy as np

from ..errors import ConfigError
from .closed_loop import closed_loop
from .controllers import GAINS, Controller, load_controller
from .lqg import KLEINMAN_MAX_STATES, LqrGain, _weight_parts, defaults, design_lqg, kleinman
from .plant import Plant, dominant_mode
from .realization import Realization
from .requirements import Requirements, back_off

def _used_outputs(ctrl: Controller, plant: Plant):
    if ctrl.outputs:
        for o in ctrl.outputs:
            if o not in plant.outputs:
                raise ConfigError(f"controller {ctrl.name}: unknown output {o!r} "
                                  f"(known: {', '.join(plant.outputs)})")
            if o in plant.partial:
                raise ConfigError(f"controller {ctrl.name}: output {o!r} reads states the "
                                  f"input {plant.actuator!r} does not reach (a prescribed "
                                  f"coordinate): use a deflection output")
        outs = list(ctrl.outputs)
    elif ctrl.kind in ("pd", "pid"):
        outs = [plant.hub]
    else:
        if plant.tip is None:
            raise ConfigError(f"controller {ctrl.kind} needs a tip_position output, "
                              f"{plant.model.name} has none")
        outs = [plant.hub, plant.tip]
    if ctrl.kind in ("pd", "pid") and outs != [plant.hub]:
        raise ConfigError(f"{ctrl.kind} uses the hub angle only (outputs = [{plant.hub!r}])")
    if ctrl.kind == "pd_tip" and (len(outs) != 2 or outs[0] != plant.hub or
                                  plant.model.output_kind(outs[1]) != "tip_position"):
        raise ConfigError(f"pd_tip uses [hub angle, tip position] outputs, got {outs}")
    return outs


class Design:
    """A controller against a plant: the gain names, fixed data and the matrices as a CasADi
    function of the gains (SX, so the tuner differentiates through them)."""

    def __init__(self, ctrl: Controller, plant: Plant):
        self.ctrl, self.plant = ctrl, plant
        self.outputs = _used_outputs(ctrl, plant)
        g0, o0 = defaults(ctrl, plant)
        self.options = {**o0, **ctrl.options}
        self.direct_k = False
        if ctrl.kind == "lqg":
            weights = {**g0, **{k: v for k, v in ctrl.gains.items() if k in g0}}
            K, L, Am, Bm, Cy = design_lqg(ctrl, plant, self.outputs, {**self.options, **weights})
            self.K0, self.L, self.Am, self.Bm, self.Cy = K, L, Am, Bm, Cy
            self.Qparts = _weight_parts(plant, plant.A, self.options)
            if any(re.fullmatch(r"K[0-9]+", k) for k in ctrl.gains):   # state feedback given
                self.direct_k = True
                g0 = {f"K{i + 1}": float(k) for i, k in enumerate(K.ravel())}
                bad = [k for k in ctrl.gains if k not in g0]
                if bad:
                    raise ConfigError(f"lqg: gain {bad[0]} not in K1..K{len(g0)} (or weights "
                                      f"{', '.join(GAINS['lqg'])}), not both")
        if ctrl.kind == "rate":   # only the gains of the outputs it names
            g0 = {k: v for k, v in g0.items() if int(k[1:]) <= len(self.outputs)}
            plant.omega_band = max(dominant_mode(plant, o)[0] for o in self.outputs)
        self.gain_names = list(g0)
        self.gains = {**g0, **ctrl.gains}
        # LQR weights are defined up to a common factor (cQ, cr give the same K): r stays fixed
        self.tunable = list(ctrl.tune) or [k for k in self.gain_names
                                          if not (ctrl.kind == "lqg" and k == "r")]
        self._function = None
        self._lqr_cb = None
        self.int_mask = self._int_mask()
        if ctrl.preset and not ctrl.gains:
            self._stable_bandwidth()
        if ctrl.preset and math.isinf(ctrl.u_max):   # the amplifier range, else 10 rad/s² · J
            self.ctrl = replace(ctrl, u_max=plant.u_limit or 10.0 * plant.inertia)
        if plant.u_limit is not None and self.ctrl.u_max > plant.u_limit:
            # the command cannot exceed the amplifiers' linear range (a torque-unit limit of a
            # preset file means nothing for a voltage command)
            self.ctrl = replace(self.ctrl, u_max=plant.u_limit)

    def _stable_bandwidth(self):
        """Preset gains: back the bandwidth off until the loop meets the default
        :class:`.requirements.Requirements` (a sensor non-collocated with the torque, e.g.
        through a shaft, needs it); a stable loop is the least a preset gives."""
        g, _checks, _met = back_off(self, [self.plant], Requirements())
        self.set_gains(g)

    def set_gains(self, gains):
        """Make ``gains`` the design's own (LQG: the nominal K and the Kleinman start follow)."""
        self.gains = {**self.gains, **gains}
        if self.ctrl.kind == "lqg" and not self.direct_k:
            self.K0 = design_lqg(self.ctrl, self.plant, self.outputs,
                                 {**self.options, **self.gains}, kalman=False)[0]
            self._function = None

    # continuous or discrete matrices (casadi), discretized (Tustin) when continuous
    def _matrices(self, g, analog=False, K=None):
        """Discrete (Ac, Bc, Cc, Dc, Baw); ``analog``: the continuous design before Tustin."""
        c, o, P = self.ctrl, self.options, self.plant
        ts = c.sample_time
        disc = c.time_domain == "discrete"
        aw = c.anti_windup
        if c.kind in ("pd", "pid", "pd_tip", "rate"):
            tf = o["tf"]
            nw = 1 + len(self.outputs)
            # hub proportional + integral, on w = (r, θ[, tip])
            kp = 0 if c.kind == "rate" else g["kp"]
            Dc = [kp, -kp] + [0] * (nw - 2)

            def deriv(gain, row):
                # derivative of the signal row·w, filtered: continuous -gain s/(tf s+1)
                if disc:   # D_k = a D_{k-1} - b (y_k - y_{k-1}); states (y_{k-1}, D_{k-1})
                    a, b = tf / (tf + ts), gain / (tf + ts)
                    return {"A": [[0, 0], [b, a]], "B": [list(row), [-b * x for x in row]],
                            "C": [b, a], "D": [-b * x for x in row]}
                # xf' = (y - xf)/tf ; D = -gain (y - xf)/tf
                return {"A": [[-1 / tf]], "B": [[x / tf for x in row]], "C": [gain / tf],
                        "D": [-gain / tf * x for x in row]}

            hub_row = [0, 1] + [0] * (nw - 2)
            if c.kind == "rate":
                parts = [deriv(g[f"k{i + 1}"], [int(j == i + 1) for j in range(nw)])
                         for i in range(nw - 1)]
            else:
                parts = [deriv(g["kd"], hub_row)]
            if c.kind == "pd_tip":
                cth = float(P.y_ref[P.outputs.index(self.outputs[1])])
                defl = [0, -cth, 1]
                Dc = [Dc[k] - g["kt"] * defl[k] for k in range(nw)]
                parts.append(deriv(g["ktd"], defl))
            n = sum(len(pt["C"]) for pt in parts) + (1 if c.kind == "pid" else 0)
            A = ca.SX.zeros(n, n)
            B = ca.SX.zeros(n, nw)
            C = ca.SX.zeros(1, n)
            Bw = ca.SX.zeros(n, 1)
            D = ca.SX.zeros(1, nw)
            for k in range(nw):
                D[0, k] = Dc[k]
            i = 0
            for pt in parts:
                m = len(pt["C"])
                for a in range(m):
                    for j in range(m):
                        A[i + a, i + j] = pt["A"][a][j]
                    for k in range(nw):
                        B[i + a, k] = pt["B"][a][k]
                    C[0, i + a] = pt["C"][a]
                for k in range(nw):
                    D[0, k] += pt["D"][k]
                i += m
            if c.kind == "pid":
                tt = o["tt"]
                # ∫ ki (r - θ): discrete forward Euler, continuous xi' = ki (r - θ)
                A[i, i] = 1 if disc else 0
                B[i, 0], B[i, 1] = g["ki"] * (ts if disc else 1), -g["ki"] * (ts if disc else 1)
                C[0, i] = 1
                if aw == "back_calculation":
                    Bw[i, 0] = ts / tt if disc else 1 / tt
            Ac, Bc, Cc, Dcm, Bawm = A, B, C, D, Bw
        else:  # lqg: xh' = A xh + B u + L (y - C xh), u = -K xh + K x_ref r
            Am, Bm, Cy, L = (ca.DM(v) for v in (self.Am, self.Bm, self.Cy, self.L))
            if K is not None:
                pass
            elif self.direct_k:
                K = ca.horzcat(*[g[f"K{i + 1}"] for i in range(len(self.gain_names))])
            else:
                Q = sum(g[k] * ca.DM(self.Qparts[k]) for k in ("q_theta", "q_tip", "q_rate")) \
                    + ca.DM(self.Qparts["fixed"])
                if self.plant.nx > KLEINMAN_MAX_STATES:
                    if self._lqr_cb is None:
                        self._lqr_cb = LqrGain("lqr", self.Am, self.Bm, self.Qparts, disc)
                    K = self._lqr_cb(ca.vertcat(g["q_theta"], g["q_tip"], g["q_rate"], g["r"]))
                else:
                    K = kleinman(Am, Bm, Q, g["r"], ca.DM(self.K0), int(o["kleinman"]), disc)
            kr = ca.mtimes(K, ca.DM(self.plant.x_ref))
            Ac = Am - ca.mtimes(L, Cy) - ca.mtimes(Bm, K)
            Bc = ca.horzcat(ca.mtimes(Bm, kr), L)
            Cc = -K
            Dcm = ca.horzcat(kr, ca.DM.zeros(1, len(self.outputs)))
            Bawm = Bm       # the observer is always fed the applied (saturated) torque
        T = ca.MX if any(isinstance(m, ca.MX) for m in (Ac, Bc, Cc, Dcm, Bawm)) else ca.SX
        Ac, Bc, Cc, Dcm, Bawm = (T(m) for m in (Ac, Bc, Cc, Dcm, Bawm))
        if analog:
            return Ac, Bc, Cc, Dcm, Bawm
        if not disc:
            return tustin(Ac, ca.horzcat(Bc, Bawm), Cc, ca.horzcat(Dcm, T.zeros(1, 1)), ts)
        return Ac, Bc, Cc, Dcm, Bawm

    @property
    def function(self) -> ca.Function:
        """g -> (Ac, Bc, Cc, Dc, Baw), symbolic in the gains (built on first use: for LQG weights
        it contains the Kronecker-form Newton–Kleinman iteration, O(n⁶) in the plant order)."""
        if self._function is None:
            sym = ca.MX if (self.ctrl.kind == "lqg" and not self.direct_k) else ca.SX
            g = sym.sym("g", len(self.gain_names))
            mats = self._matrices({k: g[i] for i, k in enumerate(self.gain_names)})
            self._function = ca.Function("controller", [g], list(mats),
                                         ["g"], ["Ac", "Bc", "Cc", "Dc", "Baw"])
        return self._function

    def _int_mask(self):
        n = self.plant.nx if self.ctrl.kind == "lqg" else int(self.function.size1_out(0))
        mask = np.zeros(n, bool)
        if self.ctrl.kind == "pid" and self.ctrl.anti_windup == "clamping":
            mask[n - 1] = True
        return mask

    def state_names(self):
        """Names of the controller states (filters, integrator, observer), as in the C."""
        k = self.ctrl.kind
        if k == "lqg":
            return [f"xhat{i + 1}" for i in range(self.plant.nx)]
        names = ["d_filt_y", "d_filt"] if self.ctrl.time_domain == "discrete" else ["d_filt"]
        if k == "rate":
            return [f"{n}_{o}" for o in self.outputs for n in names]
        if k == "pd_tip":
            names += [n + "_tip" for n in names]
        if k == "pid":
            names.append("integral")
        return names

    def analog(self, gains=None):
        """Continuous controller (Ac, Bc, Cc, Dc) of a ``time_domain = "continuous"`` design."""
        if self.ctrl.time_domain != "continuous":
            raise ConfigError(f"controller {self.ctrl.name} is discrete-time")
        g = {**self.gains, **(gains or {})}
        gs = {k: float(g[k]) for k in self.gain_names}
        K = ca.DM(self.lqr_gain(g)) if self.ctrl.kind == "lqg" else None
        mats = self._matrices(gs, analog=True, K=K)
        return tuple(np.asarray(ca.evalf(m) if isinstance(m, (ca.SX, ca.MX)) else ca.DM(m), float)
                     for m in mats[:4])

    def lqr_gain(self, gains=None):
        """Numeric state-feedback row K of an LQG design at the given weights (or K1..Kn)."""
        g = {**self.gains, **(gains or {})}
        if self.direct_k:
            return np.array([[g[f"K{i + 1}"] for i in range(len(self.gain_names))]])
        if all(g[k] == self.gains[k] for k in self.gain_names):
            return self.K0
        K, *_ = design_lqg(self.ctrl, self.plant, self.outputs, {**self.options, **g},
                           kalman=False)
        return K

    def realize(self, gains=None) -> Realization:
        """The numeric discrete controller (:class:`.realization.Realization`) at the given gains."""
        g = {**self.gains, **(gains or {})}
        if self.ctrl.kind == "lqg":   # numerically (dlqr / dlqe), not through the Kleinman graph
            K = ca.DM(self.lqr_gain(g))
            mats = self._matrices({f"K{i + 1}": K[i] for i in range(K.shape[1])}, K=K)
        else:
            vec = np.array([g[k] for k in self.gain_names], float)
            mats = self.function(vec)
        Ac, Bc, Cc, Dc, Baw = (np.asarray(ca.evalf(m) if isinstance(m, (ca.SX, ca.MX))
                                          else ca.DM(m), float) for m in mats)
        if Baw.shape[1] != 1:
            Baw = Baw[:, :1]
        aw = self.ctrl.anti_windup
        return Realization(self.ctrl.name, self.ctrl.kind, self.ctrl.sample_time,
                           self.ctrl.u_max, aw, ["r"] + self.outputs, Ac, Bc, Cc.ravel(),
                           Dc.ravel(), Baw.ravel(), self.int_mask.copy(), g, self.state_names())


def tustin(A, B, C, D, ts):
    """Bilinear discretization, as scipy.signal.cont2discrete(method='bilinear') (casadi)."""
    n = A.shape[0]
    T = ca.MX if isinstance(A, ca.MX) else ca.SX
    ima = T.eye(n) - 0.5 * ts * A
    Ad = ca.solve(ima, T.eye(n) + 0.5 * ts * A)
    Bd = ca.solve(ima, ts * B)
    Cd = ca.solve(ima.T, C.T).T
    Dd = D + 0.5 * ca.mtimes(C, Bd)
    nw = B.shape[1] - 1
    return Ad, Bd[:, :nw], Cd, Dd[:, :nw], Bd[:, nw:]


def design(ctrl, plant, overrides=None) -> Design:
    """A :class:`Design` of a controller (preset name, TOML, dict or Controller) against a plant."""
    return Design(load_controller(ctrl, overrides), plant)
