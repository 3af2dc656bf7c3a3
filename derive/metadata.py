"""The self-description of a generated configuration (``generated/<name>/metadata.json``).

Everything a consumer needs and nothing it would have to re-derive: the parameter vector
(names, kinds, signs, each set's values and units, dimensionless groups), inputs and outputs
(names, kinds, components, unit kinds), rigid coordinates, fields and the unknowns of the exact
solution, the methods that apply (sizes) and those that do not (why), and the FEM assembly
rule. JSON-able, sorted, deterministic.
"""
from __future__ import annotations

SCHEMA = 1


def quantity_units(units: dict) -> dict:
    """Unit names of the quantities outputs and inputs carry, from a set's parameter units."""
    text = " ".join(units.values())
    if "lbf" in text:
        return {"length": "in", "angle": "rad", "torque": "lbf*in", "force": "lbf", "time": "s",
                "angular acceleration": "rad/s^2", "voltage": "V"}
    if "kg" in text or "Pa" in text or " m" in f" {text}" or "N" in text:
        return {"length": "m", "angle": "rad", "torque": "N*m", "force": "N", "time": "s",
                "angular acceleration": "rad/s^2", "voltage": "V"}
    return {"length": "1", "angle": "rad", "torque": "1", "force": "1", "time": "1",
                "angular acceleration": "1", "voltage": "1"}


def metadata(cfg, system, names, exact, methods, layout, unavailable) -> dict:
    """The contract (generated/<name>/metadata.json) of a derivation: parameters, sets, units,
    inputs, outputs, coordinates, fields, methods and why others do not apply, the FEM rule."""
    specs = cfg.param_specs
    sets = {}
    for sname, table in sorted(cfg.parameter_sets.items()):
        units = {k: u for k, (_v, u) in table.items()}
        sets[sname] = {"values": {k: v for k, (v, _u) in sorted(table.items())},
                       "units": dict(sorted(units.items())),
                       "quantity_units": quantity_units(units)}
    groups = [{"name": g.name, "constraint": g.constraint, "doc": g.doc}
              for g in (cfg.scaling.groups if cfg.scaling else ())]
    reference = system.beam.name if system.has_beam else (
        system.fields[0].name if system.fields else None)
    tip_outputs = [i for i, o in enumerate(system.outputs.values())
                   if o.unit == "length"]
    meta = {
        "schema": SCHEMA,
        "config": cfg.name,
        "parameters": [{"name": n, "kind": specs[n].kind, "constraint": specs[n].constraint,
                        "doc": specs[n].doc} for n in names],
        "all_parameters": sorted(specs),
        # parameters outside the vector: the assumption changes that would use them
        "parameter_assumptions": cfg.enabling_assumptions(),
        "parameter_sets": sets,
        "default_set": cfg.default_set,
        "groups": groups,
        "assumptions": dict(sorted(cfg.assumptions.items())),
        "inputs": [_signal(n, i, system.channels, system.owner, cfg.active_inputs)
                   for n, i in system.inputs.items()],
        "outputs": [_signal(n, o, system.internal_outputs, system.owner, cfg.outputs)
                    for n, o in system.outputs.items()],
        "coordinates": [{"name": q.func.__name__, "rigid": int(system.rigid_rate[q])}
                        for q in system.coords],
        "fields": [{"name": f.name, "order": f.order, "component": f.component,
                    "slice": list(exact.fields[f.name].slice) if exact else None}
                   for f in system.fields],
        "exact": {"unknowns": exact.unknowns, "n": exact.matrix.shape[0]} if exact else None,
        "reference_field": reference,
        # ω² = ω²(λ = 1) · λ^power: λ is the beam eigenvalue (power 4) or, without a beam, the
        # first field's wavenumber (power 2)
        "lambda_power": (system.beam.order if system.has_beam else
                         system.fields[0].order) if system.fields else None,
        "sign_output": tip_outputs[0] if tip_outputs else 0,
        "methods": methods,
        "unavailable": {k: v for k, v in sorted(unavailable.items()) if v},
        "fem": layout,
        "lambda_max": float(cfg.method_option("exact", "lambda_max", 200)),
        "report": cfg.report,
        "maneuvers": cfg.maneuvers,
    }
    if cfg.modal_damping:
        meta["modal_damping"] = dict(sorted(cfg.modal_damping.items()))
    if system.first_order or system.nonlinear or system.limits:
        meta["electromechanical"] = electromechanical(system)
    return meta


def _signal(name, sig, internal, owner, declared) -> dict:
    """One input or output; internal channels (motor torques, friction) and internal outputs
    (the angles a back-emf or friction law reads) are marked ``internal``."""
    if name in internal:
        return {"name": name, "kind": sig.kind, "component": owner[name], "unit": sig.unit,
                "internal": True}
    return {"name": name, "kind": sig.kind, "component": declared[name]["component"],
            "unit": sig.unit}


def electromechanical(system) -> dict:
    """First-order states (armature currents: the generated function ``electrical``),
    nonlinear laws the linear analysis omits, input limits (amplifier ranges)."""
    return {
        "states": [fo.name for fo in system.first_order],
        "nonlinear": [{"channel": nl.channel, "law": nl.law, "level": str(nl.level),
                       "rate": nl.rate, "doc": nl.doc} for nl in system.nonlinear],
        "limits": {name: str(sym) for name, sym in sorted(system.limits.items())},
        "linear_analysis": ("nonlinear laws omitted: " + "; ".join(nl.doc for nl in
                                                                    system.nonlinear))
        if system.nonlinear else "linear",
    }
