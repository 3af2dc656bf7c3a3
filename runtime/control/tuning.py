"""Gradient-based controller tuning: IPOPT on the exact sampled closed loop.

The plant is ZOH-discretized (exact for a torque held over each sample) and the controller is
discrete, so the sampled closed loop of a slew is the recursion

    x_{k+1} = Ad x_k + Bd v_k,   xc_{k+1} = Ac(g) xc_k + Bc(g) w_k,   v_k = Cc(g) xc_k + Dc(g) w_k

with w_k = (r_k, Cy x_k). It is built once as a CasADi ``mapaccum`` over the samples with the
gains g symbolic, so objective, constraints and their derivatives are exact. IPOPT solves

    min  J(g)/J(g₀),  J = Σ_plants ise_tip · Σ_{k<N} e_k² T + effort · Σ v_k² T + settling · ...
    s.t. |v_k| / u_max ≤ 1                       every sample and plant (the loop never saturates)
         log|1 + L(e^{jω_iT})|² ≥ 2 log m_min     every grid frequency ω_i (loop at the plant input)
         ζ_eff(poles) ≥ ζ_min                     the smallest damping ratios below the bandwidth
         log ρ̂(A_cl) / T ≤ -σ_min                 decay rate, certified by Gelfand's bound
         g within :func:`.requirements.gain_bounds`

in scaled variables: positive gains as z = ln(g/g₀), signed ones as g/s. The requirements
(m_min = 0.5, ζ_min = 0.05 below 2 ω₁, σ_min = 0.1 1/s) are those of
:mod:`.requirements`; the start is backed off until it meets them (:func:`.requirements.back_off`),
and after IPOPT the result is checked on a denser grid: a frequency where |1 + L| dips below
m_min between grid points is added to the grid and IPOPT restarts from the result.
e_k = tip_k - c r_k (tip error against the reference; c = tip of a unit rigid rotation).
A regulator (rate feedback) has r = 0 and is excited by a maneuver d_k on a disturbance input
(x_{k+1} gains Bwd d_k); its e_k is its first fed-back output (e.g. the tip deflection), and the
term ``residual`` weighs e_k² only once the maneuver is over (residual vibration energy).
"""
from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import ConfigError, SolverError
from .closed_loop import closed_loop, plant_response, frequency_grid
from .constraints import Damping, log_spectral_bound, return_difference
from .progress import IterationPrinter as _Iter
from .design import Design
from .requirements import Requirements, assess, back_off, gain_bounds
from .simulation import excitation, simulate_discrete

TERMS = ("ise_tip", "effort", "settling", "ise_hub", "residual")
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
DAMPING_ROWS = 8
# the constraints ask a little more than the requirements, so that a result on a constraint
# still meets them on the denser check grid (and to the IPOPT tolerance)
MARGIN_SLACK, DAMPING_SLACK = 0.01, 1e-3


def parse_objective(text: str) -> dict:
    """``"ise_tip"``, ``"ise_tip+1e-3*effort+settling"`` -> {term: weight}."""
    if not isinstance(text, str) or not text.strip():
        raise ConfigError("--objective is empty")
    out = {}
    for part in text.replace(" ", "").split("+"):
        m = re.fullmatch(r"(?:([0-9.]+(?:[eE][+-]?[0-9]+)?)\*)?([a-z_]+)", part)
        if not m or m.group(2) not in TERMS:
            raise ConfigError(f"bad objective term {part!r} (terms: {', '.join(TERMS)}, "
                              f"e.g. ise_tip+1e-3*effort)")
        try:
            w = float(m.group(1)) if m.group(1) else 1.0
        except ValueError:
            raise ConfigError(f"bad objective weight in {part!r}") from None
        if not math.isfinite(w) or w < 0:
            raise ConfigError(f"objective weight must be >= 0: {part!r}")
        out[m.group(2)] = out.get(m.group(2), 0.0) + w
    return out


