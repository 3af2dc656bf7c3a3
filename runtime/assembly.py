"""Generic scatter-add of a finite-element model from the generated assembly rule.

The derivation decides everything (element matrices, which end is clamped, which end *is* a
rigid coordinate, how bodies, inputs and outputs read the point quantities) and writes it as
the ``fem`` entry of metadata.json; this module only numbers the degrees of freedom for n
elements per field and adds:

    M = Σₑ Aₑᵀ Mₑ Aₑ + Sᵀ M_pq S,   K likewise,   B = Sᵀ G_pqᵀ,   C = C_pq S,

with Aₑ the 0/1 map from global DOFs to an element's local (coordinates, node a, node b)
and S the map to the point quantities (coordinates, field end values).
"""
from __future__ import annotations

import numpy as np


def numbering(layout: dict, n: int):
    """Global DOF of (field, node, k) — None where clamped — and the DOF count."""
    nc = len(layout["coordinates"])
    index = {}
    nxt = nc
    for fld in layout["fields"]:
        for node in range(n + 1):
            for k in range(fld["node_dofs"]):
                end = fld["root"] if node == 0 else fld["tip"] if node == n else None
                if end is not None and (end["kind"] == "clamped"
                                        or end["kind"] == "pinned" and k == 0):
                    index[fld["name"], node, k] = None
                elif end is not None and end["kind"] == "coordinate" and k == 0:
                    index[fld["name"], node, k] = end["index"]
                else:
                    index[fld["name"], node, k] = nxt
                    nxt += 1
    return index, nxt


def shape_values(node_dofs: int, zeta: float, h: float, k: int) -> np.ndarray:
    """∂ᵏN/∂xᵏ of the element shape functions at ζ (Hermite cubics on (w, w') per node for a
    beam, linear for a wave field), the same interpolation the element matrices use."""
    z = zeta
    if node_dofs == 2:
        N = [(1 - 3 * z * z + 2 * z ** 3, h * (z - 2 * z * z + z ** 3), 3 * z * z - 2 * z ** 3,
              h * (-z * z + z ** 3)),
             (-6 * z + 6 * z * z, h * (1 - 4 * z + 3 * z * z), 6 * z - 6 * z * z,
              h * (-2 * z + 3 * z * z))]
    else:
        N = [(1 - z, z), (-1.0, 1.0)]
    return np.array(N[k]) / h ** k


def selection(layout: dict, index: dict, n: int, n_dof: int, p=None) -> np.ndarray:
    """S: point quantities from the global DOFs (end values are nodal; a sensor at x = ξL is
    interpolated in its element)."""
    pqs = layout["point_quantities"]
    S = np.zeros((len(pqs), n_dof))
    for i, pq in enumerate(pqs):
        if "coordinate" in pq:
            S[i, pq["coordinate"]] = 1.0
        elif "xi" in pq:
            fld = next(f for f in layout["fields"] if f["name"] == pq["field"])
            nd = fld["node_dofs"]
            e = min(int(pq["xi"] * n), n - 1)
            vals = shape_values(nd, pq["xi"] * n - e, float(p[fld["length"]]) / n, pq["k"])
            dofs = [index[fld["name"], node, j] for node in (e, e + 1) for j in range(nd)]
            for d, v in zip(dofs, vals):
                if d is not None:
                    S[i, d] += v
        else:
            dof = index[pq["field"], 0 if pq["end"] == "root" else n, pq["k"]]
            if dof is not None:
                S[i, dof] = 1.0
    return S


def assemble(layout: dict, n: int, p, element, points):
    """(M, K, B, C) of n elements per field; ``element(name)`` is the field's generated
    element Function (x_e, h, p) -> (Me, Ke), ``points`` the point-model values (M, K, G, C)."""
    index, n_dof = numbering(layout, n)
    nc = len(layout["coordinates"])
    M = np.zeros((n_dof, n_dof))
    K = np.zeros((n_dof, n_dof))
    for fld in layout["fields"]:
        L = float(p[fld["length"]])
        h = L / n
        Me, Ke = (np.asarray(a.full()) for a in
                  element(fld["name"]).map(n)(np.arange(n)[None, :] * h, h, p))
        m = Me.shape[0]
        Me = Me.reshape(m, n, m).transpose(1, 0, 2)
        Ke = Ke.reshape(m, n, m).transpose(1, 0, 2)
        nd = fld["node_dofs"]
        for e in range(n):
            local = list(range(nc)) + [index[fld["name"], e, k] for k in range(nd)] \
                + [index[fld["name"], e + 1, k] for k in range(nd)]
            keep = [i for i, d in enumerate(local) if d is not None]
            dofs = np.array([local[i] for i in keep])
            M[np.ix_(dofs, dofs)] += Me[e][np.ix_(keep, keep)]
            K[np.ix_(dofs, dofs)] += Ke[e][np.ix_(keep, keep)]
    S = selection(layout, index, n, n_dof, p)
    Mp, Kp, Gp, Cp = points
    M += S.T @ Mp @ S
    K += S.T @ Kp @ S
    return M, K, S.T @ Gp.T, Cp @ S


def prescribe(M, K, B, rules):
    """The constrained form of M q̈ + K q = B u when coordinates are prescribed.

    A prescribed coordinate q_p (input j is its acceleration, u_j = q̈_p) keeps its place in q
    so outputs read it, but its own equation is replaced by q̈_p = u_j, and the others see it
    as a known motion:

        q̈_p = u_j,   M_ff q̈_f + K_ff q_f = B_f u − M_fp u_j − K_fp q_p

    (M_fp: the inertial coupling, the base excitation of a prescribed attitude maneuver;
    K_fp = 0 for a rigid rotation). ``rules``: [{"coordinate": p, "input": j}] of the derived
    metadata (``fem.prescribed``). M stays symmetric (unit mass on q_p, no coupling)."""
    if not rules:
        return M, K, B
    M, K, B = M.copy(), K.copy(), B.copy()
    for rule in rules:
        p, j = rule["coordinate"], rule["input"]
        B[:, j] -= M[:, p]
        B[p, :] = 0.0
        B[p, j] = 1.0
        M[p, :] = 0.0
        M[:, p] = 0.0
        M[p, p] = 1.0
        K[p, :] = 0.0
    return M, K, B
