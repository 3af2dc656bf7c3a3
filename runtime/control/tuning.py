"""Gradient-based controller tuning: IPOPT on the exact sampled closed loop.

The plant is ZOH-discretized (exact for a torque held over each sample) and the controller is
discrete, so the sampled closed loop of a slew is the recursion

    x_{k+1} = Ad x_k + Bd v_k,   xc_{k+1} = Ac(g) xc_k + Bc(g) w_k,   v_k = Cc(g) xc_k + Dc(g) w_k

with w_k = (r_k, Cy x_k). It is built once as a CasADi ``mapaccum`` over the samples with the
gains g symbolic, so objective, constraints and their derivatives (reverse-mode AD) are exact.
IPOPT (``casadi.nlpsol``) solves

    min  Σ_plants  ise_tip · Σ e_k² T + effort · Σ v_k² T + settling · Σ_{t_k > t_move} (t_k - t_move) e_k² T
    s.t. |v_k| ≤ u_max for every sample and plant        (actuator limit: the tuned loop never saturates)
         ρ̂(A_cl) ≤ exp(-σ_min T) for every plant          (stability / decay rate, certified: see below)
         ζ(first flexible poles) ≥ ζ_min                  (optional; exact eigenvalue sensitivities)

e_k = tip_k - c r_k (tip error against the reference; c = tip of a unit rigid rotation).

Stability uses Gelfand's formula: ρ(A) ≤ ‖A^M‖_F^(1/M) for every M, with equality as M → ∞.
ρ̂ = ‖A^M‖_F^(1/M) for M = 2^20 is computed by 20 normalized squarings (smooth in g, no
overflow), so ρ̂ ≤ ρ_max certifies ρ ≤ ρ_max. Damping constraints use a CasADi Callback whose
Jacobian is the analytic eigenvalue derivative dλ = wᴴ dA v / wᴴ v (then IPOPT uses a
limited-memory Hessian).
"""
from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import ConfigError, SolverError
from .closed_loop import closed_loop, flexible_damping
from .controllers import NONNEGATIVE
from .design import Design
from .realization import Realization
from .simulation import simulate_discrete, slew as reference

TERMS = ("ise_tip", "effort", "settling", "ise_hub")
SQUARINGS = 20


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
        w = float(m.group(1)) if m.group(1) else 1.0
        if not math.isfinite(w) or w < 0:
            raise ConfigError(f"objective weight must be >= 0: {part!r}")
        out[m.group(2)] = out.get(m.group(2), 0.0) + w
    return out


@dataclass
class Slew:
    amplitude: float = 0.5
    move_time: float = 0.5
    horizon: float = 1.5
    profile: str = "cycloidal"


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
    realization: Realization
    closed_loop_poles: list          # nominal plant, z-plane
    checks: list = field(default_factory=list)   # per plant: stable, rho, damping, u_peak
    violation_initial: dict = field(default_factory=dict)   # max violation by constraint kind


