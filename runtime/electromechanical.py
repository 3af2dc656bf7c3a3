"""Motors and friction on a mechanical model: armature currents as states, the motor impedance
in the exact transfer function, the user's view of inputs and outputs.

The generated mechanical model has every input column and output row, including the internal
ones (``"internal": true`` in metadata: a motor's torque channel, the angle its back-emf reads,
a friction channel). The generated function ``electrical`` gives the first-order coordinates c
(armature currents, seed 000 App. F):

    Le ċ + Re c + Kb ẏ = Ge u,        generalized force of channel j: (Kt c)_j.

- State space (any truncated method, x = (q, q̇) with y = C x reading positions, C B = 0, so
  ẏ = C A x):  A_f = [[A, B Kt], [−Le⁻¹ Kb C A, −Le⁻¹ Re]],  B_f = [B; Le⁻¹ Ge],  C_f = [C, 0].
- Exact transfer function H(s) = C M(λ)⁻¹ B of the mechanics: with y = H (u + Kt c) and
  (Le s + Re) c = Ge u − s Kb y,
      H_f = H + H Kt (Le s + Re + s Kb H Kt)⁻¹ (Ge − s Kb H)
  (for one motor on the hub: torque per volt K_t K_a/(L s + R), back-emf damping
  K_t K_b s/(L s + R) on the hub equation).
Then the internal columns and rows are dropped: the user sees the declared inputs (voltages,
torques) and outputs. Nonlinear laws (Coulomb friction) are left to :mod:`.simulation`.
"""
from __future__ import annotations

import numpy as np


def public_inputs(meta) -> list:
    """Indices of the user's inputs among all input columns (internal channels excluded)."""
    return [i for i, e in enumerate(meta["inputs"]) if not e.get("internal")]


def public_outputs(meta) -> list:
    """Indices of the user's outputs among all output rows (internal outputs excluded)."""
    return [i for i, e in enumerate(meta["outputs"]) if not e.get("internal")]


def states(meta) -> list:
    """Names of the first-order states (armature currents), in state order after (q, q̇)."""
    return list((meta.get("electromechanical") or {}).get("states", []))


def matrices(model, p):
    """(Le, Re, Kb, Ge, Kt) of the generated ``electrical`` function, or None."""
    if not states(model.meta):
        return None
    return tuple(np.asarray(a.full()) for a in model.function("electrical")(p))


def couple(model, A, B, C, p):
    """The mechanical (A, B, C) with every column and row, plus the current states."""
    em = matrices(model, p)
    if em is None:
        return A, B, C
    Le, Re, Kb, Ge, Kt = em
    if np.max(np.abs(C @ B), initial=0.0) > 1e-9 * max(np.max(np.abs(C)), 1.0) * \
            max(np.max(np.abs(B)), 1.0):
        raise ValueError("the back-emf needs outputs that read positions only (C B = 0)")
    ne = Le.shape[0]
    Li = np.linalg.inv(Le)
    A_f = np.block([[A, B @ Kt], [-Li @ Kb @ C @ A, -Li @ Re]])
    B_f = np.vstack([B, Li @ Ge])
    C_f = np.hstack([C, np.zeros((C.shape[0], ne))])
    return A_f, B_f, C_f


def public(model, A, B, C):
    """Drop the internal input columns and output rows."""
    ii, oo = public_inputs(model.meta), public_outputs(model.meta)
    B, C = B[:, ii], C[oo]
    return A, B, C, np.zeros((C.shape[0], B.shape[1]))


def close_exact(model, H, s, p):
    """H_f(s) of the mechanics closed by the motors; ``H``: (N, n_out, n_in) at ``s`` (N)."""
    em = matrices(model, p)
    if em is None:
        return H
    Le, Re, Kb, Ge, Kt = em
    out = np.empty_like(H)
    for k, (Hk, sk) in enumerate(zip(H, s)):
        Z = Le * sk + Re + sk * Kb @ Hk @ Kt
        out[k] = Hk + Hk @ Kt @ np.linalg.solve(Z, Ge - sk * Kb @ Hk)
    return out


def limits(model, p) -> dict:
    """{public input index: limit} of the inputs that saturate (amplifier ranges)."""
    em = model.meta.get("electromechanical") or {}
    names = list(model.parameter_names)
    return {model.input_index(i): float(p[names.index(par)])
            for i, par in em.get("limits", {}).items()}


def nonlinear(model) -> list:
    """The nonlinear laws the linear analysis omits: [{channel, law, level, rate, doc}]."""
    return list((model.meta.get("electromechanical") or {}).get("nonlinear", []))


def linear_note(model) -> str:
    """What the linear analysis does with the nonlinear laws (one line), or ''."""
    em = model.meta.get("electromechanical") or {}
    return em.get("linear_analysis", "") if em.get("nonlinear") else ""
