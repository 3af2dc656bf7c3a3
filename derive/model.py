"""One configuration, derived by every method: the functions and the metadata of the contract.

``derive_configuration(cfg)`` runs Hamilton's principle on the assembled components and returns
a :class:`Derivation`: :class:`FunctionSpec` entries (plain SymPy expressions with named inputs,
which the templates print as CasADi Functions) and ``meta``, the JSON-able description of
everything a consumer needs — parameters with units and constraints, inputs, outputs, states,
methods available and their sizes, the FEM assembly rule (like acados' JSON layout).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from ..runtime.errors import ConfigError
from .components import COMPONENT_TYPES, Input, Output, System, build_system
from .config import Configuration
from .discretize import (assumed_modes, assumed_modes_apply, fem_layout, finite_elements, h,
                         point_model, x_e)
from .exact import _reference_frequency, derive_exact, lam, rigid_values, separable, xi
from .metadata import metadata
from .motion_model import build_chain, motion_functions, motion_meta
from .variational import hamilton


@dataclass
class FunctionSpec:
    """A CasADi Function to build: inputs (name, [symbols]) and outputs (name, Matrix)."""
    name: str
    doc: str
    inputs: list            # [(name, [sympy Symbol, ...])]
    outputs: list           # [(name, sympy Matrix)]
    jacobians: list = field(default_factory=list)  # [(new output, of output, wrt input)]


@dataclass
class Derivation:
    """Everything derived for one configuration: parameters, the assembled system, equations of
    motion, exact and Ritz models, the FunctionSpecs to print and the metadata."""
    config: Configuration
    parameters: list          # names, order of p
    param_symbols: list
    system: object
    equations: object         # EquationsOfMotion (None without continua)
    exact: object
    assumed: object
    points: object
    functions: list           # [FunctionSpec]
    meta: dict


def _complex_parts(matrix: sp.Matrix, a, b):
    """Real and imaginary parts of M(λ) at λ = a + ib, term by term."""
    re, im = [], []
    for e in matrix:
        r, i = sp.expand_complex(e.subs(lam, a + sp.I * b)).as_real_imag()
        re.append(r)
        im.append(i)
    shape = matrix.shape
    return sp.Matrix(*shape, re), sp.Matrix(*shape, im)


def _stack(rows: dict, width: int) -> sp.Matrix:
    return sp.Matrix.vstack(*rows.values()) if rows else sp.zeros(0, width)


def derive_configuration(cfg: Configuration) -> Derivation:
    """Derive ``cfg`` by every method (Hamilton's principle, exact, assumed modes, FEM, lumped);
    derivation errors become one-line ConfigErrors."""
    try:
        return _derive(cfg)
    except ValueError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{cfg.name}: {exc}") from None


def _derive(cfg: Configuration) -> Derivation:
    if any(COMPONENT_TYPES[c.type].motion_only for c in cfg.active_components):
        return _derive_motion_only(cfg)
    system = build_system(cfg)
    names = cfg.parameters
    psyms = [system.symbols[n] for n in names]
    P = ("p", psyms)
    points = point_model(system)
    functions = [FunctionSpec(
        "point_model", "Bodies, springs, inputs and outputs on the point quantities: M, K "
        "(2T, 2V Hessians), G (δW = u·G δp), C (y = C p).", [P],
        [("M", points.mass), ("K", points.stiffness), ("G", points.inputs),
         ("C", points.outputs)])]
    methods, unavailable = {}, {}
    eom = ex = am = None
    n_am = int(cfg.method_option("assumed_modes", "max_modes", 12))
    if system.fields:
        eom = hamilton(system)
        why_not = separable(eom)
        if why_not is None and _loaded_free_body(system, eom):
            why_not = ("an end load on a beam of a free body: the boundary determinant is "
                       "rounding noise near the rigid mode (spurious roots at λ ≈ 1e-4); "
                       "prescribe the body's motion, or use fem / assumed_modes")
        if why_not is None:
            ex = derive_exact(eom)
            ex_c = None
            if ex.waves:   # δ(λ), ε(λ) of an axial load: no closed-form complex parts
                unavailable["zeros"] = ("the axially loaded beam's wavenumbers √(n/2 ± "
                                        "√(n²/4 + λ⁴)) have no real/imaginary split here; "
                                        "the Ritz models' zeros: --method fem or "
                                        "assumed_modes")
            else:
                ex_c = derive_exact(eom, basis="complex")   # for complex λ (zeros)
            functions += _exact_functions(system, ex, ex_c, P)
            methods["exact"] = {"n": 0}
            methods["system_modes"] = {"n": int(cfg.method_option("system_modes", "modes", 4))}
        else:
            unavailable.update(exact=why_not, system_modes=why_not)
            lam_c = sp.Symbol("λc")
            omega2 = -_reference_frequency(eom)[1].subs(lam, lam_c)
            functions.append(FunctionSpec("frequency", "ω²(λ) from the reference field equation.",
                                          [("lam", [lam_c]), P],
                                          [("omega2", sp.Matrix([omega2]))]))
        loads = {}
        for fname, (Me, Ke) in finite_elements(system, loads).items():
            functions.append(FunctionSpec(
                f"fem_{fname}", f"Element of field {fname} on [x_e, x_e + h]: Me, Ke on "
                "(coordinates, node a, node b).", [("x_e", [x_e]), ("h", [h]), P],
                [("Me", Me), ("Ke", Ke)]))
        for fname, Fe in loads.items():
            functions.append(FunctionSpec(
                f"fem_load_{fname}", f"Consistent load vector of a dead load on an element "
                f"of field {fname}: Fe = −∂V₁/∂(coordinates, node a, node b).",
                [("x_e", [x_e]), ("h", [h]), P], [("Fe", Fe)]))
        methods["fem"] = {"n": int(cfg.method_option("fem", "elements", 6))}
        if assumed_modes_apply(system) is None:
            am = assumed_modes(system, points, n_am)
            functions.append(FunctionSpec(
                "assumed_modes", f"M, K, B, C of the {n_am}-cantilever-mode Ritz model "
                "(coordinates, q1..qn).", [P],
                [("M", am.mass), ("K", am.stiffness), ("B", am.input), ("C", am.outputs),
                 ("M_beam", am.beam_mass)]))
            if am.load is not None:
                functions.append(FunctionSpec(
                    "assumed_modes_load", f"Dead-load vector F = −∂V₁/∂(coordinates, "
                    f"q1..q{n_am}) of the assumed-mode model.", [P], [("F", am.load)]))
            methods["assumed_modes"] = {"n": int(cfg.method_option("assumed_modes", "modes", 4)),
                                        "max": n_am,
                                        "cantilever_roots": [float(r) for r in am.roots]}
    else:
        methods["lumped"] = {"n": 0}
    if system.first_order:
        functions.append(_electrical_function(system, P))
    if cfg.scaling is not None:
        functions += _scaling_functions(cfg, names)
    if system.has_load:
        functions.append(FunctionSpec(
            "static_load", "Dead loads on the point quantities: F_pq = −∂V₁/∂p.", [P],
            [("F", points.loads)]))
    axial = _axial_scales(system, P)
    if axial is not None:
        functions.append(axial[0])
    layout = fem_layout(system, names)
    layout["prescribed"] = [{"coordinate": system.coords.index(q),
                             "input": list(system.inputs).index(name)}
                            for q, name in system.prescribed.items()]
    if am is None:
        unavailable["assumed_modes"] = assumed_modes_apply(system)
    chain = None
    if "galerkin" in cfg.methods:
        try:                   # a variant whose parts have no large-motion model keeps the rest
            chain, _ = build_chain(cfg)
        except ValueError as exc:
            if isinstance(exc, ConfigError):
                raise
            unavailable["galerkin"] = str(exc)
    if chain is not None:
        functions += motion_functions(chain, P, FunctionSpec)   # same symbols by name
        methods["galerkin"] = {"n": chain.functions}
    meta = metadata(cfg, system, names, ex, methods, layout, unavailable=unavailable)
    if axial is not None:
        meta["axial"] = axial[1]
    if chain is not None:
        meta["motion"] = motion_meta(cfg, chain)
    if system.has_load:
        meta["static"] = _static_meta(methods, sorted(loads) if system.fields else [])
    return Derivation(cfg, names, psyms, system, eom, ex, am, points, functions, meta)


def _derive_motion_only(cfg: Configuration) -> Derivation:
    """A configuration with large-motion components only (joints, members, a contact plane):
    the Galerkin model of :mod:`derive.motion_model`, no linear field model."""
    chain, symbols = build_chain(cfg)
    names = cfg.parameters
    psyms = [symbols.get(n) or sp.Symbol(n, positive=True) for n in names]
    functions = motion_functions(chain, ("p", psyms), FunctionSpec)
    system = System()
    for iname, inp in chain.inputs.items():
        system.inputs[iname] = Input(inp.kind, None, {}, inp.unit)
    for oname, (kind, _expr, unit) in chain.outputs.items():
        system.outputs[oname] = Output(kind, None, unit)
    why = "a large-motion model only (joints, members, constraints): see galerkin"
    unavailable = {m: why for m in ("exact", "system_modes", "assumed_modes", "fem", "lumped")}
    methods = {"galerkin": {"n": chain.functions}}
    meta = metadata(cfg, system, names, None, methods, {"fields": [], "prescribed": []},
                    unavailable=unavailable)
    meta["coordinates"] = [{"name": c.name, "rigid": int(c.kind == "joint")}
                           for c in chain.coords]
    meta["motion"] = motion_meta(cfg, chain)
    return Derivation(cfg, names, psyms, system, None, None, None, None, functions, meta)


def _exact_functions(system, ex, ex_c, P):
    n = ex.matrix.shape[0]
    lam_c = sp.Symbol("λc")
    a, b = sp.symbols("λr λi", real=True)
    C = _stack(ex.outputs, n)
    G = _stack(ex.input_rows, n)
    z = sp.symbols(f"z0:{n}")
    zmap = {sp.Symbol(u): zz for u, zz in zip(ex.unknowns, z)}
    kin_d = ex.kinetic_density.subs(zmap)
    kin_l = ex.kinetic_lumped.subs(zmap)
    rates = sp.Matrix([sp.diff(sol.wavenumber, lam) for sol in ex.fields.values()])
    mass, G_rigid = _rigid_mode(system, ex)
    L = ("lam", [lam_c])
    sub = {lam: lam_c}
    M_c, rates_c = ex.matrix.subs(sub), rates.subs(sub)
    out = [
        FunctionSpec("characteristic",
                     "Boundary matrix M(λ), input columns B (M z = B U), output rows C "
                     "(y = C z), input-work rows G, phase rates dΛ/dλ of the fields, dM/dλ.",
                     [L, P], [("M", M_c), ("B", ex.rhs.subs(sub)), ("C", C.subs(sub)),
                              ("G", G.subs(sub)), ("rates", rates_c)],
                     [("dM", "M", "lam")]),
        FunctionSpec("characteristic_value",
                     "M(λ) and the phase rates alone: the root walks' and the root-count "
                     "certificate's evaluations, which need no derivative and no B, C, G.",
                     [L, P], [("M", M_c), ("rates", rates_c)])]
    if ex_c is not None:
        C_c = _stack(ex_c.outputs, n)
        Mr, Mi = _complex_parts(ex_c.matrix, a, b)
        br, bi = _complex_parts(ex_c.rhs, a, b)
        Cr, Ci = _complex_parts(C_c, a, b)
        out.append(FunctionSpec(
            "characteristic_complex",
            "Re/Im of M, B, C at complex λ = lam_re + i lam_im (exponential basis, "
            "bounded in the first quadrant), and ∂/∂lam_re.",
            [("lam_re", [a]), ("lam_im", [b]), P],
            [("M_re", Mr), ("M_im", Mi), ("B_re", br), ("B_im", bi), ("C_re", Cr), ("C_im", Ci)],
            [("dM_re", "M_re", "lam_re"), ("dM_im", "M_im", "lam_re"),
             ("dC_re", "C_re", "lam_re"), ("dC_im", "C_im", "lam_re"),
             ("dB_re", "B_re", "lam_re"), ("dB_im", "B_im", "lam_re")]))
    for name, sol in ex.fields.items():
        out.append(FunctionSpec(
            f"mode_basis_{name}", f"Rows F, F', ... (d/dx) of the basis of field {name} at "
            f"ξ = x/L; frame offset (R + Lξ for a beam riding a hub, else 0).",
            [("xi", [xi]), L, P], [("basis", sol.basis.subs(sub)),
                                    ("frame", sp.Matrix([sol.frame]))]))
    out += [
        FunctionSpec("modal_kinetic", "2T of a mode z: density per unit ξ, and point bodies.",
                     [("xi", [xi]), L, ("z", list(z)), P],
                     [("density", sp.Matrix([kin_d.subs(sub)])),
                      ("lumped", sp.Matrix([kin_l.subs(sub)]))]),
        FunctionSpec("frequency", "ω²(λ) from the reference field equation.",
                     [L, P], [("omega2", sp.Matrix([ex.omega_squared.subs(sub)]))]),
        FunctionSpec("rigid_mode", "2T of the rigid-body motion at unit rate, and the outputs "
                     "and input-work rows in it (a prescribed rigid motion: mass 1, driven by "
                     "its acceleration alone).", [P],
                     [("mass", sp.Matrix([mass])),
                      ("C", sp.Matrix([rigid_values(system, o.expr)
                                       for o in system.outputs.values()])),
                      ("G", sp.Matrix(G_rigid))]),
    ]
    return out


def _rigid_mode(system, ex):
    """(2T, input rows) of the rigid-body mode. With a prescribed coordinate the rigid motion
    *is* the prescribed one: its constraint q̈ = u has unit 'mass' and only u drives it."""
    if not system.prescribed:
        return ex.rigid_modal_mass, [rigid_values(system, sum(c * q for q, c in i.work.items()))
                                     for i in system.inputs.values()]
    rigid = [q for q in system.coords if system.rigid_rate[q]]
    if len(rigid) != 1 or rigid[0] not in system.prescribed:
        raise ValueError("a prescribed coordinate must be the only rigid coordinate")
    return sp.Integer(1), [sp.Integer(int(i.prescribes is not None))
                           for i in system.inputs.values()]


def _electrical_function(system, P):
    """The first-order coordinates c (armature currents) as matrices over every mechanical
    input column and output row:  Le ċ + Re c + Kb ẏ = Ge u,  generalized force B·(Kt c)."""
    ins, outs, fos = list(system.inputs), list(system.outputs), system.first_order
    ne = len(fos)
    Kb, Ge, Kt = sp.zeros(ne, len(outs)), sp.zeros(ne, len(ins)), sp.zeros(len(ins), ne)
    for k, fo in enumerate(fos):
        for o, b in fo.rate.items():
            Kb[k, outs.index(o)] += b
        for i, g in fo.drive.items():
            Ge[k, ins.index(i)] += g
        for i, f in fo.force.items():
            Kt[ins.index(i), k] += f
    return FunctionSpec(
        "electrical", "First-order coordinates (armature currents): Le c' + Re c + Kb y' = Ge u "
        "(y: every output, u: every input), the generalized force of channel j is (Kt c)_j.",
        [P], [("Le", sp.diag(*[fo.inductance for fo in fos])),
              ("Re", sp.diag(*[fo.resistance for fo in fos])), ("Kb", Kb), ("Ge", Ge),
              ("Kt", Kt)])


def _loaded_free_body(system, eom) -> bool:
    """An axially loaded beam (a constant w'' term) together with a free rigid coordinate."""
    from .components import x
    from .exact import _axial_coefficient
    free_rigid = [q for q in system.free_coords()
                  if system.rigid_rate[q] and q not in system.prescribed]
    if not free_rigid:
        return False
    for fld in system.fields:
        feq = eom.field_equations[fld.name]
        top = sp.diff(fld.func, x, fld.order)
        if fld.order == 4 and _axial_coefficient(feq, fld.func, feq.coeff(top), fld.length) != 0:
            return True
    return False


def _static_meta(methods, fields) -> dict:
    """The statics of a dead load: K q = F (Ritz methods; prescribed coordinates at rest);
    ``fields``: those with an element load vector ``fem_load_<field>``."""
    ritz = sorted(m for m in methods if m in ("fem", "assumed_modes", "lumped"))
    return {"load": "dead (the weight: −∂V₁/∂q of V₁ = −∫ q y dx)", "methods": ritz,
            "fem_fields": fields,
            "unavailable": {m: "the boundary matrix holds the homogeneous solution only: a "
                               "distributed load needs a particular solution (use fem or "
                               "assumed_modes)" for m in ("exact", "system_modes")}}


def _axial_scales(system, P):
    """For a beam that declares a steady rate or an end load: the function giving EI, ρA, L
    (so that γ = Ω√(ρAL⁴/EI), n = NL²/EI, δ = R/L can be set by any consumer) and the names
    of the parameters in those roles (None where the configuration has none)."""
    port = next((p for p in system.ports.values() if "axial" in p), None)
    if port is None or not (port["axial"]["rate"] or port["axial"]["end_load"]):
        return None
    EI, rhoA, L = port["section"]
    spec = FunctionSpec("axial_scales", "EI, ρA and L of the beam (γ = Ω√(ρAL⁴/EI), "
                        "n = NL²/EI, δ = R/L).", [P],
                        [("scales", sp.Matrix([EI, rhoA, L]))])
    return spec, dict(sorted(port["axial"].items()))


def _scaling_functions(cfg, names):
    g = [sp.Symbol(grp.name, positive=True) for grp in cfg.scaling.groups]
    phys = cfg.scaling.to_physical(dict(zip([grp.name for grp in cfg.scaling.groups], g)))
    p = [sp.Symbol(n, positive=True) for n in names]
    values = {n: v for n, v in zip(names, p)}
    groups = cfg.scaling.to_groups(values)
    return [FunctionSpec("groups_to_physical", "The normalized physical parameter vector of a "
                         "set of dimensionless groups.", [("g", g)],
                         [("p", sp.Matrix([sp.nsimplify(phys.get(n, 0)) for n in names]))]),
            FunctionSpec("physical_to_groups", "The dimensionless groups of a parameter vector.",
                         [("p", p)], [("g", sp.Matrix([groups[grp.name]
                                                       for grp in cfg.scaling.groups]))])]