class TuneProblem:
    """The slew objective and constraints as CasADi functions of the scaled decision vector."""

    def __init__(self, design: Design, plants, objective: dict, slew: Slew,
                 min_damping: float | None = None, damping_modes: int = 1,
                 min_decay: float = 0.0, span: float = 100.0, progress=None):
        self.design, self.plants, self.obj, self.slew = design, list(plants), objective, slew
        ctrl = design.ctrl
        self.ts = ctrl.sample_time
        self.u_max = ctrl.u_max
        self.t, self.r = reference(slew.amplitude, slew.move_time, slew.horizon, self.ts, slew.profile)
        self.N = len(self.t) - 1
        self.names = [k for k in design.gain_names if k in design.tunable]
        if not self.names:
            raise ConfigError("nothing to tune")
        g0 = np.array([design.gains[k] for k in design.gain_names], float)
        self.g_fixed = g0
        # positive gains in log space (scale-free, bounded to a factor `span` around the
        # start), signed or zero-start gains linear with the start (or 1) as scale
        self.log = np.array([k in NONNEGATIVE and design.gains[k] > 0 for k in self.names])
        self.scale = np.array([abs(design.gains[k]) or 1.0 for k in self.names])
        self.z0 = np.where(self.log, 0.0, [design.gains[k] for k in self.names] / self.scale)
        lspan = math.log(span)
        self.lbz = np.where(self.log, -lspan, -span)
        self.ubz = np.where(self.log, lspan, span)
        self.rho_max = math.exp(-min_decay * self.ts) * (1 - 1e-9)
        self.min_damping, self.damping_modes = min_damping, damping_modes
        self._progress = progress
        self._build()

    def gains_of(self, z):
        g = self.g_fixed.copy()
        idx = [self.design.gain_names.index(k) for k in self.names]
        z = np.asarray(z, float)
        g[idx] = np.where(self.log, np.exp(z), z) * self.scale
        return dict(zip(self.design.gain_names, g.tolist()))

    def _gvec(self, z):
        """Full gain vector (MX) from the decision vector z."""
        parts = []
        for k, val in zip(self.design.gain_names, self.g_fixed):
            if k in self.names:
                i = self.names.index(k)
                parts.append((ca.exp(z[i]) if self.log[i] else z[i]) * self.scale[i])
            else:
                parts.append(ca.MX(val))
        return ca.vertcat(*parts)

    def _build(self):
        nz = len(self.names)
        z = ca.MX.sym("z", nz)
        Ac, Bc, Cc, Dc, _ = self.design.function(self._gvec(z))
        outs = self.design.outputs
        J = 0
        cons, self.closed_loops = [], []
        tr = np.vstack([self.r[:-1], self.t[:-1]])
        for P in self.plants:
            Ad, Bd = P.discrete(self.ts)
            Cy = ca.DM(P.output_rows(outs))
            tip = P.tip or P.hub
            it, ih = P.outputs.index(tip), P.outputs.index(P.hub)
            ct, ch = ca.DM(P.C[it:it + 1]), ca.DM(P.C[ih:ih + 1])
            yt, yh = float(P.y_ref[it]), float(P.y_ref[ih])
            nx, nc = P.nx, self.design.function.size1_out(0)
            X = ca.MX.sym("X", nx + nc)
            rt = ca.MX.sym("rt", 2)
            G = [ca.MX.sym(n, *sh) for n, sh in (("Ac", Ac.shape), ("Bc", Bc.shape),
                                                ("Cc", Cc.shape), ("Dc", Dc.shape))]
            x, xc = X[:nx], X[nx:]
            w = ca.vertcat(rt[0], ca.mtimes(Cy, x))
            v = ca.mtimes(G[2], xc) + ca.mtimes(G[3], w)
            e_tip = ca.mtimes(ct, x) - yt * rt[0]
            e_hub = ca.mtimes(ch, x) - yh * rt[0]
            late = ca.fmax(rt[1] - self.slew.move_time, 0)
            stage = self.ts * (self.obj.get("ise_tip", 0) * e_tip ** 2
                               + self.obj.get("ise_hub", 0) * e_hub ** 2
                               + self.obj.get("effort", 0) * v ** 2
                               + self.obj.get("settling", 0) * late * e_tip ** 2)
            Xn = ca.vertcat(ca.mtimes(ca.DM(Ad), x) + ca.DM(Bd) * v,
                            ca.mtimes(G[0], xc) + ca.mtimes(G[1], w))
            F = ca.Function("step", [X, rt] + G, [Xn, stage, v])
            acc = F.mapaccum("loop", self.N)
            _, stages, vs = acc(ca.DM.zeros(nx + nc), ca.DM(tr), Ac, Bc, Cc, Dc)
            J = J + ca.sum2(stages)
            if math.isfinite(self.u_max):
                cons.append(("u", vs.T))
            # closed-loop matrix and its Gelfand spectral-radius bound
            Acl = ca.vertcat(ca.horzcat(ca.DM(Ad) + ca.mtimes(ca.DM(Bd), ca.mtimes(Dc[:, 1:], Cy)),
                                        ca.mtimes(ca.DM(Bd), Cc)),
                             ca.horzcat(ca.mtimes(Bc[:, 1:], Cy), Ac))
            self.closed_loops.append(Acl)
            cons.append(("rho", log_spectral_bound(Acl, SQUARINGS)))
        J = J / len(self.plants)
        self.J = ca.Function("J", [z], [J])
        g = ca.vertcat(*[c for _, c in cons]) if cons else ca.MX(0, 1)
        self.lbg, self.ubg = [], []
        self.kinds = [("torque" if k == "u" else "stability", c.shape[0]) for k, c in cons]
        for kind, c in cons:
            n = c.shape[0]
            if kind == "u":
                self.lbg += [-self.u_max] * n
                self.ubg += [self.u_max] * n
            else:
                self.lbg += [-np.inf] * n
                self.ubg += [math.log(self.rho_max)] * n
        self.g_expr, self.z = g, z
        self.G = ca.Function("g", [z], [g])
        self.Acl = ca.Function("Acl", [z], self.closed_loops)
        if self.min_damping is not None:
            self._damping_callbacks()

    def _damping_callbacks(self):
        z = self.z
        self._damp_cbs = []
        extra = []
        for k, P in enumerate(self.plants):
            fA = ca.Function(f"A{k}", [z], [ca.vec(self.closed_loops[k])])
            dA = ca.Function(f"dA{k}", [z], [ca.jacobian(ca.vec(self.closed_loops[k]), z)])
            ev = np.linalg.eigvals(P.A)
            ev = ev[ev.imag > 1e-6]
            targets = ev[np.argsort(ev.imag)][:self.damping_modes]
            cb = _Damping(f"damping{k}", fA, dA, targets, self.ts, len(self.names))
            self._damp_cbs.append(cb)
            extra.append(cb(z))
        self.g_expr = ca.vertcat(self.g_expr, *extra)
        n = sum(e.shape[0] for e in extra)
        self.kinds.append(("damping", n))
        self.lbg += [self.min_damping] * n
        self.ubg += [np.inf] * n
        self.G = ca.Function("g", [z], [self.g_expr])

    # -- evaluation helpers (shared with the derivative-free comparison) -----------------------
    def objective(self, z):
        return float(self.J(z))

    def violations(self, z):
        """Largest violation per constraint kind at z (0 when satisfied)."""
        gv = np.asarray(self.G(z)).ravel()
        lb, ub = np.asarray(self.lbg), np.asarray(self.ubg)
        viol = np.maximum(gv - ub, 0) + np.maximum(lb - gv, 0)
        viol = np.where(np.isfinite(viol), viol, np.inf)
        out, i = {}, 0
        for kind, n in self.kinds:
            out[kind] = max(out.get(kind, 0.0), float(np.max(viol[i:i + n])) if n else 0.0)
            i += n
        return out

    def penalized(self, z, weight=1e4):
        """Objective + quadratic penalty on constraint violations (for Nelder–Mead)."""
        gv = np.asarray(self.G(z)).ravel()
        lb, ub = np.asarray(self.lbg), np.asarray(self.ubg)
        viol = np.maximum(gv - ub, 0) + np.maximum(lb - gv, 0)
        viol = np.where(np.isfinite(viol), viol, 1e6)
        z = np.asarray(z, float)
        bound = np.maximum(self.lbz - z, 0) + np.maximum(z - self.ubz, 0)
        return self.objective(z) + weight * (float(np.sum(viol ** 2)) + float(np.sum(bound ** 2)))

    def solve(self, max_iter=100, tol=None, hessian=None, print_level=0):
        hessian = hessian or ("limited-memory" if self.min_damping is not None else "exact")
        # quasi-Newton converges linearly: a relative 1e-6 KKT tolerance (objective to ~1e-9)
        tol = tol or (1e-8 if hessian == "exact" else 1e-6)
        nlp = {"x": self.z, "f": self.J(self.z), "g": self.g_expr}
        opts = {"ipopt.max_iter": max_iter, "ipopt.tol": tol, "ipopt.print_level": print_level,
                "ipopt.acceptable_tol": 1e2 * tol, "ipopt.acceptable_iter": 10,
                "print_time": False, "ipopt.hessian_approximation": hessian,
                "ipopt.sb": "yes"}
        if self._progress:
            prog = self._progress

            class _Iter(ca.Callback):
                def __init__(self, nx, ng):
                    ca.Callback.__init__(self)
                    self.nx, self.ng, self.k = nx, ng, 0
                    self.construct("iter", {})

                def get_n_in(self): return ca.nlpsol_n_out()
                def get_n_out(self): return 1
                def get_name_in(self, i): return ca.nlpsol_out(i)
                def get_name_out(self, i): return "ret"

                def get_sparsity_in(self, i):
                    n = ca.nlpsol_out(i)
                    if n in ("f",):
                        return ca.Sparsity.dense(1)
                    if n in ("x", "lam_x"):
                        return ca.Sparsity.dense(self.nx)
                    if n in ("g", "lam_g"):
                        return ca.Sparsity.dense(self.ng)
                    return ca.Sparsity(0, 0)

                def eval(self, arg):
                    self.k += 1
                    prog(f"ipopt iteration {self.k}: objective {float(arg[1]):.6g}")
                    return [0]

            self._iter_cb = _Iter(self.z.shape[0], self.g_expr.shape[0])
            opts["iteration_callback"] = self._iter_cb
        S = ca.nlpsol("tune", "ipopt", nlp, opts)
        t0 = time.perf_counter()
        sol = S(x0=self.z0, lbx=self.lbz, ubx=self.ubz, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        st = S.stats()
        return np.asarray(sol["x"]).ravel(), float(sol["f"]), st, wall


class _Damping(ca.Callback):
    """ζ of the closed-loop poles nearest given open-loop flexible poles, with exact Jacobian."""

    def __init__(self, name, fA, dA, targets, ts, nz, jac=False):
        ca.Callback.__init__(self)
        self.fA, self.dA, self.targets, self.ts, self.nz = fA, dA, targets, ts, nz
        self.n = int(round(math.sqrt(fA.size1_out(0))))
        self.jac = jac
        self.construct(name, {"enable_fd": False})

    def get_n_in(self): return 1 if not self.jac else 2
    def get_n_out(self): return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.nz) if i == 0 else ca.Sparsity.dense(len(self.targets))

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(len(self.targets)) if not self.jac else \
            ca.Sparsity.dense(len(self.targets), self.nz)

    def _poles(self, z):
        A = np.asarray(self.fA(z)).reshape(self.n, self.n, order="F")
        lam, V = np.linalg.eig(A)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.log(lam.astype(complex)) / self.ts     # z = 0 (delay states): -inf
        picks = []
        for t in self.targets:
            cand = np.where((s.imag > 0) & np.isfinite(s))[0]
            j = cand[np.argmin(np.abs(s[cand] - t))]
            picks.append(j)
        return A, lam, V, s, picks

    def eval(self, arg):
        z = np.asarray(arg[0]).ravel()
        A, lam, V, s, picks = self._poles(z)
        zeta = np.array([-s[j].real / abs(s[j]) for j in picks])
        if not self.jac:
            return [zeta]
        W = np.linalg.inv(V).conj().T        # left eigenvectors: W^H A = Λ W^H
        dA = np.asarray(self.dA(z))           # (n*n, nz), column-major vec
        out = np.zeros((len(picks), self.nz))
        for r, j in enumerate(picks):
            v, w = V[:, j], W[:, j]
            # dλ/dA_ab = conj(w_a) v_b / (w^H v); vec column-major: index a + n b
            G = np.outer(w.conj(), v) / (w.conj() @ v)
            dlam = G.ravel(order="F") @ dA
            ds = dlam / (lam[j] * self.ts)
            sj = s[j]
            # ζ = -Re s / |s| ; dζ = -(dRe |s| - Re s d|s|) / |s|², d|s| = Re(conj(s) ds)/|s|
            dabs = (np.conj(sj) * ds).real / abs(sj)
            out[r] = -(ds.real * abs(sj) - sj.real * dabs) / abs(sj) ** 2
        return [out]

    def has_jacobian(self): return not self.jac

    def get_jacobian(self, name, inames, onames, opts):
        self._jcb = _Damping(name, self.fA, self.dA, self.targets, self.ts, self.nz, jac=True)
        x = ca.MX.sym("x", self.nz)
        out = ca.MX.sym("out", ca.Sparsity(len(self.targets), 1))
        return ca.Function(name, [x, out], [self._jcb(x, ca.MX.zeros(len(self.targets)))],
                           inames, onames)


