"""The user-facing model: eigenvalues, zeros, mode shapes, state space, frequency response,
simulation — one configuration, one method.

    model = flexsym.load("hub_beam", method="exact")      # or assumed_modes / system_modes / fem
    model.eigenvalues(4)                                  # λ of the first 4 flexible modes
    model.frequency_response(w, output="tip")             # exact transcendental y(L)/u (iω)

Methods:
- ``exact``: roots of D(λ) = det M(λ); transfer functions C M(λ)⁻¹ b (no truncation).
- ``system_modes``: exact eigenfunctions incl. the rigid mode, normalised to unit modal mass
  (J φ'(0)² + ∫ρAφ² dx + tip bodies = 1); q̈ₖ + 2ζωₖq̇ₖ + ωₖ²qₖ = φₖ'(0)u.
- ``assumed_modes`` (n cantilever modes) and ``fem`` (n Hermite elements): M q̈ + K q = B u.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg as sla

from ..derive.admissible import gauss_legendre
from ..derive.config import load_config
from .errors import ConfigError
from .options import MAX_ZEROS, check_count, check_response, check_simulation, check_zeta
from . import loader
from .roots import det_and_derivative, find_roots

METHODS = ("exact", "assumed_modes", "system_modes", "fem")
ROOT_LAM_MIN, ROOT_STEP, ROOT_TOL = 1e-4, 0.05, 1e-13   # grid ≪ root spacing (≈ π)


@dataclass
class Mode:
    lam: float
    omega: float
    z: np.ndarray          # exact-solution unknowns (c1..c4, Θ), unit modal mass
    phi0: float            # φ(0)  (inertial displacement at the root, = RΘ)
    dphi0: float           # φ'(0) (= Θ, the hub angle of the mode)
    phiL: float            # φ(L)  (inertial tip displacement)


class Model:
    def __init__(self, config, method="exact", n=None, backend="compiled", assumptions=None,
                 progress=None):
        if method not in METHODS:
            raise ConfigError(f"unknown method {method!r} (known: {', '.join(METHODS)})")
        if backend not in ("compiled", "casadi"):
            raise ConfigError(f"unknown backend {backend!r} (compiled or casadi)")
        self.config = load_config(config, assumptions) if isinstance(config, str) else config
        self.method = method
        self.folder, self.digest = loader.artifacts(self.config, progress)
        self.module = loader.module(str(self.folder), self.digest)
        self.dims = self.module.DIMS
        default_n = {"assumed_modes": self.dims["modes"], "fem": self.dims["elements"],
                     "system_modes": self.dims["system_modes"], "exact": 0}[method]
        self.n = int(n) if n is not None else default_n
        if method == "assumed_modes" and not self.dims.get("has_assumed_modes", True):
            raise ConfigError(f"{self.config.name}: assumed modes are derived for a hub and one "
                              "beam only; use fem or system_modes")
        if method == "assumed_modes" and not 1 <= self.n <= self.dims["max_modes"]:
            raise ConfigError(f"assumed_modes: --modes must be 1..{self.dims['max_modes']}")
        if method in ("fem", "system_modes") and self.n < 1:
            raise ConfigError(f"{method}: --modes must be >= 1")
        self.backend = backend
        self._progress = progress
        self._lib = None
        self._fn = {}
        self._maps = {}
        self.outputs = list(self.module.OUTPUTS)

    # -- what the configuration names (the contract the services code against) ----------
    @property
    def name(self) -> str:
        """The configuration's name (also the prefix of its generated symbols)."""
        return self.config.name

    @property
    def parameter_names(self) -> tuple:
        """Names of the parameter vector p, in order."""
        return tuple(self.module.PARAMETERS)

    @property
    def inputs(self) -> list:
        """Input names, in the order of the columns of B."""
        return list(self.config.inputs)

    def input_kind(self, name: str) -> str:
        return self.config.inputs[name]["kind"]

    def output_kind(self, name: str) -> str:
        """``hub_angle``, ``tip_position``, ``rotor_angle``, ... of an output."""
        self._output_index(name)
        return self.config.outputs[name]["kind"]

    def output_unit(self, name: str) -> str:
        kind = self.output_kind(name)
        return "rad" if kind.endswith("angle") else self.unit_of("length")

    @property
    def parameter_sets(self) -> list:
        return sorted(self.config.parameter_sets)

    @property
    def default_set(self) -> str:
        return self.config.default_set

    def parameter_units(self, set_name: str | None = None) -> dict:
        """{parameter: unit string} of a set (empty strings for dimensionless sets)."""
        return dict(self.config.units(set_name))

    def resolve_parameters(self, set_name=None, overrides=None) -> dict:
        """Validated parameter values {name: value} of a set with overrides (strings/numbers)."""
        return self.config.resolve_parameters(set_name, overrides)

    def unit_of(self, quantity: str) -> str:
        """Unit of ``length``, ``torque``, ``time`` or ``angle`` in this configuration."""
        if quantity == "time":
            return "s"
        if quantity == "angle":
            return "rad"
        text = ""
        for name in [self.default_set] + self.parameter_sets:
            text = " ".join(self.config.units(name).values())
            if "lbf" in text or "kg" in text or "Pa" in text:
                break
        system = ("lbf*in", "in") if "lbf" in text else ("N*m", "m") \
            if ("kg" in text or "Pa" in text) else ("torque units", "length units")
        return {"torque": system[0], "length": system[1]}[quantity]

    def ode_function(self):
        """CasADi Function (x, u, p) -> x' of a Ritz model (assumed modes or FEM), else None."""
        if self.method not in ("assumed_modes", "fem"):
            return None
        return self.module.ode(self.method, self.n)

    # -- functions ------------------------------------------------------------------------
    def function(self, name: str) -> ca.Function:
        """A generated fixed-size Function, from the compiled library or the CasADi module."""
        if name not in self._fn:
            if self.backend == "compiled":
                if self._lib is None:
                    self._lib = str(loader.library(self.folder, self.config.name, self.digest,
                                                   self._progress))
                self._fn[name] = loader.external(self._lib, f"{self.config.name}_{name}")
            else:
                self._fn[name] = getattr(self.module, name)()
        return self._fn[name]

    def _mapped(self, name, N):
        key = (name, N)
        if key not in self._maps:
            self._maps[key] = self.function(name).map(N)
        return self._maps[key]

    def params(self, params=None, set_name=None) -> np.ndarray:
        """Parameter vector p from a dict (any subset, overriding the set) or a vector."""
        if isinstance(params, np.ndarray) and params.ndim == 1:
            return params.astype(float)
        if isinstance(params, dict) and set(self.module.PARAMETERS) <= set(params):
            return np.array([float(params[k]) for k in self.module.PARAMETERS])  # complete set
        values = self.config.resolve_parameters(set_name, params or {})
        return np.array([values[k] for k in self.module.PARAMETERS], float)

    # -- exact ----------------------------------------------------------------------------
    def characteristic(self, lam, p):
        """Batched M, b, C, dM at real λ (arrays with a leading batch axis)."""
        lam = np.atleast_1d(np.asarray(lam, float))
        N = lam.size
        out = self._mapped("characteristic", N)(lam.reshape(1, N), p)
        n, m = self.dims["n_exact"], self.dims["n_outputs"]

        def unstack(a, rows, cols):  # mapped outputs are N blocks side by side
            return np.asarray(a).reshape(rows, N, cols).transpose(1, 0, 2)
        M, b, C, _, dM = (out[i].full() for i in range(5))
        return (unstack(M, n, n), unstack(b, n, 1), unstack(C, m, n), unstack(dM, n, n))

    def phase_rate(self, lam, p):
        """Largest dΛ/dλ over the fields' wavenumbers (1 for a beam, 2√β λ for a shaft)."""
        lam = np.atleast_1d(np.asarray(lam, float))
        rates = self._mapped("characteristic", lam.size)(lam.reshape(1, -1), p)[3].full()
        return np.max(np.abs(rates), axis=0)

    def D(self, lam, p):
        """Scaled characteristic function and its derivative at λ (vectorized)."""
        M, _, _, dM = self.characteristic(lam, p)
        return det_and_derivative(M, dM)

    def omega(self, lam, p):
        lam = np.atleast_1d(np.asarray(lam, float))
        w2 = float(self.function("frequency")(1.0, p))
        return np.sqrt(w2) * lam ** 2

    def lam_from_omega(self, omega, p):
        w2 = float(self.function("frequency")(1.0, p))
        return np.sqrt(np.abs(np.asarray(omega, float)) / np.sqrt(w2))

    def exact_roots(self, k, p, lam_max=None):
        """First k roots of D(λ): in C (compiled backend) or with numpy (casadi backend)."""
        lam_max = lam_max or float(self.config.method_option("exact", "lambda_max", 200))
        if self.backend == "compiled":
            return self.eigenvalues_batch(np.asarray(p, float).reshape(1, -1), k, lam_max)[0]
        roots = find_roots(lambda g: self.D(g, p), k, lam_max=lam_max,
                           rate=lambda g: self.phase_rate(g, p))
        if len(roots) < k:
            raise ConfigError(f"only {len(roots)} roots below lambda_max = {lam_max:g}")
        return roots

    def eigenvalues_batch(self, P, k, lam_max=None, step=ROOT_STEP, tol=ROOT_TOL):
        """First k exact roots for each row of P (points × parameters), all in compiled C."""
        import ctypes
        lam_max = lam_max or float(self.config.method_option("exact", "lambda_max", 200))
        self.function("characteristic")  # builds / checks the library
        h = loader.handle(self._lib, self.config.name)
        P = np.ascontiguousarray(P, dtype=float)
        if P.ndim != 2 or P.shape[1] != self.dims["n_params"]:
            raise ConfigError(f"P must be (points, {self.dims['n_params']})")
        roots = np.zeros((P.shape[0], k))
        found = np.zeros(P.shape[0], dtype=np.intc)
        dp = ctypes.POINTER(ctypes.c_double)
        getattr(h, f"{self.config.name}_eigenvalues_batch")(
            P.shape[0], P.ctypes.data_as(dp), k, ROOT_LAM_MIN, lam_max, step, tol,
            roots.ctypes.data_as(dp), found.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        if np.any(found < k):
            raise ConfigError(f"only {found.min()} roots below lambda_max = {lam_max:g}")
        return roots

    # -- eigenvalues (all methods) ----------------------------------------------------------
    def eigenvalues(self, k=4, params=None):
        """λ of the first k flexible modes (rigid-body modes excluded)."""
        check_count(k, "k")
        p = self.params(params)
        if self.method in ("exact", "system_modes"):
            return self.exact_roots(k, p)
        M, K = self.ritz(p)[:2]
        w2 = flexible_eigenvalues(K, M)
        if len(w2) < k:
            raise ConfigError(f"{self.method} with n = {self.n} has only {len(w2)} flexible modes")
        return self.lam_from_omega(np.sqrt(w2[:k]), p)

    def ritz(self, p):
        if self.method not in ("assumed_modes", "fem"):
            raise ConfigError(f"{self.method} has no M, K matrices")
        name = f"{self.method}:{self.n}"
        if name not in self._fn:
            if self.method == "fem" and self.n == self.dims["elements"] and \
                    self.backend == "compiled":
                self._fn[name] = self.function(f"fem_{self.n}")
            else:
                self._fn[name] = self.module.ritz_matrices(self.method, self.n)
        return [m.full() for m in self._fn[name](p)]

    # -- zeros ------------------------------------------------------------------------------
    def zeros(self, output="tip", k=4, params=None):
        """Transmission zeros of output/u as complex λ (first quadrant, by |λ|).

        Zeros of N(λ) = det[[M, b], [c, 0]]. They are bracketed along rays arg λ = θ (θ = π/4,
        where the tip zeros of a beam lie, and θ = 0 for real zeros), then searched by complex
        Newton (AD derivative) from a polar grid of seeds over the first quadrant for zeros off
        those rays; the polished values are deduplicated.
        """
        check_count(k, "k", MAX_ZEROS)
        p = self.params(params)
        oi = self._output_index(output)
        fc = self.function("characteristic_complex")

        def N_and_dN(lam):
            r = fc(lam.real, lam.imag, p)
            Mr, Mi, br, bi, Cr, Ci, dMr, dMi, dCr, dCi, dbr, dbi = (v.full() for v in r)
            M = Mr + 1j * Mi
            A = np.block([[M, br + 1j * bi], [Cr[oi:oi + 1] + 1j * Ci[oi:oi + 1], np.zeros((1, 1))]])
            dA = np.block([[dMr + 1j * dMi, dbr + 1j * dbi],
                           [dCr[oi:oi + 1] + 1j * dCi[oi:oi + 1], np.zeros((1, 1))]])
            scale = np.max(np.abs(A), axis=1, keepdims=True)
            scale[scale == 0] = 1
            A, dA = A / scale, dA / scale
            Nv = np.linalg.det(A)
            dN = sum(np.linalg.det(np.vstack([A[:i], dA[i:i + 1], A[i + 1:]]))
                     for i in range(A.shape[0]))
            return Nv, dN

        def newton(lam, limit):
            """Complex Newton; (λ, converged) — converged means a step below 1e-12|λ|."""
            for _ in range(60):
                Nv, dN = N_and_dN(lam)
                if dN == 0 or not np.isfinite(dN):
                    return lam, False
                step = Nv / dN
                lam = lam - step
                if abs(lam) > limit:
                    return lam, False
                if abs(step) < 1e-12 * max(1.0, abs(lam)):
                    return lam, abs(N_and_dN(lam)[0]) < 1e-8
            return lam, False

        found = []
        r_max = 4.0 * k + 10
        for angle in (np.pi / 4, 0.0):
            phase = np.exp(1j * angle)
            radii = np.arange(0.05, r_max, 0.05)
            vals = np.array([N_and_dN(r * phase)[0] for r in radii])
            # along the ray N·(phase factor) is real up to rounding when zeros lie on it:
            ref = vals[np.argmax(np.abs(vals))]
            proj = np.real(vals * np.conj(ref) / abs(ref))
            for i in np.nonzero(np.sign(proj[:-1]) * np.sign(proj[1:]) < 0)[0]:
                lam, ok = newton(0.5 * (radii[i] + radii[i + 1]) * phase, 2 * r_max)
                if ok and lam.real > 1e-6:
                    found.append(lam)
        # zeros off those rays, or missed by the sign test: Newton from seeds over the quadrant
        reach = max([abs(z) for z in found][:k] + [4.0 * k]) * 1.05
        for r in np.arange(0.5, reach, 0.5):
            for angle in np.linspace(0.05, np.pi / 2 - 0.05, 7):
                lam, ok = newton(r * np.exp(1j * angle), 2 * reach)
                if ok and abs(lam) <= reach and lam.real > 1e-6 and lam.imag > -1e-9:
                    found.append(complex(lam.real, max(lam.imag, 0.0)))
        uniq = []
        for z in sorted(found, key=abs):
            if abs(z.imag) < 1e-12 * abs(z):   # a real zero: drop the rounding-level imaginary part
                z = complex(z.real, 0.0)
            if all(abs(z - u) > 1e-8 * max(1, abs(z)) for u in uniq):
                uniq.append(z)
        return np.array(uniq[:k])

    def verify_root_count(self, roots, params=None, elements=None):
        """Cross-check exact roots against an FEM of the same energies.

        FEM eigenvalues are Ritz upper bounds converging as h⁴; with enough elements exactly one
        FEM eigenvalue lies in [λₖ, λₖ(1 + 1e-3)] for every exact λₖ and none is left over below
        the last one (FEM may dip 1e-5 below through eigh rounding on fine meshes). Returns a
        list of problems (empty when the count agrees)."""
        p = self.params(params)
        roots = np.asarray(roots, float)
        n_el = elements or max(24, int(4 * roots[-1]))
        fem = Model(self.config, "fem", n_el, "casadi")
        lf = fem.eigenvalues(len(roots) + 2, p)
        problems = []
        below = lf[lf < roots[-1] * (1 + 1e-3)]
        if len(below) != len(roots):
            problems.append(f"{len(roots)} exact roots but {len(below)} FEM roots below "
                            f"{roots[-1]:.6g} ({n_el} elements)")
        else:
            rel = below / roots - 1
            if np.any(rel < -1e-5) or np.any(rel > 1e-3):   # eigh rounding at fine meshes
                problems.append(f"FEM and exact roots disagree (relative {rel.min():.2e}..{rel.max():.2e})")
        return problems

    def _output_index(self, output):
        if output not in self.outputs:
            raise ConfigError(f"unknown output {output!r} (known: {', '.join(self.outputs)})")
        return self.outputs.index(output)

    # -- system modes -----------------------------------------------------------------------
    def mode_shapes(self, k=None, params=None):
        """Unit-modal-mass modes: the rigid mode first, then k flexible ones (exact shapes)."""
        check_count(k, "k", allow_none=True)
        p = self.params(params)
        k = k or self.n or 4
        lams = self.exact_roots(k, p)
        rigid_mass = float(self.function("rigid_mode")(p))
        frame = self.function("mode_basis")
        _, f0 = frame(0.0, 1.0, p)
        _, f1 = frame(1.0, 1.0, p)
        s = 1.0 / np.sqrt(rigid_mass)
        # the rigid mode: every body turns by s, beams ride their frame (z unused)
        modes = [Mode(0.0, 0.0, np.full(self.dims["n_exact"], np.nan), float(f0) * s, s,
                      float(f1) * s)]
        beam = slice(*self.dims["fields"][self.dims["beam"]])
        nodes, weights = gauss_legendre(200)
        kin = self.function("modal_kinetic")
        for lam in lams:
            z = self.null_vector(lam, p)
            dens = kin.map(len(nodes))(nodes.reshape(1, -1), lam, z, p)[0].full().ravel()
            lumped = float(kin(0.0, lam, z, p)[1])
            z = z / np.sqrt(weights @ dens + lumped)
            B0 = frame(0.0, lam, p)[0].full()
            B1 = frame(1.0, lam, p)[0].full()
            if B1[0] @ z[beam] < 0:  # sign convention: positive tip displacement
                z = -z
            modes.append(Mode(float(lam), float(self.omega(lam, p)[0]), z,
                              float(B0[0] @ z[beam]), float(B0[1] @ z[beam]),
                              float(B1[0] @ z[beam])))
        self._rigid_scale = s
        return modes

    def null_vector(self, lam, p):
        """z with M(λ) z = 0 at a root (last right-singular vector, rows equilibrated)."""
        M = self.characteristic(lam, p)[0][0]
        return np.linalg.svd(M / np.max(np.abs(M), axis=1, keepdims=True))[2][-1]

    def field_shape(self, lam, z, xi, p, field, derivative=0):
        """∂ᵏ/∂xᵏ of field ``field`` of the exact solution z at λ, on ξ = x/L_f."""
        name = "mode_basis" if field == self.dims["beam"] else f"mode_basis_{field}"
        B = self.function(name).map(len(xi)).call([xi.reshape(1, -1), lam, p])[0].full()
        lo, hi = self.dims["fields"][field]
        B = B.reshape(B.shape[0], len(xi), hi - lo).transpose(1, 0, 2)
        return B[:, derivative, :] @ z[lo:hi]

    def shape(self, mode: Mode, xi, params=None, derivative=0, field=None):
        """A mode's shape on ξ = x/L_f: the beam's inertial displacement y(x) (default) or
        another field's value (``field="phi"``: shaft twist φ(x))."""
        p = self.params(params)
        xi = np.atleast_1d(np.asarray(xi, float))
        field = field or self.dims["beam"]
        beam = field == self.dims["beam"]
        if mode.lam == 0.0:
            if not beam:
                return np.full(len(xi), mode.dphi0 if derivative == 0 else 0.0)
            frame = self.function("mode_basis").map(len(xi))(xi.reshape(1, -1), 1.0, p)[1]
            return (frame.full().ravel() if derivative == 0 else np.full(len(xi), 1.0)) \
                * mode.dphi0
        return self.field_shape(mode.lam, mode.z, xi, p, field, derivative)

    # -- state space ------------------------------------------------------------------------
    def state_space(self, params=None, zeta=0.0):
        """(A, B, C, D) numpy arrays; modal damping ζ on flexible modes (system modes, Ritz)."""
        check_zeta(zeta)
        p = self.params(params)
        if self.method == "exact":
            raise ConfigError("the exact model is transcendental: use system_modes for a "
                              "state-space truncation")
        if self.method == "system_modes":
            modes = self.mode_shapes(self.n, p)
            m = len(modes)
            w = np.array([md.omega for md in modes])
            A = np.block([[np.zeros((m, m)), np.eye(m)],
                          [-np.diag(w ** 2), -np.diag(2 * zeta * w)]])
            B = np.r_[np.zeros(m), [md.dphi0 for md in modes]].reshape(-1, 1)
            rows = []
            for o in self.outputs:
                kind = self.config.outputs[o]["kind"]
                rows.append([md.dphi0 if kind == "hub_angle" else md.phiL for md in modes])
            C = np.hstack([np.array(rows), np.zeros((len(rows), m))])
            return A, B, C, np.zeros((len(rows), 1))
        M, K, Bq, Cq = self.ritz(p)
        k = M.shape[0]
        Minv_K = np.linalg.solve(M, K)
        Dmp = np.zeros((k, k))
        if zeta:
            w2, V = sla.eigh(K, M)
            w = np.sqrt(np.clip(w2, 0, None))
            Mmodal = V.T @ M
            Dmp = np.linalg.solve(M, Mmodal.T @ np.diag(2 * zeta * w) @ Mmodal)
        A = np.block([[np.zeros((k, k)), np.eye(k)], [-Minv_K, -Dmp]])
        B = np.r_[np.zeros((k, 1)), np.linalg.solve(M, Bq)]
        C = np.hstack([Cq, np.zeros((Cq.shape[0], k))])
        return A, B, C, np.zeros((Cq.shape[0], 1))

    def lti(self, params=None, zeta=0.0):
        import control
        A, B, C, D = self.state_space(params, zeta)
        return control.ss(A, B, C, D, inputs=["u"], outputs=self.outputs)

    # -- frequency response -----------------------------------------------------------------
    def frequency_response(self, omega, output="tip", params=None, zeta=0.0):
        """output/u at s = iω: exact C M(λ)⁻¹ b for ``exact``, else the truncated model."""
        check_response(omega, zeta)
        p = self.params(params)
        oi = self._output_index(output)
        omega = np.asarray(omega, float)
        if self.method == "exact":
            lam = self.lam_from_omega(omega, p)
            M, b, C, _ = self.characteristic(lam, p)
            zsol = np.linalg.solve(M, b)
            return (C[:, oi:oi + 1, :] @ zsol).ravel().astype(complex)
        A, B, C, D = self.state_space(p, zeta)
        out = np.empty(len(omega), complex)
        for i, w in enumerate(omega):
            out[i] = (C[oi] @ np.linalg.solve(1j * w * np.eye(len(A)) - A, B)).item() + D[oi, 0]
        return out

    # -- simulation ---------------------------------------------------------------------------
    def simulate(self, u, t, params=None, zeta=0.0, x0=None, rtol=1e-10, atol=1e-12):
        """Outputs at times t for input u (callable of t, or samples on t held constant over
        each interval), integrated by CasADi's cvodes. Returns (t, y[len(t), n_outputs], x)."""
        check_simulation(u, t, zeta)
        p = self.params(params)
        t = np.asarray(t, float)
        if callable(u):
            uk = np.array([float(u(tt)) for tt in t[:-1]])
        elif np.ndim(u) == 0:
            uk = np.full(len(t) - 1, float(u))
        elif len(u) == len(t):
            uk = np.asarray(u, float)[:-1]      # held over each interval
        else:
            raise ConfigError(f"u: {len(u)} samples for {len(t)} times")
        use_compiled = (self.method == "assumed_modes" and self.n == self.dims["modes"]
                        and not zeta and self.backend == "compiled")
        if use_compiled:
            f = self.function(f"ode_assumed_modes_{self.n}")
            nx = f.size1_in(0)
            xs, us, ps = ca.MX.sym("x", nx), ca.MX.sym("u"), ca.MX.sym("p", len(p))
            dae = {"x": xs, "u": us, "p": ps, "ode": f(xs, us, ps)}
            _, _, C, _ = self.state_space(p)
            pval = p
        else:
            A, B, C, _ = self.state_space(p, zeta)
            nx = A.shape[0]
            xs, us = ca.SX.sym("x", nx), ca.SX.sym("u")
            dae = {"x": xs, "u": us, "ode": ca.mtimes(ca.DM(A), xs) + ca.DM(B) * us}
            pval = None
        F = ca.integrator("sim", "cvodes", dae, float(t[0]), t[1:],
                          {"abstol": atol, "reltol": rtol, "max_num_steps": 100000})
        x0 = np.zeros(nx) if x0 is None else np.asarray(x0, float)
        args = {"x0": x0, "u": uk.reshape(1, -1)}
        if pval is not None:
            args["p"] = pval
        X = np.hstack([x0.reshape(-1, 1), F(**args)["xf"].full()])
        return t, (C @ X).T, X.T


def flexible_eigenvalues(K, M):
    """ω² of K v = ω² M v without the rigid-body modes.

    The rigid modes span the null space of K, found on the Jacobi-scaled K (stiffnesses of a
    soft shaft and a stiff beam differ by many decades); the problem is then solved on the
    M-orthogonal complement, so no rounding-level 'zero' can masquerade as a flexible mode."""
    d = 1.0 / np.sqrt(np.abs(np.diag(K)) + np.abs(np.diag(M)) * 1e-300)
    Ks = K * d[:, None] * d[None, :]
    u, sv, vt = np.linalg.svd(Ks)
    null = vt[sv < 1e-10 * sv[0]].T * d[:, None]          # back to the original coordinates
    if null.shape[1]:
        Q = sla.null_space((M @ null).T)
        K, M = Q.T @ K @ Q, Q.T @ M @ Q
    return np.sort(sla.eigh(K, M, eigvals_only=True))


def load(config, method="exact", n=None, backend="compiled", assumptions=None, progress=None):
    """``flexsym.load("hub_beam", method="fem", n=12)`` — see :class:`Model`."""
    return Model(config, method, n, backend, assumptions, progress)
