"""Hamilton's principle for 1-D fields fᵢ(x, t) on 0 ≤ x ≤ Lᵢ coupled to rigid coordinates.

    δ ∫ (T − V) dt + ∫ δW dt = 0,
    T − V = Σᵢ [∫₀^Lᵢ ℓᵢ(x, f, f_t, f_x, f_xt, f_xx, q, q̇) dx + ℓᵢ,root + ℓᵢ,tip] + ℓ_q(q, q̇).

Integrating by parts in t (end variations vanish) and in x gives (Meirovitch, *Analytical
Methods in Vibrations*, ch. 5), for each field:

- field equation   ∂ℓ/∂f − D_t ∂ℓ/∂f_t − D_x(∂ℓ/∂f_x − D_t ∂ℓ/∂f_xt) + D_x² ∂ℓ/∂f_xx = 0
- at each end, the coefficients of δf and δf_x,
    P_f  = ∂ℓ/∂f_x − D_t ∂ℓ/∂f_xt − D_x ∂ℓ/∂f_xx,   P_fx = ∂ℓ/∂f_xx,
  with sign + at x = L, − at x = 0, plus the end body's own terms. A clamped end makes the
  variation vanish (geometric condition); otherwise the coefficient vanishes (natural
  condition);
- a rigid coordinate q gives  E_q = Σᵢ∫(∂ℓᵢ/∂q − D_t ∂ℓᵢ/∂q̇) dx + (end-body and discrete
  terms) + Q_q. A free coordinate has its own equation E_q = 0; a coordinate attached to a field
  end (q ≡ f(end, t), so δq = δf(end)) adds E_q to that end's natural condition — this is how
  the hub equation becomes the shaft's boundary condition at the hub;
- a *prescribed* coordinate (its motion a given function of time, input u = q̈) is no unknown:
  its equation E_q = 0 is replaced by the constraint q̈ − u = 0 (kept in the coordinate
  equations so that every method reads q from its states), and E_q itself — the generalized
  force the prescribed motion needs — is kept as ``reactions[q]``.

Boundary quantities are written as functions of (end, t): ``w_xx(0, t)``, ``phi_x(L_s, t)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .components import Field, System, boundary_function, t, x


def boundary_order(f) -> tuple[str, int]:
    """(field name, k) of a boundary function such as ``w_xxx`` -> ("w", 3)."""
    name = f.func.__name__
    base, _, xs = name.partition("_")
    return base, len(xs)


def at_end(expr: sp.Expr, field: sp.Expr, end) -> sp.Expr:
    """Evaluate an x-jet expression at x = ``end``: ∂ᵏ∂ₜᵐ f → ∂ₜᵐ f_{x…}(end, t), x → end."""
    name = field.func.__name__
    reps = {}
    for d in sp.sympify(expr).atoms(sp.Derivative):
        if d.expr != field:
            continue
        kx = sum(n for v, n in d.variable_count if v == x)
        kt = sum(n for v, n in d.variable_count if v == t)
        base = boundary_function(kx, name)(end, t)
        reps[d] = sp.diff(base, t, kt) if kt else base
    out = sp.sympify(expr).xreplace(reps)
    out = out.xreplace({field: boundary_function(0, name)(end, t)})
    return out.subs(x, end)


class _Jet:
    """Replace the derivatives of a field (and of q, q̇) by plain symbols for partials."""

    def __init__(self, field, coords):
        f = field
        self.items = {"f": f, "f_t": sp.diff(f, t), "f_x": sp.diff(f, x),
                      "f_xt": sp.diff(f, x, t), "f_xx": sp.diff(f, x, 2)}
        for i, q in enumerate(coords):
            self.items[f"q{i}"] = q
            self.items[f"qd{i}"] = sp.diff(q, t)
        self.syms = {k: sp.Dummy(k) for k in self.items}
        # xreplace works top-down, so ∂²f/∂x∂t is matched whole before f inside it.
        self.forward = {self.items[k]: self.syms[k] for k in self.items}
        self.back = {self.syms[k]: self.items[k] for k in self.items}

    def partial(self, expr, key):
        return sp.diff(sp.sympify(expr).xreplace(self.forward), self.syms[key]).xreplace(self.back)


@dataclass
class BoundaryCondition:
    """One boundary condition from Hamilton's principle: field, end, geometric or natural, the
    variation it answers, expr = 0."""
    field: str           # name of the field
    end: object          # 0 or the field's length symbol
    kind: str            # "geometric" or "natural"
    variation: str       # "w", "w_x", "phi", ...: the variation this condition answers
    expr: sp.Expr        # expr = 0 (may contain integrals until reduced)

    def __repr__(self):
        return f"BC({self.field}: x={self.end}, {self.kind}, δ{self.variation}: {self.expr} = 0)"


@dataclass
class EquationsOfMotion:
    """What Hamilton's principle gave: field equations, rigid-coordinate equations (with and
    without field integrals), boundary conditions, reactions of prescribed coordinates."""
    field_equations: dict            # field name -> expr = 0, in the x-jet of the field
    coordinate_equations: dict       # free q -> expr = 0 (integrals eliminated)
    raw_coordinate_equations: dict   # every q -> E_q with the field integrals
    boundary_conditions: list        # [BoundaryCondition] (integrals eliminated)
    system: System
    reactions: dict = None           # prescribed q -> E_q (integrals eliminated)

    def natural(self, end, field=None):
        """The natural boundary conditions at one end of a field."""
        field = field or self.system.beam.name
        return [bc for bc in self.boundary_conditions
                if bc.end == end and bc.kind == "natural" and bc.field == field]


def _coordinate_equation(system: System, i: int, q) -> sp.Expr:
    E = sp.Integer(0)
    for fld in system.fields:
        jet = _Jet(fld.func, system.coords)
        ell = fld.density_T - fld.density_V - fld.density_V2
        integrand = jet.partial(ell, f"q{i}") - sp.diff(jet.partial(ell, f"qd{i}"), t)
        integrand = sp.expand(integrand)
        if integrand != 0:
            E += sp.Integral(integrand, (x, 0, fld.length))
        for which in ("root", "tip"):
            point = fld.point_T[which] - fld.point_V[which]
            part = jet.partial(point, f"q{i}") - sp.diff(jet.partial(point, f"qd{i}"), t)
            E += sp.expand(at_end(part, fld.func, fld.end(which)))
    jetq = _Jet(sp.Function("_none")(x, t), system.coords)
    disc = system.discrete_T - system.discrete_V
    E += jetq.partial(disc, f"q{i}") - sp.diff(jetq.partial(disc, f"qd{i}"), t)
    return E + system.forces().get(q, 0)


def hamilton(system: System) -> EquationsOfMotion:
    """Apply Hamilton's principle to an assembled :class:`System`."""
    field_eqs, bcs = {}, []
    raw = {q: _coordinate_equation(system, i, q) for i, q in enumerate(system.coords)}
    forces = system.forces()
    for fld in system.fields:
        f = fld.func
        jet = _Jet(f, system.coords)
        ell = fld.density_T - fld.density_V - fld.density_V2
        D = sp.diff
        dl_f, dl_ft, dl_fx = (jet.partial(ell, k) for k in ("f", "f_t", "f_x"))
        dl_fxt, dl_fxx = jet.partial(ell, "f_xt"), jet.partial(ell, "f_xx")
        field_eqs[fld.name] = sp.expand(dl_f - D(dl_ft, t) - D(dl_fx - D(dl_fxt, t), x)
                                        + D(dl_fxx, x, 2))
        P_f = dl_fx - D(dl_fxt, t) - D(dl_fxx, x)
        P_fx = dl_fxx
        name = fld.name
        for which, sign in (("root", -1), ("tip", +1)):
            end = fld.end(which)
            point = fld.point_T[which] - fld.point_V[which]
            pf = jet.partial(point, "f") - D(jet.partial(point, "f_t"), t)
            pfx = jet.partial(point, "f_x") - D(jet.partial(point, "f_xt"), t)
            if which == "root" and fld.clamped_root:
                bcs.append(BoundaryCondition(name, end, "geometric", name,
                                             boundary_function(0, name)(end, t)))
                bcs.append(BoundaryCondition(name, end, "geometric", name + "_x",
                                             boundary_function(1, name)(end, t)))
                continue
            if which == "tip" and fld.pinned_tip:     # hinge: δf(L) = 0, moment natural
                bcs.append(BoundaryCondition(name, end, "geometric", name,
                                             boundary_function(0, name)(end, t)))
            if fld.order == 4:
                bcs.append(BoundaryCondition(
                    name, end, "natural", name + "_x",
                    sp.expand(at_end(sign * P_fx + pfx, f, end) + forces.get(fld.at(which, 1), 0))))
            if which == "tip" and fld.pinned_tip:
                continue
            expr = sp.expand(at_end(sign * P_f + pf, f, end) + forces.get(fld.at(which, 0), 0))
            for q, (g, gend) in system.identified.items():
                if g is fld and gend == which:
                    expr = expr + raw[q]
            bcs.append(BoundaryCondition(name, end, "natural", name, expr))
    eom = EquationsOfMotion(field_eqs, {}, raw, bcs, system)
    # eliminate the field integrals (hub reactions) everywhere
    for bc in eom.boundary_conditions:
        bc.expr = _eliminate_integrals(bc.expr, eom)
    eom.coordinate_equations = {q: _eliminate_integrals(raw[q], eom)
                                for q in system.free_coords()}
    eom.reactions = {}
    for q, name in system.prescribed.items():
        eom.reactions[q] = eom.coordinate_equations[q]
        eom.coordinate_equations[q] = sp.diff(q, t, 2) - system.inputs[name].symbol
    return eom


