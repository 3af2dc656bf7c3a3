"""System modes of the exact solution: null vectors of M(λ) at the roots, unit modal mass.

A mode z solves M(λₖ) z = 0; it is normalised so that 2T of the mode at unit rate is 1,
2T = ∫₀¹ density(ξ) dξ + point bodies (Gauss–Legendre on ξ, 200 nodes). The rigid-body mode
(every rigid coordinate at its rigid rate, beams riding their frame) comes first with the
scale 1/√(rigid modal mass). Each mode carries the values of every output and of every
input's work target (the generated rows C z and G z), so modal models read inputs and outputs
exactly as the exact transfer function does.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np


@lru_cache(maxsize=None)
def gauss_legendre(n: int = 200):
    """Nodes and weights on [0, 1]."""
    z, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (z + 1.0), 0.5 * w


@dataclass
class Mode:
    lam: float
    omega: float
    z: np.ndarray          # exact-solution unknowns, unit modal mass (NaN for the rigid mode)
    phi0: float            # inertial displacement of the reference beam at its root
    dphi0: float           # its slope at the root (= the hub angle for a clamped beam)
    phiL: float            # its inertial displacement at the tip
    outputs: dict = field(default_factory=dict)   # output name -> value in this mode
    inputs: dict = field(default_factory=dict)    # input name -> its work target's value


def null_vector(model, lam, p):
    """z with M(λ) z = 0 at a root (last right-singular vector, rows equilibrated)."""
    M = model.characteristic(lam, p)[0][0]
    return np.linalg.svd(M / np.max(np.abs(M), axis=1, keepdims=True))[2][-1]


def field_shape(model, lam, z, xi, p, field, derivative=0):
    """∂ᵏ/∂xᵏ of field ``field`` of the exact solution z at λ, on ξ = x/L_f."""
    xi = np.atleast_1d(np.asarray(xi, float))
    B = model._mapped(f"mode_basis_{field}", len(xi))(xi.reshape(1, -1), lam, p)[0].full()
    lo, hi = _slice(model, field)
    B = B.reshape(B.shape[0], len(xi), hi - lo).transpose(1, 0, 2)
    return B[:, derivative, :] @ z[lo:hi]


def _slice(model, field):
    return next(f["slice"] for f in model.meta["fields"] if f["name"] == field)


def mode_shapes(model, k, p):
    meta = model.meta
    ref = meta["reference_field"]
    lams = model.exact_roots(k, p)
    rigid_mass, Cr, Gr = (np.asarray(a.full()).ravel() for a in model.function("rigid_mode")(p))
    s = 1.0 / np.sqrt(float(rigid_mass[0]))
    basis = model.function(f"mode_basis_{ref}")
    f0 = float(basis(0.0, 1.0, p)[1])
    f1 = float(basis(1.0, 1.0, p)[1])
    has_rigid = any(c["rigid"] for c in meta["coordinates"])
    rigid_slope = s if has_rigid else 0.0
    modes = []
    if has_rigid:
        modes.append(Mode(0.0, 0.0, np.full(meta["exact"]["n"], np.nan), f0 * s, rigid_slope,
                          f1 * s, dict(zip(model.mechanical_outputs, Cr * s)),
                          dict(zip(model.mechanical_inputs, Gr * s))))
    kin = model.function("modal_kinetic")
    lo, hi = _slice(model, ref)
    NODES, WEIGHTS = gauss_legendre()
    for lam in lams:
        z = null_vector(model, lam, p)
        dens = kin.map(len(NODES))(NODES.reshape(1, -1), lam, z, p)[0].full().ravel()
        lumped = float(kin(0.0, lam, z, p)[1])
        z = z / np.sqrt(WEIGHTS @ dens + lumped)
        _, _, C, G, _ = model.characteristic(lam, p)
        if C[0, meta["sign_output"]] @ z < 0:   # sign convention: positive tip displacement
            z = -z
        B0 = basis(0.0, lam, p)[0].full()
        B1 = basis(1.0, lam, p)[0].full()
        modes.append(Mode(float(lam), float(model.omega(lam, p)[0]), z,
                          float(B0[0] @ z[lo:hi]), float(B0[1] @ z[lo:hi]),
                          float(B1[0] @ z[lo:hi]), dict(zip(model.mechanical_outputs, C[0] @ z)),
                          dict(zip(model.mechanical_inputs, G[0] @ z))))
    return modes


def shape(model, mode, xi, p, derivative=0, field=None):
    xi = np.atleast_1d(np.asarray(xi, float))
    field = field or model.meta["reference_field"]
    frame = model._mapped(f"mode_basis_{field}", len(xi))(xi.reshape(1, -1), 1.0, p)[1]
    frame = frame.full().ravel()
    if mode.lam == 0.0:
        if not np.any(frame):    # a field turning with its ends (shaft): φ = the rotation
            return np.full(len(xi), mode.dphi0 if derivative == 0 else 0.0)
        return (frame if derivative == 0 else np.full(len(xi), 1.0)) * mode.dphi0
    return field_shape(model, mode.lam, mode.z, xi, p, field, derivative)


def modal_state_space(model, p, zeta):
    """x = (q, q̇) of the unit-mass modes: q̈ₖ + 2ζωₖq̇ₖ + ωₖ²qₖ = Σⱼ (Gⱼzₖ) uⱼ,
    y = Σₖ (C zₖ) qₖ (ζ on the flexible modes only: ωₖ = 0 for the rigid one)."""
    modes = mode_shapes(model, model.n, p)
    m = len(modes)
    w = np.array([md.omega for md in modes])
    A = np.block([[np.zeros((m, m)), np.eye(m)],
                  [-np.diag(w ** 2), -np.diag(2 * zeta * w)]])
    ins, outs = model.mechanical_inputs, model.mechanical_outputs
    Bq = np.array([[md.inputs[i] for i in ins] for md in modes])
    Cq = np.array([[md.outputs[o] for md in modes] for o in outs])
    B = np.vstack([np.zeros((m, len(ins))), Bq])
    C = np.hstack([Cq, np.zeros((len(outs), m))])
    return A, B, C, np.zeros((len(outs), len(ins)))


def modal_form(model, k, p, normalise=None):
    """The flexible modes as q̈ₙ + ωₙ²qₙ = Σⱼ fₙⱼ uⱼ, yᵢ = Σₙ cₙᵢ qₙ, in either normalisation.

    ``normalise=None``: unit modal mass (system modes as they are: fₙⱼ = Gⱼzₙ, cₙᵢ = Cᵢzₙ);
    ``normalise=<output>``: scaled so that output's modal value is 1 (seed 002: Yₙ(L) = 1 on
    the tip deflection), φ' = φ/c, modal mass mₙ = 1/c², fₙⱼ = c·Gⱼzₙ. For a prescribed
    acceleration fₙ = −Fₙ/Gₙ (the paper's −aₙ: inertial coupling over modal mass), for a tip
    force fₙ = Yₙ(L)/Gₙ (bₙ). Returns [{omega, modal_mass, forcing, outputs}]."""
    out = []
    for md in mode_shapes(model, k, p):
        if md.omega == 0.0:
            continue
        c = 1.0 if normalise is None else md.outputs[normalise]
        out.append({"omega": md.omega, "modal_mass": 1.0 / c ** 2,
                    "forcing": {i: g * c for i, g in md.inputs.items()},
                    "outputs": {o: v / c for o, v in md.outputs.items()}})
    return out