@dataclass
class Slew:
    """The reference a controller is tuned (and simulated, and exported) for."""
    amplitude: float = 0.5      # [rad]
    move_time: float = 0.5      # [s]
    horizon: float = 1.5        # [s]
    profile: str = "cycloidal"  # cycloidal | step | maneuver
    maneuver: str | None = None  # name of the configuration's maneuver (profile "maneuver")

    def as_dict(self):
        if self.profile == "maneuver":
            return {"profile": "maneuver", "maneuver": self.maneuver, "horizon": self.horizon}
        return {"profile": self.profile, "amplitude": self.amplitude,
                "move_time": self.move_time, "horizon": self.horizon}


@dataclass
class TuneResult:
    gains: dict
    gains_initial: dict
    objective_initial: float
    objective_final: float
    iterations: int
    status: str
    success: bool
    evaluations: dict
    wall_time: float
    realization: object
    closed_loop_poles: list          # nominal plant, z-plane
    checks: list = field(default_factory=list)   # per plant: assess() + u_peak
    violation_initial: dict = field(default_factory=dict)
    bounds: dict = field(default_factory=dict)
    on_bounds: list = field(default_factory=list)
    start_met_requirements: bool = True
    problem: object = None


class TuneProblem:
    """The slew objective and constraints as CasADi functions of the scaled decision vector."""

    def __init__(self, design: Design, plants, objective: dict, slew: Slew,
                 req: Requirements | None = None, extra_omega=(), progress=None):
        self.design, self.plants, self.obj, self.slew = design, list(plants), objective, slew
        self.req = req or Requirements()
        ctrl = design.ctrl
        self.ts = ctrl.sample_time
        self.u_max = ctrl.u_max
        self.excitation = excitation(design.plant, slew, self.ts)
        self.t, self.r = self.excitation.t, self.excitation.r
        self.N = len(self.t) - 1
        self.names = [k for k in design.gain_names if k in design.tunable]
        if not self.names:
            raise ConfigError("nothing to tune")
        self.bounds = gain_bounds(design)
        g0 = {k: min(max(float(design.gains[k]), self.bounds[k][0]), self.bounds[k][1])
              for k in design.gain_names}
        self.g_fixed = np.array([g0[k] for k in design.gain_names], float)
        lo = np.array([self.bounds[k][0] for k in self.names])
        hi = np.array([self.bounds[k][1] for k in self.names])
        start = np.array([g0[k] for k in self.names])
        self.log = (lo > 0) & (start > 0)
        self.scale = np.where(self.log, start, np.maximum(np.abs(start), (hi - lo) / 200))
        self.z0 = np.where(self.log, 0.0, start / self.scale)
        with np.errstate(divide="ignore"):
            self.lbz = np.where(self.log, np.log(np.maximum(lo, 1e-300) / self.scale),
                                lo / self.scale)
            self.ubz = np.where(self.log, np.log(hi / self.scale), hi / self.scale)
        self.extra_omega = np.asarray(extra_omega, float)
        self._progress = progress
        self._build()

    def gains_of(self, z):
        g = self.g_fixed.copy()
        idx = [self.design.gain_names.index(k) for k in self.names]
        z = np.asarray(z, float)
        g[idx] = np.where(self.log, np.exp(z), z) * self.scale
        return dict(zip(self.design.gain_names, g.tolist()))

    def _gvec(self, z):
        parts = []
        for k, val in zip(self.design.gain_names, self.g_fixed):
            if k in self.names:
                i = self.names.index(k)
                parts.append((ca.exp(z[i]) if self.log[i] else z[i]) * self.scale[i])
            else:
                parts.append(ca.MX(val))
        return ca.vertcat(*parts)

    def _slew_cost(self, P, mats):
        """(Σ stage cost, v row) of the sampled slew on plant P (CasADi mapaccum)."""
        Ac, Bc, Cc, Dc = mats
        outs = self.design.outputs
        Ad, Bd, Bwd = P.discrete_all(self.ts)
        Cy = ca.DM(P.output_rows(outs))
        tip = outs[0] if P.regulator else P.tip or P.hub
        it = P.outputs.index(tip)
        ih = P.outputs.index(P.hub) if P.hub else it
        ct, ch = ca.DM(P.C[it:it + 1]), ca.DM(P.C[ih:ih + 1])
        yt, yh = float(P.y_ref[it]), float(P.y_ref[ih])
        nx, nc = P.nx, Ac.shape[0]
        X = ca.MX.sym("X", nx + nc)
        nd = Bwd.shape[1] if self.excitation.d is not None else 0
        rt = ca.MX.sym("rt", 2 + nd)
        G = [ca.MX.sym(n, *m.shape) for n, m in zip(("Ac", "Bc", "Cc", "Dc"), mats)]
        x, xc = X[:nx], X[nx:]
        w = ca.vertcat(rt[0], ca.mtimes(Cy, x))
        v = ca.mtimes(G[2], xc) + ca.mtimes(G[3], w)
        e_tip = ca.mtimes(ct, x) - yt * rt[0]
        e_hub = ca.mtimes(ch, x) - yh * rt[0]
        end = self.excitation.end
        late = ca.fmax(rt[1] - end, 0)
        after = ca.if_else(rt[1] >= end - 1e-9 * self.ts, 1, 0)
        stage = self.ts * (self.obj.get("ise_tip", 0) * e_tip ** 2
                           + self.obj.get("ise_hub", 0) * e_hub ** 2
                           + self.obj.get("effort", 0) * v ** 2
                           + self.obj.get("settling", 0) * late * e_tip ** 2
                           + self.obj.get("residual", 0) * after * e_tip ** 2)
        xn = ca.mtimes(ca.DM(Ad), x) + ca.DM(Bd) * v
        if nd:
            xn = xn + ca.mtimes(ca.DM(Bwd), rt[2:])
        Xn = ca.vertcat(xn, ca.mtimes(G[0], xc) + ca.mtimes(G[1], w))
        F = ca.Function("step", [X, rt] + G, [Xn, stage, v])
        tr = np.vstack([self.r[:-1], self.t[:-1]]
                       + ([self.excitation.d[:-1].T] if nd else []))
        _, stages, vs = F.mapaccum("loop", self.N)(ca.DM.zeros(nx + nc), ca.DM(tr), *mats)
        Acl = ca.vertcat(ca.horzcat(ca.DM(Ad) + ca.mtimes(ca.DM(Bd), ca.mtimes(Dc[:, 1:], Cy)),
                                    ca.mtimes(ca.DM(Bd), Cc)),
                         ca.horzcat(ca.mtimes(Bc[:, 1:], Cy), Ac))
        return ca.sum2(stages), vs, Acl

    def _build(self):
        z = ca.MX.sym("z", len(self.names))
        Ac, Bc, Cc, Dc, _ = self.design.function(self._gvec(z))
        req, ts = self.req, self.ts
        J = 0
        cons = []           # (kind, expression, lower, upper)
        self.grids = []
        for k, P in enumerate(self.plants):
            Jk, vs, Acl = self._slew_cost(P, (Ac, Bc, Cc, Dc))
            J = J + Jk
            if math.isfinite(self.u_max):
                cons.append(("torque", vs.T / self.u_max, -1.0 + 1e-6, 1.0 - 1e-6))
            w = np.unique(np.r_[frequency_grid(P, ts), self.extra_omega])
            w = w[(w > 0) & (w < math.pi / ts)]
            self.grids.append(w)
            Pz = plant_response(P, self.design.outputs, ts, w)
            rd = return_difference(Ac, Bc[:, 1:], Cc, Dc[:, 1:], Pz, w, ts)
            cons.append(("margin", rd, 2 * math.log(req.min_margin * (1 + MARGIN_SLACK)),
                         math.inf))
            # decay: log ρ̂ / T ≤ -σ_min, in units of ω₁ (order 1)
            cons.append(("decay", log_spectral_bound(Acl) / (ts * P.omega1), -math.inf,
                         -req.min_decay / P.omega1))
            fA = ca.Function(f"A{k}", [z], [ca.vec(Acl)])
            dA = ca.Function(f"dA{k}", [z], [ca.jacobian(ca.vec(Acl), z)])
            cb = Damping(f"damping{k}", fA, dA, DAMPING_ROWS, ts, req.band(P), len(self.names))
            self.__dict__.setdefault("_callbacks", []).append(cb)
            cons.append(("damping", cb(z), req.min_damping + DAMPING_SLACK, math.inf))
        self.J = ca.Function("J", [z], [J / len(self.plants)])
        self.z = z
        self.g_expr = ca.vertcat(*[c for _, c, _, _ in cons])
        self.kinds = [(kind, c.shape[0]) for kind, c, _, _ in cons]
        self.lbg = np.concatenate([np.full(c.shape[0], lb) for _, c, lb, _ in cons])
        self.ubg = np.concatenate([np.full(c.shape[0], ub) for _, c, _, ub in cons])
        self.G = ca.Function("g", [z], [self.g_expr])
        J0 = self.objective(self.z0)
        self.J0 = J0 if math.isfinite(J0) and J0 > 0 else 1.0

    # -- evaluation helpers (shared with the derivative-free comparison) -----------------------
    def objective(self, z):
        return float(self.J(z))

    def violations(self, z):
        """Largest violation per constraint kind at z (0 when satisfied)."""
        gv = np.asarray(self.G(z)).ravel()
        viol = np.maximum(gv - self.ubg, 0) + np.maximum(self.lbg - gv, 0)
        viol = np.where(np.isfinite(viol), viol, np.inf)
        out, i = {}, 0
        for kind, n in self.kinds:
            out[kind] = max(out.get(kind, 0.0), float(np.max(viol[i:i + n])) if n else 0.0)
            i += n
        return out

    def penalized(self, z, weight=1e4):
        """J/J₀ + quadratic penalty on constraint and bound violations (for Nelder–Mead)."""
        z = np.asarray(z, float)
        gv = np.asarray(self.G(z)).ravel()
        viol = np.maximum(gv - self.ubg, 0) + np.maximum(self.lbg - gv, 0)
        viol = np.where(np.isfinite(viol), viol, 1e6)
        bound = np.maximum(self.lbz - z, 0) + np.maximum(z - self.ubz, 0)
        J = self.objective(z) / self.J0
        J = J if math.isfinite(J) else 1e12
        return J + weight * (float(np.sum(viol ** 2)) + float(np.sum(bound ** 2)))

    def solve(self, z0=None, max_iter=200, tol=1e-6, print_level=0):
        nlp = {"x": self.z, "f": self.J(self.z) / self.J0, "g": self.g_expr}
        opts = {"ipopt.max_iter": max_iter, "ipopt.tol": tol, "ipopt.print_level": print_level,
                "ipopt.acceptable_tol": 1e3 * tol, "ipopt.acceptable_iter": 5,
                "ipopt.hessian_approximation": "limited-memory", "ipopt.mu_strategy": "monotone",
                "print_time": False, "ipopt.sb": "yes"}
        if self._progress:
            opts["iteration_callback"] = self._iter_cb = _Iter(self.z.shape[0],
                                                               self.g_expr.shape[0],
                                                               self._progress)
        S = ca.nlpsol("tune", "ipopt", nlp, opts)
        t0 = time.perf_counter()
        try:
            sol = S(x0=self.z0 if z0 is None else z0, lbx=self.lbz, ubx=self.ubz,
                    lbg=self.lbg, ubg=self.ubg)
        except RuntimeError as exc:
            raise SolverError(f"tune: IPOPT failed: {str(exc).splitlines()[0]}") from None
        wall = time.perf_counter() - t0
        return np.asarray(sol["x"]).ravel(), float(sol["f"]) * self.J0, S.stats(), wall


