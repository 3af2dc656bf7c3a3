"""State space and frequency response of every method.

Ritz models (assumed modes, FEM, lumped): x = (q, q̇), A = [[0, I], [−M⁻¹K, −M⁻¹D]],
B = [0; M⁻¹B_q], C = [C_q, 0], with modal damping D = M V diag(2ζωₖ) Vᵀ M (V the M-normalised
eigenvectors of K v = ω² M v): every mode, rigid ones excepted, gets the damping ratio ζ.
The exact response is C M(λ)⁻¹ B at λ(ω) — the transcendental transfer function. With modal
damping ζ > 0 it becomes the exact *undamped* function with the first K flexible modes' terms
swapped for damped ones (unit-modal-mass residues r_k = (C z_k)(G z_k) of the exact modes):

    G(iω) = G₀(iω) + Σ_{k≤K} r_k [1/(ω_k² − ω² + 2iζω_kω) − 1/(ω_k² − ω²)],

so the exact and the modal models carry the same damping (every flexible mode ζ, the rigid
ones none, as in the Ritz models); K covers every mode below 20 × the highest frequency asked
(at most :data:`DAMPED_MODES`, and those below lambda_max): a mode at ω_k ≫ ω changes the
response by ≈ 2ζ r_k ω/ω_k³.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from . import electromechanical as em
from .errors import ConfigError
from .modes import modal_state_space


def state_space(model, p, zeta=0.0):
    """(A, B, C, D) on the user's inputs and outputs; first-order states (armature currents)
    after (q, q̇) when the configuration has motors."""
    A, B, C = em.couple(model, *mechanical_state_space(model, p, zeta)[:3], p)
    return em.public(model, A, B, C)


def full_state_space(model, p, zeta=0.0):
    """(A, B, C) with the currents and every column and row (internal channels included)."""
    return em.couple(model, *mechanical_state_space(model, p, zeta)[:3], p)


def mechanical_state_space(model, p, zeta=0.0):
    """x = (q, q̇) of the mechanics, every input column and output row (internal included)."""
    if model.method == "exact":
        raise ConfigError("the exact model is transcendental: use system_modes for a "
                          "state-space truncation")
    if model.method == "system_modes":
        return modal_state_space(model, p, zeta)
    M, K, Bq, Cq = model.ritz(p)
    k = M.shape[0]
    damping = np.zeros((k, k))
    if zeta:
        w2, V = sla.eigh(K, M)
        w = np.sqrt(np.clip(w2, 0, None))
        MV = M @ V
        damping = MV @ np.diag(2 * zeta * w) @ MV.T
    A = np.block([[np.zeros((k, k)), np.eye(k)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, damping)]])
    B = np.vstack([np.zeros((k, Bq.shape[1])), np.linalg.solve(M, Bq)])
    C = np.hstack([Cq, np.zeros((Cq.shape[0], k))])
    return A, B, C, np.zeros((Cq.shape[0], Bq.shape[1]))


DAMPED_MODES = 40


def frequency_response(model, omega, output, p, zeta=0.0, input_index=0):
    """H(iω) of an output to an input: exact C M(λ)⁻¹ B (with modal damping, see the module
    docstring) or the truncated state space."""
    oi = model.output_index(output)
    if model.method == "exact":
        omega = np.asarray(omega, float)
        if not zeta:
            return _exact(model, omega, oi, p, input_index)
        if em.states(model.meta):
            raise ConfigError("the exact response with modal damping is not closed by the "
                              "motor impedance yet: use --method system_modes (or zeta 0)")
        return _exact_damped(model, omega, output, oi, p, zeta, input_index)
    A, B, C, D = state_space(model, p, zeta)
    n = len(A)
    out = np.empty(len(omega), complex)
    for i, w in enumerate(omega):
        out[i] = (C[oi] @ np.linalg.solve(1j * w * np.eye(n) - A, B[:, input_index])) \
            + D[oi, input_index]
    return out


def _exact(model, omega, oi, p, input_index):
    """C M(λ)⁻¹ B at λ(ω) (closed by the motor impedance when the configuration has motors)."""
    lam = model.lam_from_omega(omega, p)
    M, B, C, _, _ = model.characteristic(lam, p)
    if not em.states(model.meta):
        mi = em.public_inputs(model.meta)[input_index]
        mo = em.public_outputs(model.meta)[oi]
        z = np.linalg.solve(M, B[:, :, mi:mi + 1])
        return (C[:, mo:mo + 1, :] @ z).ravel().astype(complex)
    H = (C @ np.linalg.solve(M, B)).astype(complex)       # (N, all outputs, all inputs)
    H = em.close_exact(model, H, 1j * np.asarray(omega, float), p)
    return H[:, em.public_outputs(model.meta)[oi], em.public_inputs(model.meta)[input_index]]


def _exact_damped(model, omega, output, oi, p, zeta, input_index):
    """G₀ + Σ damped − undamped modal terms (module docstring). The remainder G₀ − Σ r/(ω_k² −
    ω²) is smooth; within 1e-7 of an undamped ω_k (where G₀ is infinite) it is taken as the
    mean of its values at ω(1 ± 1e-5) (error ~1e-10 relative)."""
    top = 20.0 * float(np.max(np.abs(omega)))
    # as many modes as the root finder has below lambda_max (at most DAMPED_MODES)
    _roots, found = model.eigenvalues_batch(np.asarray(p, float).reshape(1, -1), DAMPED_MODES,
                                            strict=False)
    k = int(found[0])
    if k < 1:
        raise ConfigError(f"{model.name}: no exact roots for the modal damping of the response")
    modes = model.sibling("system_modes", k).mode_shapes(k, p)
    name = model.inputs[input_index]
    wk = np.array([md.omega for md in modes if 0.0 < md.omega <= top])
    rk = np.array([md.outputs[output] * md.inputs[name] for md in modes
                   if 0.0 < md.omega <= top])

    def remainder(w):
        return _exact(model, w, oi, p, input_index) \
            - np.sum(rk[None, :] / (wk[None, :] ** 2 - w[:, None] ** 2), axis=1)

    near = np.zeros(len(omega), bool)
    if len(wk):
        near = np.min(np.abs(wk[None, :] ** 2 - omega[:, None] ** 2) / wk[None, :] ** 2,
                      axis=1) < 1e-7
    rem = np.empty(len(omega), complex)
    if (~near).any():
        rem[~near] = remainder(omega[~near])
    if near.any():
        h = 1e-5 * omega[near]
        rem[near] = 0.5 * (remainder(omega[near] - h) + remainder(omega[near] + h))
    damped = rk[None, :] / (wk[None, :] ** 2 - omega[:, None] ** 2
                            + 2j * zeta * wk[None, :] * omega[:, None])
    return rem + np.sum(damped, axis=1)

