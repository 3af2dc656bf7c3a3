"""The user-facing model: one generated configuration, one method.

    model = flexsym.load("disk_arm", method="exact")      # or assumed_modes / system_modes / fem
    model.eigenvalues(4)                                  # λ of the first 4 flexible modes
    model.frequency_response(w, output="tip")             # exact transcendental y(L)/u (iω)

A Model reads only ``metadata.json`` and the generated functions of its folder (compiled
library, or the pure-CasADi module with ``backend="casadi"``). Methods:

- ``exact``: roots of D(λ) = det M(λ); transfer functions C M(λ)⁻¹ B (no truncation).
- ``system_modes``: the exact eigenfunctions, rigid mode first, unit modal mass;
  q̈ₖ + 2ζωₖq̇ₖ + ωₖ²qₖ = (G zₖ)·u, y = Σ (C zₖ) qₖ — inputs and outputs read through the same
  generated rows as the exact transfer function.
- ``assumed_modes`` (n cantilever modes) and ``fem`` (n elements per field), and ``lumped``
  (rigid bodies and springs only): M q̈ + K q = B u, y = C q.
"""
from __future__ import annotations


import casadi as ca
import numpy as np

from . import loader, modes, response, simulation, zeros
from .assembly import prescribe
from .loader import locate, needs_generation  # noqa: F401  (where a configuration's folder is)
from .errors import ConfigError
from .options import MAX_ZEROS, check_count, check_response, check_simulation, check_zeta
from .parameters import Parameters

METHODS = ("exact", "assumed_modes", "system_modes", "fem", "lumped", "galerkin")
ROOT_LAM_MIN, ROOT_STEP, ROOT_TOL = 1e-4, 0.05, 1e-13   # grid ≪ root spacing (≈ π)