def _integrate_by_parts(expr: sp.Expr, fld: Field) -> sp.Expr:
    """∫₀ᴸ expr dx for expr linear in x-derivatives of the field with polynomial coefficients.

    ∫ c(x) f⁽ᵏ⁾ dx = Σ_{j<k} (−1)ʲ [c⁽ʲ⁾ f⁽ᵏ⁻¹⁻ʲ⁾]₀ᴸ + (−1)ᵏ ∫ c⁽ᵏ⁾ f dx.
    """
    field, L = fld.func, fld.length
    expr = sp.expand(expr)
    result = sp.Integer(0)
    rest = sp.Integer(0)
    for term in sp.Add.make_args(expr):
        derivs = [d for d in term.atoms(sp.Derivative) if d.expr == field]
        if not derivs:
            if term.has(field):
                rest += term
            else:
                result += sp.integrate(term, (x, 0, L))
            continue
        if len(derivs) != 1:
            raise ValueError(f"term not linear in the field: {term}")
        d = derivs[0]
        kx = sum(n for v, n in d.variable_count if v == x)
        kt = sum(n for v, n in d.variable_count if v == t)
        c = sp.simplify(term / d)
        if c.has(field) or not c.is_polynomial(x):
            raise ValueError(f"cannot integrate by parts: {term}")
        base = sp.diff(field, t, kt) if kt else field
        for j in range(kx):
            lower = sp.diff(base, x, kx - 1 - j) if kx - 1 - j else base
            piece = (-1) ** j * sp.diff(c, x, j) * lower
            result += at_end(piece, field, L) - at_end(piece, field, 0)
        leftover = (-1) ** kx * sp.diff(c, x, kx)
        if leftover != 0:
            rest += leftover * base
    if rest != 0:
        result += sp.Integral(rest, (x, 0, L))
    return result


