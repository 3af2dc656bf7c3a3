"""Hamilton's principle for one 1-D field w(x, t) on 0 ≤ x ≤ L plus rigid coordinates.

    δ ∫ (T − V) dt + ∫ δW dt = 0,   T − V = ∫₀ᴸ ℓ(x, w, w_t, w_x, w_xt, w_xx, q, q̇) dx
                                           + ℓ_L(w, w_t, w_x, w_xt at x = L, q, q̇) + ℓ_q(q, q̇)

Integrating by parts in t (end variations vanish) and in x gives (Meirovitch, *Analytical
Methods in Vibrations*, ch. 5):

- field equation   ∂ℓ/∂w − D_t ∂ℓ/∂w_t − D_x(∂ℓ/∂w_x − D_t ∂ℓ/∂w_xt) + D_x² ∂ℓ/∂w_xx = 0
- at each end, the coefficients of δw and δw_x,
    P_w  = ∂ℓ/∂w_x − D_t ∂ℓ/∂w_xt − D_x ∂ℓ/∂w_xx,   P_wx = ∂ℓ/∂w_xx,
  (with sign + at x = L, − at x = 0, plus the point Lagrangian's own terms): where the end is
  clamped the variation vanishes (geometric condition), elsewhere the coefficient vanishes
  (natural condition);
- for each rigid coordinate q:  ∫₀ᴸ (∂ℓ/∂q − D_t ∂ℓ/∂q̇) dx + (point and discrete terms) + Q_q = 0.

Boundary quantities are written as functions of (end, t): ``w_xx(0, t)``, ``w_xxx(L, t)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .components import System, t, x

MAX_ORDER = 4  # x-derivatives of w kept in boundary expressions


def boundary_function(k: int):
    """The sympy function standing for ∂ᵏw/∂xᵏ evaluated at an end: w, w_x, w_xx, ..."""
    return sp.Function("w" if k == 0 else "w_" + "x" * k, real=True)


def at_end(expr: sp.Expr, field: sp.Expr, end) -> sp.Expr:
    """Evaluate an x-jet expression at x = ``end``: ∂ᵏ∂ₜᵐ w → ∂ₜᵐ w_{x…}(end, t), x → end."""
    reps = {}
    for d in expr.atoms(sp.Derivative):
        if d.expr != field:
            continue
        kx = sum(n for v, n in d.variable_count if v == x)
        kt = sum(n for v, n in d.variable_count if v == t)
        base = boundary_function(kx)(end, t)
        reps[d] = sp.diff(base, t, kt) if kt else base
    out = expr.xreplace(reps)
    out = out.xreplace({field: boundary_function(0)(end, t)})
    return out.subs(x, end)


class _Jet:
    """Replace the derivatives of w (and q, q̇) by plain symbols to take partial derivatives."""

    def __init__(self, field, coords):
        w = field
        self.items = {
            "w": w, "w_t": sp.diff(w, t), "w_x": sp.diff(w, x), "w_xt": sp.diff(w, x, t),
            "w_xx": sp.diff(w, x, 2),
        }
        for i, q in enumerate(coords):
            self.items[f"q{i}"] = q
            self.items[f"qd{i}"] = sp.diff(q, t)
        self.syms = {k: sp.Dummy(k) for k in self.items}
        # xreplace works top-down, so ∂²w/∂x∂t is matched whole before w inside it.
        self.forward = {self.items[k]: self.syms[k] for k in self.items}
        self.back = {self.syms[k]: self.items[k] for k in self.items}

    def partial(self, expr, key):
        return sp.diff(sp.sympify(expr).xreplace(self.forward), self.syms[key]).xreplace(self.back)


@dataclass
class BoundaryCondition:
    end: object          # 0 or the length symbol
    kind: str            # "geometric" or "natural"
    variation: str       # "w" or "w_x": the variation this condition answers
    expr: sp.Expr        # expr = 0

    def __repr__(self):
        return f"BC(x={self.end}, {self.kind}, δ{self.variation}: {self.expr} = 0)"


@dataclass
class EquationsOfMotion:
    field_equation: sp.Expr              # = 0, in the x-jet of w
    coordinate_equations: dict           # q -> expr = 0 (may contain Integral over x)
    boundary_conditions: list            # [BoundaryCondition]
    system: System

    def natural(self, end):
        return [bc for bc in self.boundary_conditions if bc.end == end and bc.kind == "natural"]


def hamilton(system: System) -> EquationsOfMotion:
    """Apply Hamilton's principle to an assembled :class:`System`."""
    w, L = system.field, system.length
    jet = _Jet(w, system.coords)
    ell = system.density_T - system.density_V
    D = sp.diff  # total derivatives: w, θ are functions of (x, t)

    dl_w, dl_wt, dl_wx = (jet.partial(ell, k) for k in ("w", "w_t", "w_x"))
    dl_wxt, dl_wxx = jet.partial(ell, "w_xt"), jet.partial(ell, "w_xx")
    field_eq = sp.expand(dl_w - D(dl_wt, t) - D(dl_wx - D(dl_wxt, t), x) + D(dl_wxx, x, 2))
    P_w = dl_wx - D(dl_wxt, t) - D(dl_wxx, x)
    P_wx = dl_wxx

    point = system.point_T
    pw = jet.partial(point, "w") - D(jet.partial(point, "w_t"), t)
    pwx = jet.partial(point, "w_x") - D(jet.partial(point, "w_xt"), t)

    bcs = []
    # Root x = 0: the beam is clamped to the hub when the hub is present.
    if system.clamped_at_root:
        bcs.append(BoundaryCondition(0, "geometric", "w", boundary_function(0)(0, t)))
        bcs.append(BoundaryCondition(0, "geometric", "w_x", boundary_function(1)(0, t)))
    else:
        bcs.append(BoundaryCondition(0, "natural", "w", at_end(-P_w, w, 0)))
        bcs.append(BoundaryCondition(0, "natural", "w_x", at_end(-P_wx, w, 0)))
    # Tip x = L: free, loaded by whatever point body sits there.
    bcs.append(BoundaryCondition(L, "natural", "w_x", sp.expand(at_end(P_wx + pwx, w, L))))
    bcs.append(BoundaryCondition(L, "natural", "w", sp.expand(at_end(P_w + pw, w, L))))

    coord_eqs = {}
    for i, q in enumerate(system.coords):
        key_q, key_qd = f"q{i}", f"qd{i}"
        integrand = jet.partial(ell, key_q) - D(jet.partial(ell, key_qd), t)
        point_part = jet.partial(point, key_q) - D(jet.partial(point, key_qd), t)
        disc = system.discrete_T - system.discrete_V
        disc_part = jet.partial(disc, key_q) - D(jet.partial(disc, key_qd), t)
        coord_eqs[q] = (sp.Integral(sp.expand(integrand), (x, 0, L))
                        + sp.expand(at_end(point_part, w, L)) + disc_part
                        + system.forces.get(q, 0))
    return EquationsOfMotion(field_eq, coord_eqs, bcs, system)


