"""Components: one class per file, found by type name (``Component.registry``).

A new component is a new module here with one :class:`~.base.Component` subclass; importing
the package registers it. :func:`build_system` assembles a configuration's active components
in stage order, then attaches the inputs and outputs the configuration declares.
"""
import importlib
import pkgutil

import sympy as sp

from .base import (Component, Field, FirstOrder, Input, Nonlinear, Output,  # noqa: F401
                   ParameterSpec, System, boundary_function, t, x)

for _mod in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _mod != "base":
        importlib.import_module(f"{__name__}.{_mod}")

COMPONENT_TYPES = dict(sorted(Component.registry.items()))


def all_assumptions() -> dict:
    """flag -> (default, doc), the union over every component type."""
    out = {}
    for ctype in COMPONENT_TYPES.values():
        out.update(ctype.assumptions)
    return dict(sorted(out.items()))


def assembly(config, symbols: dict):
    """(component declaration, {role: Symbol}) of the active components in stage order;
    parameter symbols are shared through ``symbols`` (name → Symbol; a signed role is real,
    the others positive)."""
    order = {c.name: i for i, c in enumerate(config.active_components)}
    comps = sorted(config.active_components,
                   key=lambda c: (COMPONENT_TYPES[c.type].stage, order[c.name]))
    for comp in comps:
        ctype = COMPONENT_TYPES[comp.type]
        sym = {}
        for role in ctype.parameter_roles(config.assumptions, comp.options):
            if role not in comp.params:
                continue
            name = comp.params[role]
            signed = ctype.roles[role].constraint == "real"    # e.g. an axial end load
            s = symbols.get(name) or (sp.Symbol(name, real=True) if signed
                                      else sp.Symbol(name, positive=True))
            sym[role] = symbols[name] = s
        yield comp, sym


def build_system(config) -> System:
    """Assemble the Lagrangian of a configuration from its active components."""
    system = System()
    for comp, sym in assembly(config, system.symbols):
        COMPONENT_TYPES[comp.type].contribute(system, sym, config.assumptions, comp)
    _apply_aliases(system)
    decls = config.components
    for iname, spec in config.active_inputs.items():
        comp = decls[spec["component"]]
        u = sp.Function(iname, real=True)(t)
        inp = COMPONENT_TYPES[comp.type].input(system, spec["kind"], comp, config.assumptions, u)
        system.inputs[iname] = inp
        if inp.prescribes is not None:
            q = system.aliases.get(inp.prescribes, inp.prescribes)
            if q in system.prescribed or q in system.identified:
                raise ValueError(f"input {iname}: coordinate {q.func.__name__} cannot be "
                                 "prescribed (already prescribed, or a field end)")
            system.prescribed[q] = iname
    for oname, spec in config.active_outputs.items():
        comp = decls[spec["component"]]
        ctype = COMPONENT_TYPES[comp.type]
        if "at" in spec:
            out = ctype.output_at(system, spec["kind"], comp, config.assumptions, spec["at"])
        else:
            out = ctype.output(system, spec["kind"], comp, config.assumptions)
        system.outputs[oname] = Output(out.kind, out.expr.xreplace(system.aliases), out.unit)
    _attach_internal(system)
    for inp in system.inputs.values():
        work = {}
        for pq, c in inp.work.items():
            pq = system.aliases.get(pq, pq)
            work[pq] = work.get(pq, 0) + c
        inp.work = work
    return system


def _attach_internal(system: System) -> None:
    """Internal channels (motor torques, friction) and internal outputs (the angles whose
    rates a back-emf or a friction law reads) go after the declared inputs and outputs."""
    for name, inp in system.channels.items():
        if name in system.inputs or name in system.outputs:
            raise ValueError(f"name {name} is taken by a declared input or output")
        system.inputs[name] = inp
    for name, out in system.internal_outputs.items():
        if name in system.inputs or name in system.outputs:
            raise ValueError(f"name {name} is taken by a declared input or output")
        system.outputs[name] = Output(out.kind, out.expr.xreplace(system.aliases), out.unit)
    for fo in system.first_order:
        if not fo.drive:
            raise ValueError(f"{fo.name}: no voltage input drives it (declare an input of "
                             "kind voltage on the motor)")


def _apply_aliases(system: System) -> None:
    """A coordinate that moves with another (rigid shaft: ψ ≡ θ) is replaced by it."""
    if not system.aliases:
        return
    reps = dict(system.aliases)
    system.discrete_T = system.discrete_T.xreplace(reps)
    system.discrete_V = system.discrete_V.xreplace(reps)
    for fld in system.fields:
        fld.density_T = fld.density_T.xreplace(reps)
        fld.point_T = {k: v.xreplace(reps) for k, v in fld.point_T.items()}
    system.coords = [q for q in system.coords if q not in reps]
    system.coordinate_of = {k: reps.get(q, q) for k, q in system.coordinate_of.items()}
