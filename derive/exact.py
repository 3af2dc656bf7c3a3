"""Exact solution by separation of variables: boundary matrix M(λ), D(λ), transfer functions.

With harmonic motion w = W(x) eˢᵗ, θ = Θ eˢᵗ, u = U eˢᵗ and the inertial variable
Y(x) = W(x) + (R + x)Θ, the field equation EI W'''' + ρA((R+x)s²Θ + s²W) = 0 becomes
EI Y'''' + ρA s² Y = 0 (the frame motion has no fourth derivative). With s = iω and
λ⁴ = ω² ρA L⁴ / EI,  Y'''' = (λ/L)⁴ Y, whose solutions are written in the overflow-free basis

    Y(ξ) = c₁ sin λξ + c₂ cos λξ + c₃ e^{−λξ} + c₄ e^{λ(ξ−1)},      ξ = x / L,

(every function bounded by 1 on 0 ≤ ξ ≤ 1, so nothing overflows for large λ). The boundary
conditions and the reduced hub equation produced by :mod:`.variational` are then linear in
z = (c₁..c₄, Θ):  M(λ) z = b U.  D(λ) = det M(λ) has the natural frequencies as roots
(the matrix is kept as a matrix; its determinant is taken numerically), and by Cramer's rule

    Θ/U = N_θ(λ)/D(λ),  N_θ = −det[[M, b], [e_Θ, 0]],   y(L)/U = −det[[M, b], [c_L, 0]] / D(λ).

Each row is divided by (1 + λ)^p (p its degree in λ), a positive factor that changes no root.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .components import System, t, x
from .variational import EquationsOfMotion, reduce_coordinate_equations

lam = sp.Symbol("lam", positive=True)
xi = sp.Symbol("xi", real=True)
s = sp.Symbol("s")


def scaled_basis(order_x: int = 0, kind: str = "real"):
    """The four basis functions of Y'''' = (λ/L)⁴Y in ξ, and their ξ-derivatives.

    ``real``: sin λξ, cos λξ, e^{−λξ}, e^{λ(ξ−1)} — bounded by 1 for real λ ≥ 0.
    ``complex``: e^{iλξ}, e^{−iλ(ξ−1)}, e^{−λξ}, e^{λ(ξ−1)} — bounded by 1 for λ in the first
    quadrant (used for complex zeros, where sin λξ and cos λξ grow like e^{Im λ}).
    """
    if kind == "real":
        funcs = [sp.sin(lam * xi), sp.cos(lam * xi), sp.exp(-lam * xi), sp.exp(lam * (xi - 1))]
    elif kind == "complex":
        funcs = [sp.exp(sp.I * lam * xi), sp.exp(-sp.I * lam * (xi - 1)), sp.exp(-lam * xi),
                 sp.exp(lam * (xi - 1))]
    else:
        raise ValueError(kind)
    return [sp.diff(f, xi, order_x) for f in funcs]


@dataclass
class ExactModel:
    """M(λ) z = b U, plus output rows, the mode basis and the modal kinetic energy."""
    matrix: sp.Matrix            # n×n, entries in λ and parameters
    rhs: sp.Matrix               # n×1, coefficient of U
    outputs: dict                # name -> 1×n row  (output = row · z)
    unknowns: list               # names of z
    basis: sp.Matrix             # 4×4: rows Y, Y', Y'', Y''' (d/dx), columns c₁..c₄, at ξ
    frame: sp.Expr               # (R + Lξ): W = Y − frame·Θ
    kinetic_density: sp.Expr     # 2T per unit ξ for a mode (velocities → mode amplitudes)
    kinetic_lumped: sp.Expr      # 2T of hub and point bodies for a mode
    omega_squared: sp.Expr       # ω² as a function of λ
    rigid_modal_mass: sp.Expr    # 2T for the rigid rotation θ̇ = 1, ẇ = 0
    row_degrees: list


def _harmonic(expr, system: System, W, Theta, U):
    """Replace time functions by their harmonic amplitudes (∂ₜ → s)."""
    theta, u, w = system.theta, system.inputs[0], system.field
    reps = {}
    for d in expr.atoms(sp.Derivative):
        kt = sum(n for v, n in d.variable_count if v == t)
        kx = sum(n for v, n in d.variable_count if v == x)
        base = d.expr
        if base == theta:
            reps[d] = s ** kt * Theta
        elif base == w:
            reps[d] = s ** kt * sp.diff(W, x, kx)
        elif isinstance(base, sp.Function) and base.func.__name__.startswith("w"):
            reps[d] = s ** kt * _end_value(base, W)
    out = expr.xreplace(reps)
    reps = {theta: Theta, u: U, w: W}
    for f in out.atoms(sp.Function):
        if f.func.__name__.startswith("w") and len(f.args) == 2 and f.args[1] == t:
            reps[f] = _end_value(f, W)
    return out.xreplace(reps)


