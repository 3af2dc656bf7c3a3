"""One configuration, derived by every method: the data object handed to the templates.

``derive_configuration(cfg)`` runs Hamilton's principle on the assembled components and returns
a :class:`Derivation` whose :class:`FunctionSpec` entries are plain SymPy expressions with named
inputs; the templates turn each into a CasADi Function (the contract between derive/ and
templates/, like acados' JSON layout).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from .components import build_system
from .config import Configuration
from .discretize import assumed_modes, finite_element, h, x_e
from .exact import derive_exact, lam, xi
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
    config: Configuration
    parameters: list          # names, order of p
    param_symbols: list
    equations: object         # EquationsOfMotion
    exact: object
    assumed: object
    element: object
    functions: list           # [FunctionSpec]
    dims: dict


def _complex_parts(matrix: sp.Matrix, a, b):
    """Real and imaginary parts of M(λ) at λ = a + ib, term by term."""
    re, im = [], []
    for e in matrix:
        r, i = sp.expand_complex(e.subs(lam, a + sp.I * b)).as_real_imag()
        re.append(r)
        im.append(i)
    shape = matrix.shape
    return sp.Matrix(*shape, re), sp.Matrix(*shape, im)


def derive_configuration(cfg: Configuration) -> Derivation:
    system = build_system(cfg)
    eom = hamilton(system)
    ex = derive_exact(eom, cfg.outputs)
    ex_c = derive_exact(eom, cfg.outputs, basis="complex")   # for complex λ (zeros)
    n_am = int(cfg.method_option("assumed_modes", "max_modes", 12))
    # cantilever admissible functions describe one beam on a hub; other chains use FEM
    am = assumed_modes(system, cfg.outputs, n_am) if len(system.fields) == 1 else None
    el = finite_element(system)

    names = cfg.parameters
    psyms = [system.symbols[n] for n in names]
    out_names = list(cfg.outputs)
    C_exact = sp.Matrix.vstack(*[ex.outputs[o] for o in out_names])
    a, b = sp.symbols("lam_re lam_im", real=True)
    lam_c = sp.Symbol("lam")
    Mr, Mi = _complex_parts(ex_c.matrix, a, b)
    br, bi = _complex_parts(ex_c.rhs, a, b)
    Cr, Ci = _complex_parts(sp.Matrix.vstack(*[ex_c.outputs[o] for o in out_names]), a, b)
    n = ex.matrix.shape[0]
    z = sp.symbols(f"z0:{n}")
    kin_d = ex.kinetic_density.subs({sp.Symbol(u): zz for u, zz in zip(ex.unknowns, z)})
    kin_l = ex.kinetic_lumped.subs({sp.Symbol(u): zz for u, zz in zip(ex.unknowns, z)})
    rates = sp.Matrix([sp.diff(sol.wavenumber, lam) for sol in ex.fields.values()])

    functions = [
        FunctionSpec("characteristic",
                     "Boundary matrix M(λ), its λ-derivative (AD) and input column b: M z = b U.",
                     [("lam", [lam_c]), ("p", psyms)],
                     [("M", ex.matrix.subs(lam, lam_c)), ("b", ex.rhs.subs(lam, lam_c)),
                      ("C", C_exact.subs(lam, lam_c)), ("rates", rates.subs(lam, lam_c))],
                     [("dM", "M", "lam")]),
        FunctionSpec("characteristic_complex",
                     "Re/Im of M, b, C at complex λ = lam_re + i lam_im (exponential basis, "
                     "bounded in the first quadrant), and ∂/∂lam_re.",
                     [("lam_re", [a]), ("lam_im", [b]), ("p", psyms)],
                     [("M_re", Mr), ("M_im", Mi), ("b_re", br), ("b_im", bi),
                      ("C_re", Cr), ("C_im", Ci)],
                     [("dM_re", "M_re", "lam_re"), ("dM_im", "M_im", "lam_re"),
                      ("dC_re", "C_re", "lam_re"), ("dC_im", "C_im", "lam_re"),
                      ("db_re", "b_re", "lam_re"), ("db_im", "b_im", "lam_re")]),
        FunctionSpec("mode_basis",
                     "Rows Y, Y', Y'', Y''' (d/dx) of the beam's basis functions at ξ; frame R + Lξ.",
                     [("xi", [xi]), ("lam", [lam_c]), ("p", psyms)],
                     [("basis", ex.basis.subs(lam, lam_c)), ("frame", sp.Matrix([ex.frame]))]),
    ] + [
        FunctionSpec(f"mode_basis_{name}",
                     f"Rows F, F' (d/dx) of the basis of field {name} at ξ = x/L_{name}.",
                     [("xi", [xi]), ("lam", [lam_c]), ("p", psyms)],
                     [("basis", sol.basis.subs(lam, lam_c))])
        for name, sol in ex.fields.items() if name != system.beam.name
    ] + [
        FunctionSpec("modal_kinetic",
                     "2T of a mode z: density per unit ξ, and hub + point bodies.",
                     [("xi", [xi]), ("lam", [lam_c]), ("z", list(z)), ("p", psyms)],
                     [("density", sp.Matrix([kin_d.subs(lam, lam_c)])),
                      ("lumped", sp.Matrix([kin_l.subs(lam, lam_c)]))]),
        FunctionSpec("frequency", "ω²(λ) from the field equation: ω² = λ⁴ EI / (ρA L⁴).",
                     [("lam", [lam_c]), ("p", psyms)],
                     [("omega2", sp.Matrix([ex.omega_squared.subs(lam, lam_c)]))]),
        FunctionSpec("rigid_mode", "2T of the rigid rotation θ̇ = 1 (modal mass of mode 0).",
                     [("p", psyms)], [("mass", sp.Matrix([ex.rigid_modal_mass]))]),
        FunctionSpec("fem_element",
                     "Hermite-cubic beam element on [x_e, x_e+h]: Me (θ, w_a, w'_a, w_b, w'_b), "
                     "Ke; tip bodies (θ, w_N, w'_N); rigid bodies and input on the coordinates; "
                     "tip-output θ coefficient.",
                     [("x_e", [x_e]), ("h", [h]), ("p", psyms)],
                     [("Me", el.mass), ("Ke", el.stiffness), ("Mtip", el.tip_mass),
                      ("Mc", el.coord_mass), ("Bc", el.coord_input),
                      ("tip_frame", sp.Matrix([el.tip_output]))]),
    ]
    if el.shaft_mass is not None:
        functions.append(FunctionSpec(
            "fem_shaft_element", "Linear torsion element of length h: Me, Ke on (φ_a, φ_b).",
            [("h", [h]), ("p", psyms)], [("Me", el.shaft_mass), ("Ke", el.shaft_stiffness)]))
    if am is not None:
        C_am = sp.Matrix.vstack(*[am.outputs[o] for o in out_names])
        functions.append(FunctionSpec(
            "assumed_modes",
            f"M, K, B, C of the {n_am}-cantilever-mode Ritz model (θ, q1..q{n_am}).",
            [("p", psyms)],
            [("M", am.mass), ("K", am.stiffness), ("B", am.input), ("C", C_am),
             ("M_beam", am.beam_mass)]))
    dims = {"n_params": len(names), "n_exact": n, "n_outputs": len(out_names),
            "n_basis": 4, "max_modes": n_am,
            "modes": int(cfg.method_option("assumed_modes", "modes", 4)),
            "elements": int(cfg.method_option("fem", "elements", 6)),
            "system_modes": int(cfg.method_option("system_modes", "modes", 4)),
            "outputs": out_names, "unknowns": ex.unknowns,
            "fields": {name: list(sol.slice) for name, sol in ex.fields.items()},
            "beam": system.beam.name, "layout": el.layout,
            "output_kinds": [cfg.outputs[o]["kind"] for o in out_names],
            "has_assumed_modes": am is not None,
            "cantilever_roots": [float(r) for r in am.roots] if am is not None else []}
    return Derivation(cfg, names, psyms, eom, ex, am, el, functions, dims)