def _integrate_by_parts(expr: sp.Expr, field, L) -> sp.Expr:
    """∫₀ᴸ expr dx for expr linear in x-derivatives of w with polynomial coefficients.

    ∫ c(x) w⁽ᵏ⁾ dx = Σ_{j<k} (−1)ʲ [c⁽ʲ⁾ w⁽ᵏ⁻¹⁻ʲ⁾]₀ᴸ + (−1)ᵏ ∫ c⁽ᵏ⁾ w dx.
    """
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
        for j in range(kx):
            lower = sp.diff(w_t(field, kt), x, kx - 1 - j) if kx - 1 - j else w_t(field, kt)
            piece = (-1) ** j * sp.diff(c, x, j) * lower
            result += at_end(piece, field, L) - at_end(piece, field, 0)
        leftover = (-1) ** kx * sp.diff(c, x, kx)
        if leftover != 0:
            rest += leftover * w_t(field, kt)
    if rest != 0:
        result += sp.Integral(rest, (x, 0, L))
    return result


def w_t(field, kt):
    return sp.diff(field, t, kt) if kt else field


def reduce_coordinate_equations(eom: EquationsOfMotion, use_natural=True) -> dict:
    """Eliminate the beam integrals from the rigid-coordinate equations.

    The field equation is solved for the beam's inertia (∂²w/∂t²) and substituted into the
    integrand, which is then integrated by parts; with ``use_natural`` the natural boundary
    conditions at the tip are used to remove the boundary moments and shears they fix. For the
    hub–beam this turns  u − Jθ̈ − ∫ρA(R+x)ÿ dx = 0  into  Jθ̈ = u + EI w''(0) − R EI w'''(0).
    """
    system = eom.system
    w, L = system.field, system.length
    wtt = sp.diff(w, t, 2)
    sol = sp.solve(eom.field_equation, wtt, dict=True)
    if len(sol) != 1:
        raise ValueError("field equation is not linear in the beam acceleration")
    wtt_expr = sol[0][wtt]
    out = {}
    for q, eq in eom.coordinate_equations.items():
        new = sp.Integer(0)
        for term in sp.Add.make_args(eq):
            if isinstance(term, sp.Integral):
                integrand = sp.expand(term.function.subs(wtt, wtt_expr))
                new += _integrate_by_parts(integrand, w, L)
            else:
                new += term
        if use_natural:
            new = apply_natural_conditions(new, eom, L)
        out[q] = sp.expand(new)
    return out


def apply_natural_conditions(expr, eom, end):
    """Use each natural condition at ``end`` to eliminate its highest x-derivative of w."""
    for bc in eom.natural(end):
        funcs = [f for f in bc.expr.atoms(sp.Function)
                 if f.func.__name__.startswith("w") and f.args == (end, t)]
        if not funcs:
            continue
        top = max(funcs, key=lambda f: len(f.func.__name__))
        sol = sp.solve(bc.expr, top, dict=True)
        if len(sol) == 1:
            expr = expr.subs(top, sol[0][top])
    return expr