def tune(design: Design, plants=None, objective="ise_tip", slew: Slew | None = None,
         req: Requirements | None = None, max_iter=500, refinements=3, progress=None):
    """Tune the design's gains; returns a :class:`TuneResult` (nominal plant first).

    ``success`` means IPOPT converged (:data:`SUCCESS`) *and* the result meets ``req`` on the
    dense check of every plant and the torque limit on every slew."""
    plants = plants or [design.plant]
    req = req or Requirements()
    obj = parse_objective(objective) if isinstance(objective, str) else objective
    slew = slew or Slew()
    _observer_check(design, req)
    g_start, _checks, met = back_off(design, plants, req)
    if progress and g_start != design.gains:
        progress("start backed off to meet the requirements" if met else
                 "no backed-off start meets the requirements: IPOPT restores feasibility")
    design.set_gains(g_start)
    extra, zf, total_iter, wall, ev = [], None, 0, 0.0, {}
    for _round in range(refinements + 1):
        if progress:
            n = len(excitation(design.plant, slew, design.ctrl.sample_time).t) - 1
            progress(f"building the closed-loop {'maneuver' if slew.profile == 'maneuver' else 'slew'}"
                     f" ({n} samples x {len(plants)} plant(s)) with exact derivatives")
        prob = TuneProblem(design, plants, obj, slew, req, extra, progress)
        if zf is None:
            z0 = prob.z0
            J0 = prob.objective(z0)
            viol0 = prob.violations(z0)
        zf, Jf, st, w = prob.solve(z0=None if _round == 0 else _z_in(prob, gains),
                                   max_iter=max_iter)
        total_iter += int(st.get("iter_count", 0))
        wall += w
        for k in ("n_call_nlp_f", "n_call_nlp_grad_f", "n_call_nlp_g", "n_call_nlp_jac_g"):
            ev[k] = ev.get(k, 0) + int(st.get(k, 0))
        gains = prob.gains_of(zf)
        real = design.realize(gains)
        checks = [assess(P, real, req) for P in plants]
        dips = [c["w_min_return_difference"] for c in checks if "margin" in c["violations"]]
        if not dips or st.get("return_status") not in SUCCESS:
            break
        extra += [w * f for w in dips for f in (0.999, 1.0, 1.001)]
    status = str(st.get("return_status"))
    for P, c in zip(plants, checks):
        tr = simulate_discrete(P, real, prob.r, saturate=False, d=prob.excitation.d)
        c["u_peak"] = float(np.max(np.abs(tr.u)))
        if c["u_peak"] > real.u_max * (1 + 1e-6):
            c["violations"]["torque"] = c["u_peak"] - real.u_max
            c["ok"] = False
    on = [k for i, k in enumerate(prob.names)
          if min(zf[i] - prob.lbz[i], prob.ubz[i] - zf[i]) <= 1e-4 * max(1.0, abs(zf[i]))]
    cl0 = closed_loop(plants[0], real)
    res = TuneResult(gains, prob.gains_of(prob.z0) if _round == 0 else g_start, J0,
                     prob.objective(zf), total_iter, status,
                     status in SUCCESS and all(c["ok"] for c in checks), ev, wall, real,
                     [[float(p.real), float(p.imag)] for p in cl0.poles], checks, viol0,
                     {k: prob.bounds[k] for k in prob.names}, on, met, prob)
    res.gains_initial = dict(g_start)
    return res


