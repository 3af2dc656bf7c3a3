"""Ritz discretizations of the same energies: assumed modes and finite elements.

Both substitute f(x, t) = Σ Nₖ(x) aₖ(t) into T and V of the assembled :class:`System` and apply
Lagrange's equations,  d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q = Q.  The energies are quadratic, so
M = ∂²(2T)/∂q̇², K = ∂²(2V)/∂q², on the local vector (rigid coordinates, field amplitudes).

Everything that sits at a point — rigid bodies on coordinates, bodies and springs at field ends,
inputs and outputs — is written once on the *point quantities* (coordinates, then ∂ᵏf/∂xᵏ at
each field end, k < order/2) by :func:`point_model`; a method supplies only the selection
matrix S that reads the point quantities from its own unknowns (M += Sᵀ M_pq S, B = Sᵀ G_pqᵀ,
C = C_pq S).

- assumed modes: φᵢ(x) = L ψᵢ(x/L), the cantilever modes of :mod:`.admissible` (Craig et al.
  1990, Appendix B: F1 = ∫ρA(R+x)² dx, F2ᵢ+F3ᵢ = 2∫ρA(R+x)φᵢ dx, F4ᵢ = ∫ρAφᵢ² dx,
  F5ᵢ = ∫EIφᵢ''² dx), ξ-integrals by 200-point Gauss–Legendre quadrature (exact to rounding for
  the first 12 modes); the parameters stay symbolic.
- finite elements: on [xₑ, xₑ + h], f = N(ζ)·a with ζ = (x − xₑ)/h: Hermite cubics (C¹, beams),
  linear (C⁰, shafts); element matrices are exact functions of (xₑ, h) and the parameters. The
  assembly rule (which end is clamped, which end *is* a rigid coordinate) is data
  (:func:`fem_layout`) for a generic scatter-add.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .admissible import cantilever_mode, cantilever_roots, gauss_legendre
from .components import System, t, x
from .exact import xi
from .variational import at_end

zeta, x_e, h = sp.symbols("ζ xₑ hₑ", real=True)   # names no parameter can have

HERMITE = [1 - 3 * zeta ** 2 + 2 * zeta ** 3, h * (zeta - 2 * zeta ** 2 + zeta ** 3),
           3 * zeta ** 2 - 2 * zeta ** 3, h * (-zeta ** 2 + zeta ** 3)]
LINEAR = [1 - zeta, zeta]


def _velocity(expr):
    return sp.diff(expr, t)


def quadratic_form(expr, variables) -> sp.Matrix:
    """The symmetric A of a quadratic form expr = vᵀ A v (one pass over the expanded terms;
    the same as ½ ∂²expr/∂v², without n² differentiations)."""
    index = {v: i for i, v in enumerate(variables)}
    n = len(variables)
    A = [[sp.Integer(0)] * n for _ in range(n)]
    for term in sp.Add.make_args(sp.expand(expr)):
        if term == 0:
            continue
        powers = term.as_powers_dict()
        found = [(index[f], int(e)) for f, e in powers.items() if f in index]
        degree = sum(e for _, e in found)
        if degree != 2:
            raise ValueError(f"not a quadratic form in {variables}: term {term}")
        coeff = term / sp.Mul(*[variables[i] ** e for i, e in found])
        if len(found) == 1:
            i = found[0][0]
            A[i][i] += coeff
        else:
            (i, _), (j, _) = found
            A[i][j] += coeff / 2
            A[j][i] += coeff / 2
    return sp.Matrix(A)


@dataclass
class PointModel:
    """Bodies, springs, inputs and outputs on the point quantities (coordinates, field ends)."""
    quantities: list       # [q(t) | f_x..(end, t)]
    mass: sp.Matrix        # M_pq = ∂²(2T_points)/∂v²
    stiffness: sp.Matrix   # K_pq = ∂²(2V_points)/∂p²
    inputs: sp.Matrix      # G_pq (n_inputs × n_pq): δW = Σ u_j G_j · δp
    outputs: sp.Matrix     # C_pq (n_outputs × n_pq): y = C_pq p
    loads: sp.Matrix = None  # F_pq (n_pq × 1) = −∂V₁/∂p of dead loads at points (weights)


def point_model(system: System) -> PointModel:
    """The point model: bodies, springs, inputs and outputs on the point quantities (M, K, G, C)."""
    pqs = system.point_quantities()
    vel = [sp.Dummy(f"v{i}") for i in range(len(pqs))]
    pos = [sp.Dummy(f"p{i}") for i in range(len(pqs))]
    T = system.discrete_T
    V = system.discrete_V
    V1 = system.discrete_V1
    for fld in system.fields:
        for which in ("root", "tip"):
            T += at_end(fld.point_T[which], fld.func, fld.end(which))
            V += at_end(fld.point_V[which], fld.func, fld.end(which))
            V1 += at_end(fld.point_V1[which], fld.func, fld.end(which))
    T2 = sp.expand(2 * T.xreplace({_velocity(q): v for q, v in zip(pqs, vel)}))
    V2 = sp.expand(2 * V.xreplace(dict(zip(pqs, pos))))
    for what, expr in (("kinetic", T2), ("potential", V2)):
        left = [f for f in expr.atoms(sp.Function, sp.Derivative) if f.has(t)]
        if left:
            raise ValueError(f"point {what} energy depends on {left[0]}, which is not a point "
                             "quantity (only f and f_x at field ends)")
    M = quadratic_form(T2, vel)
    K = quadratic_form(V2, pos)

    def rows(exprs):
        out = []
        for e in exprs:
            e = sp.expand(e)
            r = [e.coeff(q) for q in pqs]
            if sp.expand(e - sum(c * q for c, q in zip(r, pqs))) != 0:
                raise ValueError(f"not linear in the point quantities: {e}")
            out.append(r)
        return sp.Matrix(len(out), len(pqs), lambda i, j: out[i][j])

    G = rows([sum(c * pq for pq, c in inp.work.items()) for inp in system.inputs.values()])
    C = rows([o.expr for o in system.outputs.values()])
    F = -rows([V1]).T if system.has_load else None
    return PointModel(pqs, M, K, G, C, F)


def linear_form(expr, variables) -> sp.Matrix:
    """The column f of a linear form expr = fᵀ v (an error if any term is not linear)."""
    expr = sp.expand(expr)
    f = sp.Matrix([expr.coeff(v) for v in variables])
    if sp.expand(expr - sum(c * v for c, v in zip(f, variables))) != 0:
        raise ValueError(f"a dead-load potential that is not linear in {variables}")
    return f


def _field_matrices(system, fld, shapes, dshape, amplitudes):
    """2T, 2V densities of one field with f = Σ Nₖ aₖ substituted; local vector = (q, a).

    ``shapes[k]``: Nₖ(x); ``dshape(N, n)``: ∂ⁿN/∂xⁿ. Returns (M density, K density, second-
    order K density or None, load density F = −∂V₁/∂(q, a) of a dead load or None)."""
    nc = len(system.coords)
    qd = [sp.Dummy(f"qd{i}") for i in range(nc)]
    qq = [sp.Dummy(f"q{i}") for i in range(nc)]
    ad = [sp.Dummy(f"ad{i}") for i in range(amplitudes)]
    aa = [sp.Dummy(f"a{i}") for i in range(amplitudes)]
    f = fld.func

    def subst(expr):
        reps = {}
        for d in sp.sympify(expr).atoms(sp.Derivative):
            if d.expr == f:
                kx = sum(n for v, n in d.variable_count if v == x)
                kt = sum(n for v, n in d.variable_count if v == t)
                if kt > 1:
                    raise ValueError(f"{fld.name}: acceleration in an energy density")
                amps = ad if kt else aa
                reps[d] = sum(dshape(N, kx) * a for N, a in zip(shapes, amps))
            elif d.expr in system.coords and d.derivative_count == 1:
                reps[d] = qd[system.coords.index(d.expr)]
        out = sp.sympify(expr).xreplace(reps)
        out = out.xreplace({f: sum(N * a for N, a in zip(shapes, aa))})
        return out.xreplace(dict(zip(system.coords, qq)))

    T2 = sp.expand(2 * subst(fld.density_T))
    V2 = sp.expand(2 * subst(fld.density_V))
    K2 = F = None
    if fld.density_V2 != 0:
        K2 = quadratic_form(sp.expand(2 * subst(fld.density_V2)), qq + aa)
    if fld.density_V1 != 0:
        F = -linear_form(subst(fld.density_V1), qq + aa)
    return quadratic_form(T2, qd + ad), quadratic_form(V2, qq + aa), K2, F


# -- assumed modes ------------------------------------------------------------------------------
@dataclass
class RitzModel:
    """An assumed-mode model: mass, stiffness, input and output matrices on the admissible
    functions."""
    mass: sp.Matrix        # M on (coordinates, q1..qn)
    stiffness: sp.Matrix   # K
    input: sp.Matrix       # B (n × n_inputs)
    outputs: sp.Matrix     # C (n_outputs × n)
    beam_mass: sp.Matrix   # the beam's share of M (the report's F coefficients)
    roots: tuple = ()
    load: sp.Matrix = None  # F (n × 1): the dead loads' generalized forces, −∂V₁/∂(q, a)


def assumed_modes_apply(system: System) -> str | None:
    """None when cantilever assumed modes describe the system, else the reason they do not."""
    if len(system.fields) != 1 or system.fields[0].order != 4 or \
            not system.fields[0].clamped_root:
        return "cantilever assumed modes describe one beam clamped to a rigid body"
    if system.fields[0].pinned_tip:
        return "cantilever assumed modes do not vanish at a pinned tip"
    return None


def assumed_modes(system: System, points: PointModel, n: int, quadrature: int = 200) -> RitzModel:
    """The assumed-mode (cantilever-mode) Ritz model of the system's energies, n functions per
    field."""
    reason = assumed_modes_apply(system)
    if reason:
        raise ValueError(reason)
    beam = system.fields[0]
    L = beam.length
    roots = cantilever_roots(n)
    psi = [[sp.Function(f"psi{i}_{k}")(xi) for k in range(3)] for i in range(n)]
    shapes = [L * psi[i][0] for i in range(n)]

    def dshape(N, k):
        i = shapes.index(N)
        if k > 2:
            raise ValueError("assumed modes: derivatives above the second in an energy")
        return psi[i][k] / L ** (k - 1)

    Md, Kd, Kd2, Fd = _field_matrices(system, beam, shapes, dshape, n)
    nodes, weights = gauss_legendre(quadrature)
    table = {psi[i][k]: cantilever_mode(roots[i], nodes, k) for i in range(n) for k in range(3)}
    funcs = set(table)

    def integrate(expr):
        """L ∫₀¹ expr dξ, with x = Lξ; parameters kept symbolic."""
        expr = sp.expand(expr.subs(x, L * xi))
        if expr == 0:
            return sp.Integer(0)
        total = sp.Integer(0)
        for term in sp.Add.make_args(expr):
            coeff, shape = term.as_independent(xi, *funcs, as_Add=False)
            values = np.ones_like(nodes)
            for factor, power in shape.as_powers_dict().items():
                if factor == xi:
                    values = values * nodes ** int(power)
                elif factor in table:
                    values = values * table[factor] ** int(power)
                elif factor != 1:
                    raise ValueError(f"cannot integrate {factor}")
            total += coeff * sp.Float(float(weights @ values), 17)
        return L * total

    nc = len(system.coords)
    S = sp.zeros(len(points.quantities), nc + n)
    for i, pq in enumerate(points.quantities):
        if pq in system.coords:
            S[i, system.coords.index(pq)] = 1
            continue
        k = len(pq.func.__name__.partition("_")[2])
        at = float(sp.nsimplify(pq.args[0] / L))     # ξ of the point (0, 1, or a sensor)
        for j in range(n):
            val = float(cantilever_mode(roots[j], np.array([at]), k)[0])
            S[i, nc + j] = sp.Float(val, 17) * L ** (1 - k)
    beam_M = Md.applyfunc(integrate)
    M = beam_M + S.T * points.mass * S
    K = Kd.applyfunc(integrate) + S.T * points.stiffness * S
    if Kd2 is not None:
        K = K + Kd2.applyfunc(integrate)
    F = None
    if system.has_load:
        F = S.T * points.loads + (Fd.applyfunc(integrate) if Fd is not None
                                  else sp.zeros(nc + n, 1))
    return RitzModel(M, K, S.T * points.inputs.T, points.outputs * S, beam_M, roots, F)


# -- finite elements ----------------------------------------------------------------------------
def finite_elements(system: System, loads: dict = None) -> dict:
    """Element matrices of every field: {field: (Me, Ke)} on (coordinates, node a, node b),
    exact in ζ — Hermite cubics for a beam (w, w' per node), linear for a shaft (φ).

    ``loads``: a dict that receives {field: Fe}, the consistent element load vector
    Fe = −∂V₁ₑ/∂(q, a) = ∫ₑ q Nᵀ dx of a dead load (for a uniform q on a Hermite element,
    q h (½, h/12, ½, −h/12): Przemieniecki, *Theory of Matrix Structural Analysis*, § 11)."""
    out = {}
    for fld in system.fields:
        shapes = HERMITE if fld.order == 4 else LINEAR
        n_amp = len(shapes)

        def dshape(N, k):
            return sp.diff(N, zeta, k) / h ** k

        Md, Kd, Kd2, Fd = _field_matrices(system, fld, shapes, dshape, n_amp)

        def integrate(expr):
            return sp.factor_terms(sp.expand(h * _integrate_01(expr.subs(x, x_e + h * zeta))))

        Ke = Kd.applyfunc(integrate)
        if Kd2 is not None:
            Ke = Ke + Kd2.applyfunc(integrate)
        out[fld.name] = (Md.applyfunc(integrate), Ke)
        if loads is not None and Fd is not None:
            loads[fld.name] = Fd.applyfunc(integrate)
    return out


def _integrate_01(expr):
    """∫₀¹ expr dζ for expr polynomial in ζ: term by term, c ζᵏ → c/(k + 1)."""
    total = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, k = term.as_coeff_exponent(zeta)
        if coeff.has(zeta):
            raise ValueError(f"not polynomial in the element coordinate: {term}")
        total += coeff / (k + 1)
    return total


def fem_layout(system: System, parameters: list) -> dict:
    """The assembly rule as data: coordinates, per field its node DOFs, the parameter index of
    its length and what each end is (clamped, a rigid coordinate, or free); the point
    quantities as (coordinate index) or (field, end, k)."""
    coords = [c.func.__name__ for c in system.coords]
    fields = []
    for fld in system.fields:
        ends = {}
        for which in ("root", "tip"):
            ident = [system.coords.index(q) for q, (g, w) in system.identified.items()
                     if g is fld and w == which]
            if ident:
                ends[which] = {"kind": "coordinate", "index": ident[0]}
            elif which == "root" and fld.clamped_root:
                ends[which] = {"kind": "clamped"}
            elif which == "tip" and fld.pinned_tip:
                ends[which] = {"kind": "pinned"}       # f = 0, f_x free
            else:
                ends[which] = {"kind": "free"}
        fields.append({"name": fld.name, "node_dofs": fld.end_quantities,
                       "length": parameters.index(str(fld.length)), **ends})
    pqs = []
    for pq in system.point_quantities():
        if pq in system.coords:
            pqs.append({"coordinate": system.coords.index(pq)})
        else:
            name, _, xs = pq.func.__name__.partition("_")
            fld = system.field_named(name)
            at = sp.nsimplify(pq.args[0] / fld.length)
            if at in (0, 1):
                pqs.append({"field": name, "end": "root" if at == 0 else "tip", "k": len(xs)})
            else:
                pqs.append({"field": name, "xi": float(at), "k": len(xs)})
            if len(xs) >= fld.end_quantities:
                raise ValueError(f"{pq} is not a nodal quantity of {name}")
    return {"coordinates": coords, "fields": fields, "point_quantities": pqs}
