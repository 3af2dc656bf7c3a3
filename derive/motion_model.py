"""The large-motion model of a configuration: Lagrange's equations of :mod:`derive.motion` as
generated functions, and their part of the contract (``meta["motion"]``).

Functions (q coordinates, qd rates, u inputs, p parameters, b basis numbers):

- ``motion_mass(q, p, b) → (M, Q)``: M(q) q̈ + h = Q u + Gᵀλ;
- ``motion_bias(q, qd, p, b) → h``;
- ``motion_energy(q, qd, p, b) → (T, V)``;
- ``motion_outputs(q, qd, p, b) → y`` (the declared outputs that are not multipliers);
- ``motion_constraint(q, qd, p, b) → (g, G, gamma)``, g̈ = G q̈ + γ (with constraints);
- ``motion_dae(x, z, u, p, b, s) → (ode, alg)`` and its Jacobians: the index-1 DAE with
  x = (q, q̇), z = (q̈, λ), ode = (q̇, q̈),
  alg = (M q̈ + h − Q u − Gᵀλ, G q̈ + γ + 2α G q̇ + β² g) — Baumgarte's stabilisation of the
  acceleration-level constraint, s = (α, β) [1/s] (Baumgarte 1972).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from . import families
from .components import COMPONENT_TYPES, assembly
from .motion import Chain, lagrange

NODES = 64          # Gauss–Legendre nodes of the sampled shapes (products of 6 modes exact)


def build_chain(cfg) -> tuple[Chain, dict]:
    """Assemble the large-motion Lagrangian of a configuration's active components."""
    chain = Chain()
    chain.functions = int(cfg.method_option("galerkin", "modes", 4))
    symbols = {}
    for comp, sym in assembly(cfg, symbols):
        COMPONENT_TYPES[comp.type].contribute_motion(chain, sym, cfg.assumptions, comp)
    decls = cfg.components
    for iname, spec in cfg.active_inputs.items():
        comp = decls[spec["component"]]
        chain.inputs[iname] = COMPONENT_TYPES[comp.type].motion_input(
            chain, spec["kind"], comp, cfg.assumptions)
    for oname, spec in cfg.active_outputs.items():
        comp = decls[spec["component"]]
        expr, unit = COMPONENT_TYPES[comp.type].motion_output(chain, spec["kind"], comp,
                                                             cfg.assumptions)
        chain.outputs[oname] = (spec["kind"], expr, unit)
    return chain, symbols


def motion_functions(chain: Chain, P, spec_class) -> list:
    """The FunctionSpecs of the module docstring."""
    M, h, Q, g, G, gamma, T, V = lagrange(chain)
    q = [c.q for c in chain.coords]
    qd = [c.qd for c in chain.coords]
    n, m = len(q), g.shape[0]
    B = ("b", list(chain.basis))
    Qin, QDin = ("q", q), ("qd", qd)
    mech = [(name, expr) for name, (_k, expr, _u) in chain.outputs.items()
            if not isinstance(expr, tuple)]
    y = sp.Matrix([expr for _n, expr in mech]) if mech else sp.zeros(0, 1)
    specs = [
        spec_class("motion_mass", "Mass matrix M(q) and input matrix Q(q) of Lagrange's "
                   "equations M q̈ + h = Q u + Gᵀλ.", [Qin, P, B], [("M", M), ("Q", Q)]),
        spec_class("motion_bias", "h(q, q̇) = (∂²T/∂q̇∂q) q̇ − ∂T/∂q + ∂V/∂q.",
                   [Qin, QDin, P, B], [("h", h)]),
        spec_class("motion_energy", "Kinetic and potential energy T, V.", [Qin, QDin, P, B],
                   [("T", sp.Matrix([T])), ("V", sp.Matrix([V]))]),
        spec_class("motion_outputs", "The declared outputs (not the multipliers).",
                   [Qin, QDin, P, B], [("y", y)]),
    ]
    if m:
        specs.append(spec_class("motion_constraint", "g(q), G = ∂g/∂q, γ = (∂(G q̇)/∂q) q̇.",
                                [Qin, QDin, P, B], [("g", g), ("G", G), ("gamma", gamma)]))
    xs = [sp.Symbol(f"x{i}", real=True) for i in range(2 * n)]
    zs = [sp.Symbol(f"z{i}", real=True) for i in range(n + m)]
    us = [sp.Symbol(f"u{i}", real=True) for i in range(Q.shape[1])]
    alpha, beta = sp.Symbol("alpha_b", positive=True), sp.Symbol("beta_b", positive=True)
    sub = dict(zip(q + qd, xs))
    acc, lam = sp.Matrix(zs[:n]), sp.Matrix(zs[n:])
    u = sp.Matrix(us)
    alg = M.xreplace(sub) * acc + h.xreplace(sub)
    if us:
        alg -= Q.xreplace(sub) * u
    if m:
        Gs = G.xreplace(sub)
        alg -= Gs.T * lam
        qdv = sp.Matrix(xs[n:])
        alg = alg.col_join(Gs * acc + gamma.xreplace(sub) + 2 * alpha * Gs * qdv
                           + beta ** 2 * g.xreplace(sub))
    ode = sp.Matrix(xs[n:]).col_join(acc)
    specs.append(spec_class(
        "motion_dae", "Index-1 DAE (Baumgarte): ode = (q̇, q̈), alg = (M q̈ + h − Q u − Gᵀλ, "
        "G q̈ + γ + 2α G q̇ + β² g); x = (q, q̇), z = (q̈, λ), s = (α, β).",
        [("x", xs), ("z", zs), ("u", us), P, B, ("s", [alpha, beta])],
        [("ode", ode), ("alg", alg)],
        jacobians=[("alg_x", "alg", "x"), ("alg_z", "alg", "z")]))
    return specs