def log_spectral_bound(A, squarings=SQUARINGS):
    """log ‖A^M‖_F / M, M = 2^squarings, by normalized repeated squaring (≥ log ρ(A))."""
    nrm = ca.sqrt(ca.sumsqr(A))
    B = A / nrm
    logn = ca.log(nrm)
    for _ in range(squarings):
        B = ca.mtimes(B, B)
        n = ca.sqrt(ca.sumsqr(B))
        B = B / n
        logn = 2 * logn + ca.log(n)
    return logn / 2 ** squarings


def tune(design: Design, plants=None, objective="ise_tip", slew: Slew | None = None,
         min_damping=None, damping_modes=1, min_decay=0.0, span=100.0, max_iter=100,
         progress=None):
    """Tune the design's gains; returns a :class:`TuneResult` (nominal plant first)."""
    plants = plants or [design.plant]
    obj = parse_objective(objective) if isinstance(objective, str) else objective
    slew = slew or Slew()
    if progress:
        progress(f"building the closed-loop slew ({int(round(slew.horizon / design.ctrl.sample_time))}"
                 f" samples x {len(plants)} plant(s)) with exact derivatives")
    prob = TuneProblem(design, plants, obj, slew, min_damping, damping_modes, min_decay,
                       span, progress)
    J0 = prob.objective(prob.z0)
    zf, Jf, st, wall = prob.solve(max_iter=max_iter)
    gains = prob.gains_of(zf)
    real = design.realize(gains)
    checks = []
    for P in plants:
        cl = closed_loop(P, real)
        tr = simulate_discrete(P, real, prob.r, saturate=False)
        checks.append({"stable": cl.stable, "spectral_radius": float(np.max(np.abs(cl.poles))),
                       "flexible_damping": flexible_damping(P, cl, max(2, damping_modes)),
                       "u_peak": float(np.max(np.abs(tr.u)))})
    cl0 = closed_loop(plants[0], real)
    ev = {k: int(st.get(k, 0)) for k in ("n_call_nlp_f", "n_call_nlp_grad_f", "n_call_nlp_g",
                                          "n_call_nlp_jac_g", "n_call_nlp_hess_l")}
    res = TuneResult(gains, prob.gains_of(prob.z0), J0, Jf, int(st.get("iter_count", 0)),
                     str(st.get("return_status")), bool(st.get("success")), ev, wall, real,
                     [[float(p.real), float(p.imag)] for p in cl0.poles], checks)
    res.violation_initial = prob.violations(prob.z0)
    res.problem = prob
    return res