def _end_value(f, W):
    name = f.func.__name__
    k = 0 if name == "w" else len(name) - 2
    return sp.diff(W, x, k).subs(x, f.args[0])


def derive_exact(eom: EquationsOfMotion, outputs: dict, basis: str = "real") -> ExactModel:
    system = eom.system
    L, rhoA, EI = system.length, system.mass_per_length, system.bending_stiffness
    Theta, U = sp.symbols("Theta U")
    c = sp.symbols("c1:5")
    frame = system.frame_offset + x
    Y = sum(ci * fi for ci, fi in zip(c, [f.subs(xi, x / L) for f in scaled_basis(0, basis)]))
    W = Y - frame * Theta

    # s² from the field equation: EI Y'''' + ρA s² Y = 0 with Y'''' = (λ/L)⁴ Y.
    s2 = sp.solve(sp.Eq(EI * (lam / L) ** 4 + rhoA * s ** 2, 0), s ** 2)
    s2 = -lam ** 4 * EI / (rhoA * L ** 4) if not s2 else s2[0]
    field = sp.simplify(_harmonic(eom.field_equation, system, W, Theta, U).subs(s ** 2, s2))
    if field != 0:
        raise ValueError(f"basis does not solve the field equation: {field}")

    rows = []
    for bc in eom.boundary_conditions:
        rows.append(_harmonic(bc.expr, system, W, Theta, U))
    reduced = reduce_coordinate_equations(eom, use_natural=False)
    for q, eq in reduced.items():
        if eq.has(sp.Integral):
            raise ValueError(f"coordinate equation for {q} still holds an integral")
        rows.append(_harmonic(eq, system, W, Theta, U))
    unknowns = list(c) + [Theta]
    M_rows, b_rows, degrees = [], [], []
    for r in rows:
        r = sp.expand(r.subs(s ** 2, s2))
        if r.has(s):
            raise ValueError("odd powers of s in a boundary row (damping is not supported here)")
        coeffs = [r.coeff(z) for z in unknowns]
        rest = sp.expand(r - sum(cf * z for cf, z in zip(coeffs, unknowns)))
        b = -rest.coeff(U)
        if sp.expand(rest + b * U) != 0:
            raise ValueError(f"boundary row is not linear in the unknowns: {r}")
        deg = max(_lambda_degree(e) for e in coeffs + [b])
        scale = (1 + lam) ** deg
        # No simplify(): it would fold e^{-λ} factors into e^{+λ} (overflow for large λ).
        M_rows.append([sp.expand(cf) / scale for cf in coeffs])
        b_rows.append(sp.expand(b) / scale)
        degrees.append(deg)
    matrix, rhs = sp.Matrix(M_rows), sp.Matrix(b_rows)

    out_rows = {}
    for name, spec in outputs.items():
        if spec["kind"] == "hub_angle":
            expr = Theta
        elif spec["kind"] == "tip_position":
            expr = Y.subs(x, L)        # y(L) = (R + L)Θ + W(L)
        else:
            raise ValueError(spec["kind"])
        expr = sp.expand(expr)
        out_rows[name] = sp.Matrix([[expr.coeff(z) for z in unknowns]])

    basis_rows = sp.Matrix([[sp.diff(f, xi, k) / L ** k for f in scaled_basis(0, basis)]
                            for k in range(4)])

    # Modal kinetic energy: velocities replaced by the mode's amplitudes.
    w, theta = system.field, system.theta
    vel = {sp.diff(w, x, t): sp.diff(W, x), sp.diff(w, t): W, sp.diff(theta, t): Theta}
    dens = (2 * system.density_T).xreplace(vel)
    kinetic_density = sp.expand(L * dens.subs(x, L * xi))
    lumped = (2 * (system.point_T.xreplace(vel).subs(x, L) + system.discrete_T.xreplace(
        {sp.diff(theta, t): Theta})))
    rigid = {sp.diff(w, x, t): 0, sp.diff(w, t): 0, sp.diff(theta, t): 1}
    rigid_mass = sp.integrate(2 * system.density_T.xreplace(rigid), (x, 0, L)) \
        + 2 * (system.point_T.xreplace(rigid).subs(x, L) + system.discrete_T.xreplace(
            {sp.diff(theta, t): 1}))
    return ExactModel(matrix, rhs, out_rows, [str(z) for z in unknowns], basis_rows,
                      (system.frame_offset + L * xi), kinetic_density, sp.expand(lumped),
                      -s2, sp.expand(rigid_mass), degrees)


def _lambda_degree(expr) -> int:
    """Degree in λ of the polynomial factors (basis functions counted as degree 0)."""
    expr = sp.expand(expr)
    if expr == 0:
        return 0
    reps = {f: sp.Dummy() for f in expr.atoms(sp.sin, sp.cos, sp.exp)}
    poly = expr.xreplace(reps)
    return int(sp.Poly(poly, lam).degree())