def _eliminate_integrals(expr, eom: EquationsOfMotion):
    """Replace each field integral by boundary terms, using that field's equation.

    The field equation is solved for the field's acceleration, substituted into the integrand,
    and the result integrated by parts: for the hub–beam,  ∫ −ρA(R+x)ÿ dx  becomes
    EI w''(0) − R EI w'''(0) − (R+L) EI w'''(L) + EI w''(L).
    """
    system = eom.system
    out = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        if not isinstance(term, sp.Integral):
            out += term
            continue
        L = term.limits[0][2]
        fld = next(f for f in system.fields if f.length == L)
        ftt = sp.diff(fld.func, t, 2)
        sol = sp.solve(eom.field_equations[fld.name], ftt, dict=True)
        if len(sol) != 1:
            raise ValueError(f"field equation of {fld.name} is not linear in its acceleration")
        integrand = sp.expand(term.function.subs(ftt, sol[0][ftt]))
        out += _integrate_by_parts(integrand, fld)
    return sp.expand(out)


def apply_natural_conditions(expr, eom, end, field=None):
    """Use each natural condition at ``end`` to eliminate its highest x-derivative there."""
    for bc in eom.natural(end, field):
        funcs = [f for f in bc.expr.atoms(sp.Function)
                 if boundary_order(f)[0] == bc.field and f.args == (end, t)]
        if not funcs:
            continue
        top = max(funcs, key=lambda f: boundary_order(f)[1])
        sol = sp.solve(bc.expr, top, dict=True)
        if len(sol) == 1:
            expr = expr.subs(top, sol[0][top])
    return expr


def reduce_coordinate_equations(eom: EquationsOfMotion, use_natural=True) -> dict:
    """The rigid-coordinate equations with the field integrals eliminated.

    With ``use_natural`` the tip's natural conditions remove the boundary moments and shears
    they fix: for the hub–beam  u − Jθ̈ − ∫ρA(R+x)ÿ dx = 0  becomes
    Jθ̈ = u + EI w''(0) − R EI w'''(0).
    """
    out = {}
    for q in eom.system.coords:
        expr = _eliminate_integrals(eom.raw_coordinate_equations[q], eom)
        if use_natural:
            for fld in eom.system.fields:
                expr = apply_natural_conditions(expr, eom, fld.length, fld.name)
        out[q] = sp.expand(expr)
    return out