class Model:
    """A generated configuration by one method.

    Parameters
    ----------
    config : str or Path
        a configuration name (the committed generated/<name>/), a TOML path or a folder.
    method : str
        exact | assumed_modes | system_modes | fem | lumped (those in ``meta['methods']``).
    n : int, optional
        modes (assumed/system modes) or elements per field (fem); default: the configuration's.
    backend : str
        ``compiled`` (gcc once per input hash) or ``casadi`` (the Python module).
    assumptions : dict, optional
        flags to switch (the variant is generated on demand); progress: one-line messages.
    """
    def __init__(self, config, method="exact", n=None, backend="compiled", assumptions=None,
                 progress=None):
        if method not in METHODS:
            raise ConfigError(f"unknown method {method!r} (known: {', '.join(METHODS)})")
        if backend not in ("compiled", "casadi"):
            raise ConfigError(f"unknown backend {backend!r} (compiled or casadi)")
        self.folder = locate(config, assumptions, progress)
        self.meta = loader.read_metadata(self.folder)
        self.digest = self.meta["input_hash"]
        self.method, self.backend, self._progress = method, backend, progress
        self._lib, self._fn, self._maps = None, {}, {}
        self.module = loader.module(str(self.folder), self.digest)
        available = self.meta["methods"]
        if method == "exact" and list(available) == ["galerkin"]:
            method = self.method = "galerkin"     # a large-motion-only configuration
        if method not in available:
            why = self.meta["unavailable"].get(method, "not derived for this configuration")
            raise ConfigError(f"{self.name}: method {method} does not apply ({why}); "
                              f"available: {', '.join(available)}")
        self.n = int(n) if n is not None else int(available[method]["n"])
        if method == "assumed_modes" and not 1 <= self.n <= available[method]["max"]:
            raise ConfigError(f"assumed_modes: --modes must be 1..{available[method]['max']}")
        if method in ("fem", "system_modes") and self.n < 1:
            raise ConfigError(f"{method}: --modes must be >= 1")
        has_groups = bool(self.meta["groups"])
        self._parameters = Parameters(
            self.meta, self.function("groups_to_physical") if has_groups else None,
            self.function("physical_to_groups") if has_groups else None)
        self.mechanical_outputs = [o["name"] for o in self.meta["outputs"]]
        self.mechanical_inputs = [i["name"] for i in self.meta["inputs"]]
        self.outputs = [o["name"] for o in self.meta["outputs"] if not o.get("internal")]

    def sibling(self, method, n=None, backend=None) -> "Model":
        """The same generated configuration by another method."""
        return Model(self.folder, method, n, backend or self.backend, progress=self._progress)

    # -- what the configuration names (from metadata.json) ---------------------------------
    @property
    def name(self) -> str:
        """The configuration's name (also the prefix of its generated symbols)."""
        return self.meta["config"]

    @property
    def parameter_names(self) -> tuple:
        """Names of the parameter vector p, in order."""
        return tuple(self._parameters.names)

    @property
    def inputs(self) -> list:
        """Input names, in the order of the columns of B (internal channels of motors and
        friction excluded: those are closed inside the model)."""
        return [i["name"] for i in self.meta["inputs"] if not i.get("internal")]

    def _input_entry(self, name):
        return next(i for i in self.meta["inputs"] if i["name"] == self.inputs[
            self.input_index(name)])

    def input_kind(self, name: str) -> str:
        """Kind of an input (``torque``, ``force``, ``voltage``, ``prescribed_acceleration``)."""
        return self._input_entry(name)["kind"]

    def input_unit(self, name: str, set_name=None) -> str:
        """Unit string of an input in a parameter set's unit system."""
        return self.unit_of(self._input_entry(name)["unit"], set_name)

    def modal_damping(self, set_name=None) -> float:
        """The configuration's modal damping ratio for a parameter set (``[modal_damping]``
        in its TOML; 0 when it declares none)."""
        return float(self.meta.get("modal_damping", {}).get(set_name or self.default_set, 0.0))

    @property
    def electrical_states(self) -> list:
        """Names of the first-order states (armature currents), after (q, q̇) in the state."""
        return list((self.meta.get("electromechanical") or {}).get("states", []))

    def output_kind(self, name: str) -> str:
        """``hub_angle``, ``tip_position``, ``rotor_angle``, ``stroke``, ... of an output."""
        return self.meta["outputs"][self.output_index(name)]["kind"]

    def output_unit(self, name: str, set_name=None) -> str:
        """Unit string of an output in a parameter set's unit system."""
        return self.unit_of(self.meta["outputs"][self.output_index(name)]["unit"], set_name)

    def unit_of(self, quantity: str, set_name=None) -> str:
        """Unit of ``length``, ``torque``, ``force``, ``time`` or ``angle``."""
        return self._parameters.quantity_units(set_name)[quantity]

    @property
    def parameter_sets(self) -> list:
        """Names of the configuration's parameter sets."""
        return sorted(self.meta["parameter_sets"])

    @property
    def default_set(self) -> str:
        """The parameter set used when none is named."""
        return self.meta["default_set"]

    @property
    def assumptions(self) -> dict:
        """The assumption flags this model was generated with."""
        return dict(self.meta["assumptions"])

    def parameter_units(self, set_name=None) -> dict:
        """{parameter: unit string} of a set (empty strings for dimensionless sets)."""
        return self._parameters.units(set_name)

    def is_dimensionless(self, set_name=None) -> bool:
        """Whether a set is given in dimensionless groups (then ω is in units of its time
        scale, not rad/s)."""
        return self._parameters.is_dimensionless(set_name)

    def resolve_parameters(self, set_name=None, overrides=None, strict=False) -> dict:
        """Validated parameter values {name: value} of a set with overrides (strings/numbers);
        an override the active assumptions do not use warns (``strict``: raises ConfigError)."""
        return self._parameters.resolve(set_name, overrides, strict)

    def groups(self, set_name=None, overrides=None) -> dict:
        """The dimensionless groups of a set (configurations that declare them)."""
        return self._parameters.group_values(set_name, overrides)

    def output_index(self, output) -> int:
        """Row of an output in C (by name)."""
        if output not in self.outputs:
            raise ConfigError(f"unknown output {output!r} (known: {', '.join(self.outputs)})")
        return self.outputs.index(output)

    _output_index = output_index

    def input_index(self, name=None) -> int:
        """Column of an input in B (by name; None: the first input)."""
        if name is None:
            return 0
        if name not in self.inputs:
            raise ConfigError(f"unknown input {name!r} (known: {', '.join(self.inputs)})")
        return self.inputs.index(name)

    def ode_function(self):
        """CasADi Function (x, u, p) -> x' of a Ritz model (assumed modes, FEM, lumped)."""
        if self.method in ("exact", "system_modes"):
            return None
        return simulation.ode_function(self)

    # -- functions ------------------------------------------------------------------------
    def function(self, name: str) -> ca.Function:
        """A generated Function, from the compiled library or the CasADi module."""
        if name not in self._fn:
            if self.backend == "compiled":
                self._fn[name] = loader.external(self._library(), f"{self.name}_{name}")
            else:
                self._fn[name] = getattr(self.module, name)()
        return self._fn[name]

    def _library(self) -> str:
        """Path of the compiled library (built once per input hash, then verified)."""
        if self._lib is None:
            self._lib = str(loader.library(self.folder, self.name, self.digest, self._progress))
        return self._lib

    def _mapped(self, name, N):
        key = (name, N)
        if key not in self._maps:
            self._maps[key] = self.function(name).map(N)
        return self._maps[key]

    def params(self, params=None, set_name=None) -> np.ndarray:
        """Parameter vector p from a dict (any subset, overriding the set) or a vector."""
        if isinstance(params, np.ndarray) and params.ndim == 1:
            return params.astype(float)
        names = self._parameters.names
        if isinstance(params, dict) and set(names) <= set(params):
            return np.array([float(params[k]) for k in names])  # a complete set
        return self._parameters.vector(self._parameters.resolve(set_name, params or {}))

    # -- exact ----------------------------------------------------------------------------
    def characteristic(self, lam, p):
        """Batched M, B, C, G, dM at real λ (arrays with a leading batch axis)."""
        lam = np.atleast_1d(np.asarray(lam, float))
        N = lam.size
        out = self._mapped("characteristic", N)(lam.reshape(1, N), p)

        def unstack(a):  # mapped outputs are N blocks side by side
            a = np.asarray(a.full())
            return a.reshape(a.shape[0], N, a.shape[1] // N).transpose(1, 0, 2)
        M, B, C, G, _, dM = (unstack(out[i]) for i in range(6))
        return M, B, C, G, dM

    def phase_rate(self, lam, p):
        """Largest dΛ/dλ over the fields' wavenumbers (1 for a beam, 2√β λ for a shaft)."""
        lam = np.atleast_1d(np.asarray(lam, float))
        rates = self._mapped("characteristic_value", lam.size)(lam.reshape(1, -1), p)[1].full()
        return np.max(np.abs(rates), axis=0)

    def D(self, lam, p):
        """Scaled characteristic function and its derivative at λ (vectorized)."""
        from .roots import det_and_derivative
        M, _, _, _, dM = self.characteristic(lam, p)
        return det_and_derivative(M, dM)

    def omega(self, lam, p):
        """ω(λ) = √(ω²(1)) λ^(power/2): λ⁴ ∝ ω² for a beam, λ ∝ ω for a wave field."""
        lam = np.atleast_1d(np.asarray(lam, float))
        w2 = float(self.function("frequency")(1.0, p))
        return np.sqrt(w2) * lam ** (self.meta["lambda_power"] / 2)

    def lam_from_omega(self, omega, p):
        """λ of the reference field at frequencies ω [rad/s]: ω ∝ λ^lambda_power (λ⁴ ∝ ω² for a
        beam)."""
        w2 = float(self.function("frequency")(1.0, p))
        return (np.abs(np.asarray(omega, float)) / np.sqrt(w2)) ** (2 / self.meta["lambda_power"])

    def exact_roots(self, k, p, lam_max=None):
        """First k roots of D(λ) (the generated C root finder)."""
        return self.eigenvalues_batch(np.asarray(p, float).reshape(1, -1), k, lam_max)[0]

    def eigenvalues_batch(self, P, k, lam_max=None, step=ROOT_STEP, tol=ROOT_TOL, strict=True):
        """First k exact roots for each row of P (points × parameters), all in compiled C.

        ``strict=False`` returns ``(roots, found)`` instead of raising where fewer than k roots
        lie below lambda_max: ``found[i]`` roots at point i (-1: D could not be evaluated)."""
        if self.meta["exact"] is None:
            raise ConfigError(f"{self.name} has no continuum: no exact roots")
        lam_max = lam_max or self.meta["lambda_max"]
        P = np.asarray(P, dtype=float)
        if P.ndim != 2 or P.shape[1] != len(self.parameter_names):
            raise ConfigError(f"P must be (points, {len(self.parameter_names)})")
        roots, found = loader.eigenvalues_batch(self._library(), self.name, P, k, ROOT_LAM_MIN,
                                                lam_max, step, tol)
        if not strict:
            return roots, found
        if np.any(found < k):
            raise ConfigError(f"only {found.min()} roots below lambda_max = {lam_max:g}")
        return roots

    # -- eigenvalues (all methods) ----------------------------------------------------------
    def eigenvalues(self, k=4, params=None):
        """λ of the first k flexible modes (rigid-body modes excluded)."""
        check_count(k, "k")
        p = self.params(params)
        if self.meta["lambda_power"] is None:
            raise ConfigError(f"{self.name} has no continuum, so no eigenvalue λ: use "
                              "natural_frequencies()")
        if self.method in ("exact", "system_modes"):
            return self.exact_roots(k, p)
        return self.lam_from_omega(self.natural_frequencies(k, p), p)

    def natural_frequencies(self, k=4, params=None):
        """ω [rad/s] of the first k flexible modes (rigid-body modes excluded)."""
        check_count(k, "k")
        p = self.params(params)
        if self.method in ("exact", "system_modes"):
            return self.omega(self.exact_roots(k, p), p)
        M, K = self.ritz(p)[:2]
        w2 = modes.flexible_eigenvalues(K, M)
        if len(w2) < k:
            raise ConfigError(f"{self.method} with n = {self.n} has only {len(w2)} flexible modes")
        return np.sqrt(np.clip(w2[:k], 0.0, None))

    def ritz(self, p):
        """(M, K, B, C) numpy arrays of the assumed-mode, FEM or lumped model at p (galerkin:
        linearised about its reference motion, :func:`.motion_linear.ritz`)."""
        if self.method == "galerkin":
            from .motion_linear import ritz
            return ritz(self, p)
        M, K, B, C = self._ritz_free(p)
        M, K, B = prescribe(M, K, B, self.meta["fem"].get("prescribed", []))
        return M, K, B, C

    def _ritz_free(self, p):
        """(M, K, B, C) of the energies before prescribed coordinates are imposed."""
        from .assembly import assemble
        if self.method in ("exact", "system_modes"):
            raise ConfigError(f"{self.method} has no M, K matrices")
        points = [np.asarray(a.full()) for a in self.function("point_model")(p)]
        if self.method == "assumed_modes":
            M, K, B, C = (np.asarray(a.full()) for a in self.function("assumed_modes")(p)[:4])
            k = len(self.meta["coordinates"]) + self.n
            return M[:k, :k], K[:k, :k], B[:k], C[:, :k]
        n = self.n if self.method == "fem" else 0
        return assemble(self.meta["fem"], n, p, lambda f: self.function(f"fem_{f}"), points)

    # -- services (each in its own module) ---------------------------------------------------
    def zeros(self, output="tip", k=4, params=None, input=None):
        """Transmission zeros of output/input as complex λ (first quadrant, by |λ|)."""
        check_count(k, "k", MAX_ZEROS)
        if self.electrical_states and self.input_kind(self.inputs[self.input_index(input)]) \
                == "voltage":
            raise ConfigError("zeros of a voltage input: take them of the torque on the same "
                              "axis (--input u); the motor impedance adds no zeros")
        return zeros.zeros(self, output, k, self.params(params), self.input_index(input))

    def verify_root_count(self, roots, params=None, elements=None):
        """Problems (empty when none) of exact roots against an FEM of the same energies."""
        return zeros.verify_root_count(self, roots, self.params(params), elements)

    def mode_shapes(self, k=None, params=None):
        """Unit-modal-mass modes: the rigid mode first, then k flexible ones (exact shapes)."""
        check_count(k, "k", allow_none=True)
        return modes.mode_shapes(self, k or self.n or 4, self.params(params))

    def null_vector(self, lam, p):
        """Null vector of the boundary matrix M(λ) at a root: the mode's coefficients."""
        return modes.null_vector(self, lam, p)

    def field_shape(self, lam, z, xi, p, field, derivative=0):
        """Shape of a field of a mode on points ξ ∈ [0, 1] (exact basis)."""
        return modes.field_shape(self, lam, z, xi, p, field, derivative)

    def shape(self, mode, xi, params=None, derivative=0, field=None):
        """A mode's shape on ξ = x/L_f: the beam's inertial displacement y(x) (default) or
        another field's value (``field="phi"``: shaft twist φ(x))."""
        return modes.shape(self, mode, xi, self.params(params), derivative, field)

    def state_space(self, params=None, zeta=0.0):
        """(A, B, C, D) numpy arrays; modal damping ζ on the flexible modes."""
        check_zeta(zeta)
        return response.state_space(self, self.params(params), zeta)

    def lti(self, params=None, zeta=0.0):
        """python-control StateSpace of a truncated model (not of ``exact``)."""
        import control
        A, B, C, D = self.state_space(params, zeta)
        return control.ss(A, B, C, D, inputs=self.inputs, outputs=self.outputs)

    def frequency_response(self, omega, output="tip", params=None, zeta=0.0, input=None):
        """output/input at s = iω: exact C M(λ)⁻¹ B for ``exact``, else the truncated model."""
        check_response(omega, zeta)
        return response.frequency_response(self, np.asarray(omega, float), output,
                                           self.params(params), zeta, self.input_index(input))

    def simulate(self, u, t, params=None, zeta=0.0, x0=None, rtol=1e-10, atol=1e-12,
                 saturate=True, friction_eps=simulation.FRICTION_EPS, nonlinear=True):
        """Outputs at times t for inputs u (callable of t, or samples on t held over each
        interval; one column per input), by CasADi's cvodes. Returns (t, y[len(t), n_out], x).

        Inputs with a limit (amplifier range) are clipped when ``saturate``; Coulomb friction,
        where the configuration has it, is regularised with ``friction_eps`` [rad/s]
        (``nonlinear=False``: the linear model, friction omitted)."""
        check_simulation(u, t, zeta)
        return simulation.simulate(self, u, np.asarray(t, float), self.params(params), zeta,
                                   x0, rtol, atol, saturate, friction_eps, nonlinear)


def load(config, method="exact", n=None, backend="compiled", assumptions=None, progress=None):
    """``flexsym.load("disk_arm", method="fem", n=12)`` — see :class:`Model`."""
    return Model(config, method, n, backend, assumptions, progress)
