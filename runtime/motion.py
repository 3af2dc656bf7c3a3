"""Large-motion Galerkin models (``method="galerkin"``): the generated Lagrange equations
M(q) q̈ + h(q, q̇) = Q u + Gᵀλ, g(q) = 0 (derive/motion.py), assembled for a choice of
approximating functions and number of functions per direction.

- The basis numbers b (∫ψ, ∫ξψ, ψ(1), ∫ψψ, ∫ψ''ψ'', ∫ξᵏψ'ψ') are Gauss–Legendre sums over the
  shapes sampled in the metadata (64 nodes: products of six modes to 1e-14); the weighted
  family (1 − η)ψ^CF + ηψ^CH is formed from its parts, η a parameter or chosen here.
- An n-function model is the full model with the other amplitudes held at zero (Galerkin on
  the first n functions).
- Prescribed coordinates (a prescribed hub acceleration input, or ``prescribed_joints``) have
  q̈ = u (or q̈ = 0 at their steady rate) in place of their equation.
- Constraints: the index-1 DAE of Baumgarte's stabilisation, g̈ + 2αġ + β²g = 0 with z = (q̈, λ),
  solved by IDAS; without constraints the ODE by cvodes. The integrators use the generated
  CasADi module's SX Functions (algorithmic derivatives), or with ``compiled=True`` the same
  residual compiled by gcc (:mod:`.motion_compiled`); the generated C library holds the
  model's Functions for export.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .errors import ConfigError, SolverError

BAUMGARTE = (20.0, 20.0)       # α, β [1/s]: critically damped constraint error, ≈ 0.05 s


class Motion:
    """A large-motion model of one generated configuration.

    Parameters
    ----------
    model : Model
        the loaded configuration (method ``galerkin``).
    functions : dict, optional
        per bending direction, a family name or (family, η) overriding the configuration's
        (``clamped_free``, ``clamped_hinged``, ``weighted``, ``axially_loaded``).
    modes : int or dict, optional
        functions used per direction (≤ the generated number).
    constrained : bool
        False drops the constraints (the free arm, as ``contact = false`` would derive it).
    hold : dict, optional
        joints held at a steady rate instead of moving freely: {name: rate [rad/s]} (what
        ``prescribed_joints`` does, chosen at run time).
    compiled : bool
        the integrators call a compiled residual (:mod:`.motion_compiled`: gcc once per
        model structure, then 4–5× faster) instead of CasADi's SX virtual machine.
    """

    def __init__(self, model, functions=None, modes=None, constrained=True, hold=None,
                 compiled=False):
        self.model = model
        self.compiled = bool(compiled)
        self.meta = model.meta.get("motion")
        if self.meta is None:
            raise ConfigError(f"{model.name}: no large-motion (galerkin) model")
        dirs = self.meta["directions"]
        self.functions = {}
        for d, info in dirs.items():
            choice = (functions or {}).get(d, info["family"])
            fam, eta = (choice if isinstance(choice, tuple) else (choice, None))
            if fam not in self.meta["families"][d]:
                raise ConfigError(f"unknown approximating functions {fam!r} for {d} (known: "
                                  f"{', '.join(self.meta['families'][d])})")
            self.functions[d] = (fam, eta)
        nmax = {d: info["n"] for d, info in dirs.items()}
        want = modes if isinstance(modes, dict) else {d: modes or nmax[d] for d in dirs}
        for d, k in want.items():
            if not 1 <= int(k) <= nmax[d]:
                raise ConfigError(f"{d}: functions per direction must be 1..{nmax[d]}")
        coords = self.meta["coordinates"]
        self.n = max(int(k) for k in want.values())
        self.active = [i for i, c in enumerate(coords)
                       if c["kind"] == "joint" or c["index"] < int(want[c["direction"]])]
        self.names = [coords[i]["name"] for i in self.active]
        self.n_full = len(coords)
        self.m = len(self.meta["constraints"]) if constrained else 0
        prescribed = dict(self.meta["prescribed"])
        self.hold_rates = {k: float(v) for k, v in (hold or {}).items()}
        prescribed.update({k: None for k in self.hold_rates})
        self.input_names = [i["name"] for i in self.meta["inputs"]]
        self.prescribed_by = {i["prescribes"]: k for k, i in enumerate(self.meta["inputs"])
                              if i["prescribes"]}
        self.held = [n for n in prescribed if n in self.names]
        # coordinates whose motion is given (held at a rate, or q̈ = u of an input)
        self.given = self.held + [n for n in self.prescribed_by if n in self.names]
        self.fn = {name: getattr(model.module, name)() for name in
                   ("motion_mass", "motion_bias", "motion_energy", "motion_outputs")
                   + (("motion_constraint",) if self.m else ())}

    # -- basis ---------------------------------------------------------------------------
    def _shapes(self, d, p):
        fam, eta = self.functions[d]
        table = self.meta["families"][d]
        if fam != "weighted":
            t = table[fam]
            return t, {k: np.asarray(t[k]) for k in ("psi", "dpsi", "ddpsi", "tip")}
        if eta is None:
            wname = table["weighted"]["weight"]
            eta = float(p[list(self.model.parameter_names).index(wname)]) if wname else 0.0
        a, b = (table[f] for f in table["weighted"]["of"])
        return a, {k: (1 - eta) * np.asarray(a[k]) + eta * np.asarray(b[k])
                   for k in ("psi", "dpsi", "ddpsi", "tip")}

    def basis(self, p) -> np.ndarray:
        """The basis numbers b for the chosen functions at parameters p (module docstring)."""
        S = {d: self._shapes(d, p) for d in self.meta["directions"]}
        out = []
        for e in self.meta["basis"]:
            i, j, key = e["i"], e["j"], e["key"]
            if key == "mass_vw":
                (tv, sv), (_tw, sw) = S["v"], S["w"]
                out.append(float(np.sum(np.asarray(tv["weights"]) * sv["psi"][i] * sw["psi"][j])))
                continue
            t, s = S[e["direction"]]
            xi, wq = np.asarray(t["nodes"]), np.asarray(t["weights"])
            val = {"int": lambda: np.sum(wq * s["psi"][i]),
                   "int_xi": lambda: np.sum(wq * xi * s["psi"][i]),
                   "tip": lambda: s["tip"][i],
                   "mass": lambda: np.sum(wq * s["psi"][i] * s["psi"][j]),
                   "stiffness": lambda: np.sum(wq * s["ddpsi"][i] * s["ddpsi"][j])}.get(key)
            if val is None and key.startswith("slope"):
                k = int(key[5:])
                val = (lambda: np.sum(wq * xi ** k * s["dpsi"][i] * s["dpsi"][j]))
            if val is None:
                raise ConfigError(f"unknown basis entry {key!r}")
            out.append(float(val()))
        return np.array(out)

    # -- the equations on the active coordinates -------------------------------------------
    def expressions(self, p, b=None):
        """SX expressions of the active model: dict with q, qd, u, M, h, Q, T, V, y and, with
        constraints, g, G, gamma."""
        b = self.basis(p) if b is None else b
        na = len(self.active)
        qa, qda = ca.SX.sym("q", na), ca.SX.sym("qd", na)
        u = ca.SX.sym("u", len(self.input_names))
        q, qd = ca.SX.zeros(self.n_full), ca.SX.zeros(self.n_full)
        for k, i in enumerate(self.active):
            q[i], qd[i] = qa[k], qda[k]
        M, Q = self.fn["motion_mass"](q, p, b)
        out = {"q": qa, "qd": qda, "u": u, "M": M[self.active, self.active],
               "Q": Q[self.active, :], "h": self.fn["motion_bias"](q, qd, p, b)[self.active]}
        out["Qu"] = (ca.mtimes(out["Q"], u) if u.numel() else ca.SX.zeros(na))
        out["T"], out["V"] = self.fn["motion_energy"](q, qd, p, b)
        out["y"] = self.fn["motion_outputs"](q, qd, p, b)
        if self.m:
            g, G, gamma = self.fn["motion_constraint"](q, qd, p, b)
            out.update(g=g, G=G[:, self.active], gamma=gamma)
        return out

    def _acceleration_system(self, e, stab=BAUMGARTE):
        """(A, r) with A (q̈, λ) = r: the free rows of Lagrange's equations, q̈ₚ = uₚ (or 0) for
        prescribed coordinates, and the stabilised constraint rows."""
        na = len(self.active)
        A = ca.SX(e["M"])
        r = e["Qu"] - e["h"]
        for name in self.given:
            k = self.names.index(name)
            A[k, :] = ca.SX.zeros(1, na)
            A[k, k] = 1
            j = self.prescribed_by.get(name)
            r[k] = e["u"][j] if j is not None else 0
        if not self.m:
            return A, r
        G = ca.SX(e["G"])
        Gt = G.T
        for name in self.given:
            Gt[self.names.index(name), :] = 0
        alpha, beta = stab
        A = ca.blockcat([[A, -Gt], [G, ca.SX.zeros(self.m, self.m)]])
        rc = -e["gamma"] - 2 * alpha * ca.mtimes(G, e["qd"]) - beta ** 2 * e["g"]
        return A, ca.vertcat(r, rc)

    def power(self, e, qdd, lam=None):
        """Power of everything that does work on the model: uᵀQᵀq̇ plus, on each prescribed
        coordinate, its reaction Rₖ q̇ₖ, Rₖ = (M q̈ + h − Q u − Gᵀλ)ₖ (the generalized force
        that enforces the prescription; the ideal constraint's λ does no work)."""
        p = ca.dot(e["Qu"], e["qd"])
        if self.given:
            R = ca.mtimes(e["M"], qdd) + e["h"] - e["Qu"]
            if lam is not None and self.m:
                R = R - ca.mtimes(e["G"].T, lam)
            for name in self.given:
                k = self.names.index(name)
                p = p + R[k] * e["qd"][k]
        return p

    def index(self, name) -> int:
        """Position of a coordinate among the active ones."""
        if name not in self.names:
            raise ConfigError(f"unknown coordinate {name!r} (known: {', '.join(self.names)})")
        return self.names.index(name)

    def initial_angles(self, p) -> np.ndarray:
        """q(0) of the joints from their parameters, amplitudes 0."""
        pn = list(self.model.parameter_names)
        coords = self.meta["coordinates"]
        return np.array([float(p[pn.index(coords[i]["initial"])]) if coords[i]["initial"]
                         else 0.0 for i in self.active])

    def initial_rates(self, p) -> np.ndarray:
        """q̇(0): the steady rate parameter of prescribed joints, 0 elsewhere."""
        pn = list(self.model.parameter_names)
        rates = dict(self.meta["prescribed"])
        return np.array([self.hold_rates[n] if n in self.hold_rates else
                         float(p[pn.index(rates[n])]) if n in self.held else 0.0
                         for n in self.names])


def wrap(fn_name, exc):
    """A CasADi failure as a one-line SolverError."""
    return SolverError(f"{fn_name}: {str(exc).splitlines()[0][:200]}")
