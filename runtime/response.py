"""State space and frequency response of every method.

Ritz models (assumed modes, FEM, lumped): x = (q, q̇), A = [[0, I], [−M⁻¹K, −M⁻¹D]],
B = [0; M⁻¹B_q], C = [C_q, 0], with modal damping D = M V diag(2ζωₖ) Vᵀ M (V the M-normalised
eigenvectors of K v = ω² M v): every mode, rigid ones excepted, gets the damping ratio ζ.
The exact response is C M(λ)⁻¹ B at λ(ω) — the transcendental transfer function.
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


def frequency_response(model, omega, output, p, zeta=0.0, input_index=0):
    oi = model.output_index(output)
    if model.method == "exact":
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
    A, B, C, D = state_space(model, p, zeta)
    n = len(A)
    out = np.empty(len(omega), complex)
    for i, w in enumerate(omega):
        out[i] = (C[oi] @ np.linalg.solve(1j * w * np.eye(n) - A, B[:, input_index])) \
            + D[oi, input_index]
    return out