def _samples(family, n, options):
    nodes, weights = np.polynomial.legendre.leggauss(NODES)
    xi, wts = 0.5 * (nodes + 1.0), 0.5 * weights
    table = {"nodes": xi.tolist(), "weights": wts.tolist()}
    for k, key in enumerate(("psi", "dpsi", "ddpsi")):
        table[key] = np.asarray(families.shapes(family, n, xi, k, **options)).tolist()
    table["tip"] = np.asarray(families.shapes(family, n, np.array([1.0]), 0, **options))[:, 0] \
        .tolist()
    return table


def motion_meta(cfg, chain: Chain) -> dict:
    """The large-motion part of the contract: coordinates, inputs, outputs, constraints, basis
    entries and the sampled shapes of every family the runtime may use."""
    load = float(cfg.method_option("galerkin", "load_ratio", 1.0))
    fams = {}
    for d, info in chain.directions.items():
        n = info["n"]
        end = info["family"]["loaded_end"]
        fams[d] = {"clamped_free": _samples("clamped_free", n, {}),
                   "clamped_hinged": _samples("clamped_hinged", n, {}),
                   "axially_loaded": {**_samples("axially_loaded", n,
                                                 {"load": load, "end": end}),
                                      "load_ratio": load, "end": end},
                   "weighted": {"of": ["clamped_free", "clamped_hinged"],
                                "weight": info["family"]["weight"]}}
    return {
        "coordinates": [{"name": c.name, "kind": c.kind, "component": c.component,
                         "unit": c.unit, "direction": c.direction, "index": c.index,
                         "initial": c.initial, "rate": c.rate} for c in chain.coords],
        "prescribed": dict(sorted(chain.prescribed.items())),
        "inputs": [{"name": k, "kind": i.kind, "unit": i.unit, "prescribes": i.prescribes}
                   for k, i in chain.inputs.items()],
        "outputs": [{"name": k, "kind": kind, "unit": unit,
                     "multiplier": expr[1] if isinstance(expr, tuple) else None}
                    for k, (kind, expr, unit) in chain.outputs.items()],
        "constraints": [c for c, _g in chain.constraints],
        "basis": [{"name": s.name, "direction": d, "key": key, "i": i, "j": j}
                  for s, (d, key, i, j) in chain.basis.items()],
        "directions": {d: {"component": info["component"], "n": info["n"],
                           "family": info["family"]["family"],
                           "weight": info["family"]["weight"]}
                       for d, info in chain.directions.items()},
        "families": fams,
        # who holds which parameter: {component: {"type", "params": {role: name}}}
        "components": {c.name: {"type": c.type, "params": dict(sorted(c.params.items()))}
                       for c in cfg.active_components},
    }
