"""The physics of a configuration as the derivation itself states it, for the documentation.

``physics(cfg)`` runs the same derivation as code generation (:func:`.model.derive_configuration`)
and returns LaTeX of what it decided: each component's energies (kinetic and potential density of
every field, the discrete bodies and springs), the field equations and the natural/geometric
boundary conditions Hamilton's principle produced, the rigid-coordinate equations, the inputs'
virtual work and the outputs — so a documentation page cannot disagree with the generated code.
"""
from __future__ import annotations

import sympy as sp

from .config import Configuration
from .model import derive_configuration


def _latex(expr) -> str:
    return sp.latex(expr, ln_notation=True)


def physics(cfg: Configuration) -> dict:
    """LaTeX of the derivation of ``cfg`` (JSON-able: strings and lists only).

    Returns
    -------
    dict
        ``name``, ``description``, ``components`` [(name, type, docstring first line)],
        ``fields`` [{name, T, V, equation}], ``discrete`` {T, V}, ``boundary`` [{field, end,
        kind, variation, condition}], ``coordinates`` [{q, equation}], ``inputs``, ``outputs``.
    """
    d = derive_configuration(cfg)
    system, eqs = d.system, d.equations
    from .components import COMPONENT_TYPES
    comps = []
    for name, decl in cfg.components.items():
        cls = COMPONENT_TYPES[decl.type]
        doc = (cls.__doc__ or "").strip().splitlines()
        comps.append({"name": name, "type": decl.type, "doc": doc[0] if doc else ""})
    fields = []
    for f in system.fields:
        fields.append({"name": f.name, "T": _latex(f.density_T), "V": _latex(f.density_V),
                       "equation": _latex(eqs.field_equations[f.name]) if eqs else ""})
    boundary = []
    if eqs:
        for bc in eqs.boundary_conditions:
            boundary.append({"field": bc.field, "end": _latex(bc.end), "kind": bc.kind,
                             "variation": bc.variation, "condition": _latex(bc.expr)})
    coords = []
    if eqs:
        for q, e in eqs.coordinate_equations.items():
            coords.append({"q": _latex(q), "equation": _latex(e)})
    inputs = []
    for n, i in system.inputs.items():
        work = sum((c * sp.Symbol(r"\delta " + sp.latex(pq)) for pq, c in i.work.items()),
                   sp.Integer(0))
        inputs.append({"name": n, "kind": i.kind, "unit": i.unit,
                       "work": _latex(i.symbol * work) if i.work else "",
                       "prescribes": _latex(i.prescribes) if i.prescribes is not None else ""})
    outputs = [{"name": n, "kind": o.kind, "unit": o.unit,
                "value": _latex(o.expr) if o.expr is not None else ""}
               for n, o in system.outputs.items()]
    return {"name": cfg.name, "description": cfg.description, "components": comps,
            "fields": fields, "discrete": {"T": _latex(system.discrete_T),
                                           "V": _latex(system.discrete_V)},
            "boundary": boundary, "coordinates": coords, "inputs": inputs,
            "outputs": outputs, "assumptions": dict(cfg.assumptions),
            "motion": {"coordinates": [c["name"] for c in d.meta["motion"]["coordinates"]],
                       "constraints": d.meta["motion"]["constraints"]}
            if "motion" in d.meta else None}
