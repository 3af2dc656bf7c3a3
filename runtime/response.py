"""State space and frequency response of every method.

Ritz models (assumed modes, FEM, lumped): x = (q, q̇), A = [[0, I], [−M⁻¹K, −M⁻¹D]],
B = [0; M⁻¹B_q], C = [C_q, 0], with modal damping D = M V diag(2ζωₖ) Vᵀ M (V the M-normalised
eigenvectors of K v = ω² M v): every mode, rigid ones excepted, gets the damping ratio ζ.
The exact response is C M(λ)⁻¹ B at λ(ω) — the transcendental transfer function.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from .errors import ConfigError
from .modes import modal_state_space


def state_space(model, p, zeta=0.0):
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
        z = np.linalg.solve(M, B[:, :, input_index:input_index + 1])
        return (C[:, oi:oi + 1, :] @ z).ravel().astype(complex)
    A, B, C, D = state_space(model, p, zeta)
    n = len(A)
    out = np.empty(len(omega), complex)
    for i, w in enumerate(omega):
        out[i] = (C[oi] @ np.linalg.solve(1j * w * np.eye(n) - A, B[:, input_index])) \
            + D[oi, input_index]
    return out