def _z_in(prob, gains):
    """Decision vector of given gains in ``prob``'s scaling (clipped into its bounds)."""
    g = np.array([gains[k] for k in prob.names])
    z = np.where(prob.log, np.log(np.maximum(g, 1e-300) / prob.scale), g / prob.scale)
    return np.clip(z, prob.lbz, prob.ubz)


def _observer_check(design: Design, req: Requirements):
    """LQG: the Kalman predictor's poles eig(A - L C) are closed-loop poles (separation) fixed
    by the noise options, not by the tuned LQR weights; if one below the bandwidth is damped
    less than ζ_min no gains can meet the requirement — say so before IPOPT tries."""
    if design.ctrl.kind != "lqg":
        return
    ts = design.ctrl.sample_time
    ev = np.linalg.eigvals(design.Am - design.L @ design.Cy)
    if design.ctrl.time_domain == "continuous":
        ev = np.exp(ev * ts)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(ev.astype(complex)) / ts
    s = s[np.isfinite(s) & (np.abs(s) < req.band(design.plant))]
    if len(s):
        zeta = -s.real / np.abs(s)
        j = int(np.argmin(zeta))
        if zeta[j] < req.min_damping:
            raise ConfigError(
                f"lqg {design.ctrl.name}: the Kalman predictor pole at {abs(s[j]):.4g} rad/s "
                f"has damping {zeta[j]:.3g} < {req.min_damping:g}; it is set by the noise "
                f"options (w_process, v_theta, v_tip), not by the tuned weights: change them "
                f"or --min-damping")
