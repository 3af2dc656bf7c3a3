"""Static response to the dead loads of a configuration (the weight: ``flexsym static``).

The derivation writes the loads as a linear potential V₁ = −∫ q y dx − Σ P y(xₚ) (the beam's
weight q = ρA gₙ, a tip body's M gₙ) and generates its generalized forces F = −∂V₁/∂q on every
Ritz basis: ``static_load`` on the point quantities, ``fem_load_<field>`` per element (the
consistent load vector ∫ₑ q Nᵀ dx), ``assumed_modes_load``. With the inputs held at zero the
equilibrium of M q̈ + K q = B u + F is

    K q = F,   y = C q,

K including the geometric stiffness of any axial force (second-order theory: the sag of a beam
in tension is smaller). A prescribed coordinate is held at rest (q_p = 0: its equation
q̈_p = u_p = 0). A free rigid coordinate (K singular) has no equilibrium when the load drives it
(Fᵀr ≠ 0 for a rigid mode r, K r = 0): that is refused; when it does not, the rigid coordinates'
indeterminate part is set to zero (the minimum-norm solution).

For a uniform cantilever (N = 0, tip load P) the closed form the tests check against is
w(x) = q x²(6L² − 4Lx + x²)/(24EI) + P x²(3L − x)/(6EI), so w(L) = qL⁴/(8EI) + PL³/(3EI)
(Timoshenko & Gere, *Mechanics of Materials*, App. G). Hermite elements with consistent loads
reproduce it at the nodes to rounding (the exact static solution lies in their span nodally:
Tong, *AIAA J.* 7, 1969); between nodes they err like h⁴; cantilever assumed modes converge
algebraically in the number of modes.
"""
from __future__ import annotations

import numpy as np

from .assembly import numbering, selection
from .errors import ConfigError, SolverError


def load_vector(model, p) -> np.ndarray:
    """F = −∂V₁/∂q of the dead loads on the model's unknowns (before prescribed coordinates)."""
    if "static" not in model.meta:
        raise ConfigError(f"{model.name}: no dead load (assume gravity, with the roles "
                          "gravity and gravity_transverse)")
    if model.method not in model.meta["static"]["methods"]:
        why = model.meta["static"]["unavailable"].get(model.method, "not derived")
        raise ConfigError(f"{model.name}: statics by {model.method} do not apply ({why})")
    if model.method == "assumed_modes":
        F = np.asarray(model.function("assumed_modes_load")(p).full()).ravel()
        return F[:len(model.meta["coordinates"]) + model.n]
    layout = model.meta["fem"]
    n = model.n if model.method == "fem" else 0
    index, n_dof = numbering(layout, n)
    nc = len(layout["coordinates"])
    F = np.zeros(n_dof)
    for fld in layout["fields"]:
        name = f"fem_load_{fld['name']}"
        if n == 0 or fld["name"] not in model.meta["static"]["fem_fields"]:
            continue
        h = float(p[fld["length"]]) / n
        Fe = np.asarray(model.function(name).map(n)(np.arange(n)[None, :] * h, h, p).full())
        nd = fld["node_dofs"]
        for e in range(n):
            local = list(range(nc)) + [index[fld["name"], e, k] for k in range(nd)] \
                + [index[fld["name"], e + 1, k] for k in range(nd)]
            for i, d in enumerate(local):
                if d is not None:
                    F[d] += Fe[i, e]
    S = selection(layout, index, n, n_dof, p)
    return F + S.T @ np.asarray(model.function("static_load")(p).full()).ravel()


def static_state(model, p) -> np.ndarray:
    """q of K q = F with prescribed coordinates at rest (see the module docstring)."""
    K = model._ritz_free(p)[1]
    F = load_vector(model, p)
    held = {rule["coordinate"] for rule in model.meta["fem"].get("prescribed", [])}
    free = np.array([i for i in range(len(F)) if i not in held], dtype=int)
    Kf, Ff = K[np.ix_(free, free)], F[free]
    q = np.zeros(len(F))
    scale = np.abs(Kf).max()
    lam, V = np.linalg.eigh((Kf + Kf.T) / (2 * scale))      # K symmetric: its rigid modes
    rigid = np.abs(lam) < 1e-12
    proj = V.T @ (Ff / scale)
    if np.any(np.abs(proj[rigid]) > 1e-9 * max(np.abs(proj).max(), 1e-300)):
        raise ConfigError(f"{model.name}: no static equilibrium: the load drives a free rigid "
                          "coordinate (prescribe it, e.g. --assume prescribed_hub=true)")
    q[free] = V[:, ~rigid] @ (proj[~rigid] / lam[~rigid])
    if not np.all(np.isfinite(q)):
        raise SolverError(f"{model.name}: the static solution is not finite")
    return q


def static_response(model, p) -> dict:
    """{output: static value} under the dead loads, the inputs at zero."""
    C = model._ritz_free(p)[3]
    y = C @ static_state(model, p)
    rows = [o["name"] for o in model.meta["outputs"]]
    return {name: float(y[rows.index(name)]) for name in model.outputs}
