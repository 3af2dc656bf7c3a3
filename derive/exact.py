"""Exact solution by separation of variables: boundary matrix M(λ), D(λ), transfer functions.

Harmonic motion f = F(x) eˢᵗ, q = Q eˢᵗ, u = U eˢᵗ turns each field equation into an ODE with
constant coefficients once the beam is written in the inertial variable Y = W + (R + x)Θ
(EI W'''' + ρA((R+x)s²Θ + s²W) = 0  →  EI Y'''' + ρA s² Y = 0, the frame motion having no
fourth derivative). With s = iω and the beam eigenvalue λ⁴ = ω² ρA L⁴ / EI:

- bending field:  Y'''' = (λ/L)⁴ Y,
    Y = c₁ sin λξ + c₂ cos λξ + c₃ e^{−λξ} + c₄ e^{λ(ξ−1)},  ξ = x/L;
- torsion field:  G I_s Φ'' + ρ_s I_s ω² Φ = 0,  η = ωL_s √(ρ_s/G)  (= √β λ²),
    Φ = a₁ sin ηξ + a₂ cos ηξ,  ξ = x/L_s;

every basis function is bounded by 1 on 0 ≤ ξ ≤ 1, so nothing overflows for large λ or η
(a ``complex`` basis of exponentials does the same for complex λ in the first quadrant).
A rigid coordinate attached to a field end is that field's end value (Θ = Φ(L_s)); a free one
is an unknown amplitude. The boundary conditions and the reduced coordinate equations from
:mod:`.variational` are linear in the unknowns z:  M(λ) z = b U.  D(λ) = det M(λ) has the
natural frequencies as roots (the matrix is kept as a matrix; its determinant is taken
numerically), and by Cramer's rule  output/U = −det[[M, b], [c, 0]] / D(λ).

Each row is divided by (1 + λ)^p (p its degree in λ), a positive factor that changes no root.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .components import System, t, x
from .variational import EquationsOfMotion, boundary_order

# Internal symbols carry names no parameter can have (identifiers are ASCII), so a parameter
# called ``lam`` or ``xi`` can never be confused with them.
lam = sp.Symbol("λ", positive=True)
xi = sp.Symbol("ξ", real=True)
s = sp.Symbol("𝑠")


def scaled_basis(order: int = 4, kind: str = "real", arg=lam):
    """Basis of f⁽ᵒʳᵈᵉʳ⁾ = ±(arg/L)^order f in ξ, bounded by 1 on [0, 1].

    ``real``: sin, cos (and e^{−argξ}, e^{arg(ξ−1)} for order 4) — for real arg ≥ 0;
    ``complex``: e^{i·argξ}, e^{−i·arg(ξ−1)} (and the same real exponentials) — for arg in the
    first quadrant (order 4) or upper half plane (order 2), where sin and cos grow like e^{Im}.
    """
    if kind == "real":
        funcs = [sp.sin(arg * xi), sp.cos(arg * xi)]
    elif kind == "complex":
        funcs = [sp.exp(sp.I * arg * xi), sp.exp(-sp.I * arg * (xi - 1))]
    else:
        raise ValueError(kind)
    if order == 4:
        funcs += [sp.exp(-arg * xi), sp.exp(arg * (xi - 1))]
    return funcs


@dataclass
class FieldSolution:
    name: str
    order: int
    wavenumber: sp.Expr          # Λ(λ): λ for the beam, η(λ) for a shaft
    coefficients: list           # symbols
    basis: sp.Matrix             # rows F, F', ... (d/dx), columns: basis functions at ξ
    frame: sp.Expr               # R + Lξ for the beam (W = Y − frame·Θ), 0 otherwise
    slice: tuple                 # (start, stop) in z


@dataclass
class ExactModel:
    """M(λ) z = B U, output rows C, input-work rows G, mode bases, modal kinetic energy."""
    matrix: sp.Matrix            # n×n, entries in λ and parameters
    rhs: sp.Matrix               # n×m, coefficient of the input amplitudes U
    outputs: dict                # name -> 1×n row  (output = row · z)
    input_rows: dict             # name -> 1×n row  (the point quantity the input works on)
    unknowns: list               # names of z
    fields: dict                 # field name -> FieldSolution
    kinetic_density: sp.Expr     # 2T per unit ξ (all fields) for a mode, velocities → amplitudes
    kinetic_lumped: sp.Expr      # 2T of rigid and end bodies for a mode
    omega_squared: sp.Expr       # ω² as a function of λ
    rigid_modal_mass: sp.Expr    # 2T for the rigid rotation of everything at unit rate
    row_degrees: list


def _coefficient_pair(field_eq, func):
    """(a, b) of a·f⁽ⁿ⁾ + b·f_tt (+ frame terms) = 0 for the field's top x-derivative."""
    top = max((d for d in field_eq.atoms(sp.Derivative) if d.expr == func
               and all(v == x for v, _ in d.variable_count)),
              key=lambda d: d.derivative_count)
    a = field_eq.coeff(top)
    b = field_eq.coeff(sp.diff(func, t, 2))
    return top.derivative_count, a, b


def derive_exact(eom: EquationsOfMotion, basis: str = "real") -> ExactModel:
    system = eom.system
    if not system.fields:
        raise ValueError("no continuum left (rigid/lumped parts only): use lumped_model()")
    # λ is the beam's eigenvalue (or, without a flexible beam, the first field's wavenumber):
    #   a Y'''' + b s² Y = 0, Y'''' = (λ/L)⁴ Y  →  s² = −a λ⁴/(b L⁴);
    #   a F'' + b s² F = 0,  F'' = −(λ/L)² F    →  s² = a λ²/(b L²).
    beam = system.beam if system.has_beam else None
    ref = beam or system.fields[0]
    n_r, a_r, b_r = _coefficient_pair(eom.field_equations[ref.name], ref.func)
    if n_r == 4:
        s2 = sp.simplify(-a_r * lam ** 4 / (b_r * ref.length ** 4))
    else:
        s2 = sp.simplify(a_r * lam ** 2 / (b_r * ref.length ** 2))
    omega2 = -s2
    U = [sp.Symbol(f"U_{name}") for name in system.inputs]

    solutions, z_syms, unknowns = {}, [], []
    start = 0
    for fld in system.fields:
        n, a, b = _coefficient_pair(eom.field_equations[fld.name], fld.func)
        if n != fld.order:
            raise ValueError(f"field {fld.name}: unexpected order {n}")
        if fld is ref:
            wave = lam
        elif n == 2:       # a F'' + b s² F = 0,  s² = −ω²  →  F'' = −(Λ/L)² F, (Λ/L)² = −b ω²/a
            wave = sp.sqrt(sp.simplify(-b * omega2 / a)) * fld.length
        else:
            wave = sp.root(sp.simplify(-b * s2 / a), 4) * fld.length
        funcs = scaled_basis(n, basis, wave)
        coeffs = list(sp.symbols(f"{fld.name}_c1:{len(funcs) + 1}"))
        frame = (fld.frame[1] + fld.length * xi) if fld.frame else sp.Integer(0)
        rows = sp.Matrix([[sp.diff(f, xi, k) / fld.length ** k for f in funcs]
                          for k in range(n)])
        solutions[fld.name] = FieldSolution(fld.name, n, wave, coeffs, rows, frame,
                                            (start, start + len(coeffs)))
        start += len(coeffs)
        z_syms += coeffs
        unknowns += [str(c) for c in coeffs]

    def _field_x(fname, k):
        """∂ᵏF/∂xᵏ of the *physical* field in x (W = Y − (R + x)Θ for the beam)."""
        fld = system.field_named(fname)
        sol = solutions[fname]
        val = sum(c * sp.diff(f, xi, k) / fld.length ** k
                  for c, f in zip(sol.coefficients, scaled_basis(sol.order, basis, sol.wavenumber)))
        val = val.subs(xi, x / fld.length)
        if fld.frame is not None:
            q, offset = fld.frame
            val -= sp.diff(offset + x, x, k) * amplitude[q]
        return val

    def field_value(fname, k, at):
        return _field_x(fname, k).subs(x, at)

    amplitude = {}
    for q in system.coords:
        if q in system.identified:
            continue
        Q = sp.Symbol(f"{q.func.__name__.capitalize()}")
        amplitude[q] = Q
        z_syms.append(Q)
        unknowns.append(str(Q))
    for q, (fld, which) in system.identified.items():
        amplitude[q] = None  # filled below (needs the other amplitudes first)
    for q, (fld, which) in system.identified.items():
        amplitude[q] = field_value(fld.name, 0, fld.end(which))

    def harmonic(expr):
        """Time functions → harmonic amplitudes (∂ₜ → s), fields → their solutions."""
        reps = {}
        for d in expr.atoms(sp.Derivative):
            kt = sum(n for v, n in d.variable_count if v == t)
            kx = sum(n for v, n in d.variable_count if v == x)
            base = d.expr
            if base in amplitude:
                reps[d] = s ** kt * amplitude[base]
            elif isinstance(base, sp.Function) and len(base.args) == 2 and base.args[1] == t:
                fname, k = boundary_order(base)
                if base.args[0] == x:      # the field itself, in the x-jet
                    reps[d] = s ** kt * _field_x(fname, kx)
                else:
                    reps[d] = s ** kt * field_value(fname, k, base.args[0])
        out = expr.xreplace(reps)
        reps = {inp.symbol: Uj for inp, Uj in zip(system.inputs.values(), U)}
        reps.update({q: amplitude[q] for q in system.coords})
        for f in out.atoms(sp.Function):
            if len(f.args) == 2 and f.args[1] == t:
                fname, k = boundary_order(f)
                reps[f] = _field_x(fname, 0) if f.args[0] == x else field_value(fname, k, f.args[0])
        return out.xreplace(reps)

    for fname, feq in eom.field_equations.items():
        residual = sp.simplify(sp.expand(harmonic(feq).subs(s ** 2, s2)))
        if residual != 0:
            raise ValueError(f"basis does not solve the field equation of {fname}: {residual}")

    rows = [harmonic(bc.expr) for bc in eom.boundary_conditions]
    rows += [harmonic(eq) for eq in eom.coordinate_equations.values()]
    if len(rows) != len(z_syms):
        raise ValueError(f"{len(rows)} conditions for {len(z_syms)} unknowns")
    M_rows, b_rows, degrees = [], [], []
    for r in rows:
        r = sp.expand(r.subs(s ** 2, s2))
        if r.has(s):
            raise ValueError("odd powers of s in a boundary row (damping is not supported here)")
        coeffs = [r.coeff(z) for z in z_syms]
        rest = sp.expand(r - sum(cf * z for cf, z in zip(coeffs, z_syms)))
        b = [-rest.coeff(Uj) for Uj in U]
        if sp.expand(rest + sum(bj * Uj for bj, Uj in zip(b, U))) != 0:
            raise ValueError(f"boundary row is not linear in the unknowns: {r}")
        deg = max(_lambda_degree(e) for e in coeffs + b)
        scale = (1 + lam) ** deg
        # No simplify(): it would fold e^{-λ} factors into e^{+λ} (overflow for large λ).
        M_rows.append([sp.expand(cf) / scale for cf in coeffs])
        b_rows.append([sp.expand(bj) / scale for bj in b])
        degrees.append(deg)
    matrix, rhs = sp.Matrix(M_rows), sp.Matrix(b_rows)

    def row(expr):
        """Coefficients in z of a linear expression of point quantities (outputs, inputs)."""
        val = sp.expand(harmonic(sp.sympify(expr)))
        r = sp.Matrix([[val.coeff(z) for z in z_syms]])
        if sp.expand(val - (r * sp.Matrix(z_syms))[0]) != 0:
            raise ValueError(f"not linear in the point quantities: {expr}")
        return r

    out_rows = {name: row(out.expr) for name, out in system.outputs.items()}
    in_rows = {name: row(sum(c * pq for pq, c in inp.work.items()))
               for name, inp in system.inputs.items()}
    # A prescribed acceleration u = q̈ drives a mode z through the inertial coupling: its
    # generalized force on the mode is −M_qz = E_q(z)/s², E_q the reaction of the prescribed
    # coordinate (E_q = −s² M_qz for a mode, which has Q = 0 and solves the field equations).
    no_inputs = {inp.symbol: 0 for inp in system.inputs.values()}
    for q, name in system.prescribed.items():
        val = sp.expand(harmonic(eom.reactions[q].xreplace(no_inputs)).subs(s ** 2, s2) / s2)
        if val.has(s):
            raise ValueError("odd powers of s in a reaction (damping is not supported here)")
        r = sp.Matrix([[sp.expand(val.coeff(z)) for z in z_syms]])
        if sp.expand(val - (r * sp.Matrix(z_syms))[0]) != 0:
            raise ValueError(f"reaction of {q} is not linear in the unknowns")
        in_rows[name] = r

    # Modal kinetic energy: velocities replaced by the mode's amplitudes.
    dens_total, lumped = sp.Integer(0), sp.Integer(0)
    vel = {}
    for q in system.coords:
        vel[sp.diff(q, t)] = amplitude[q]
    for fld in system.fields:
        W = _field_x(fld.name, 0)
        v = dict(vel)
        v.update({sp.diff(fld.func, x, t): sp.diff(W, x), sp.diff(fld.func, t): W})
        dens_total += fld.length * (2 * fld.density_T).xreplace(v).subs(x, fld.length * xi)
        lumped += 2 * fld.point_T["tip"].xreplace(v).subs(x, fld.length)
        lumped += 2 * fld.point_T["root"].xreplace(v).subs(x, 0)
    lumped += 2 * system.discrete_T.xreplace(vel)
    rigid_mass = _rigid_modal_mass(system)
    return ExactModel(matrix, rhs, out_rows, in_rows, unknowns, solutions, sp.expand(dens_total),
                      sp.expand(lumped), omega2, rigid_mass, degrees)


def characteristic_function(model: ExactModel, simplify=True) -> sp.Expr:
    """det M(λ) expanded symbolically — for the small matrices of special cases only
    (the rigid-beam 2×2 gives eq. 14 of seed 001 in closed form); large ones stay matrices."""
    if model.matrix.shape[0] > 3:   # a 5×5 already takes minutes and 10⁵ operations
        raise ValueError("refusing to expand a determinant larger than 3×3; keep the matrix")
    D = model.matrix.det(method="berkowitz")
    scale = sp.Mul(*[(1 + lam) ** d for d in model.row_degrees])
    D = sp.expand(D * scale)
    return sp.simplify(D) if simplify else D


def _rigid_modal_mass(system: System):
    """2T when every rigid coordinate turns at unit rate and no field deforms elastically.

    Torsion fields turn rigidly with their ends (φ̇ = 1), beams ride their frame (ẇ = 0)."""
    rig = {sp.diff(q, t): system.rigid_rate[q] for q in system.coords}
    total = 2 * system.discrete_T.xreplace(rig)
    for fld in system.fields:
        v = dict(rig)
        v.update({sp.diff(fld.func, x, t): 0, sp.diff(fld.func, t): fld.rigid_value})
        total += sp.integrate(2 * fld.density_T.xreplace(v), (x, 0, fld.length))
        total += 2 * fld.point_T["tip"].xreplace(v).subs(x, fld.length)
        total += 2 * fld.point_T["root"].xreplace(v).subs(x, 0)
    return sp.expand(total)


def rigid_values(system: System, expr) -> sp.Expr:
    """A linear expression of point quantities in the rigid-body mode at unit rate: every
    coordinate at its rigid rate, beams riding their frame (w ≡ 0), shafts turned (φ ≡ 1)."""
    expr = sp.sympify(expr)
    reps = {q: system.rigid_rate[q] for q in system.coords}
    for f in expr.atoms(sp.Function):
        if len(f.args) == 2 and f.args[1] == t and f not in reps:
            fname, k = boundary_order(f)
            fld = system.field_named(fname)
            reps[f] = fld.rigid_value if k == 0 else 0
    return sp.expand(expr.xreplace(reps))


def _lambda_degree(expr) -> int:
    """Degree in λ of the polynomial factors (basis functions counted as degree 0)."""
    expr = sp.expand(expr)
    if expr == 0:
        return 0
    reps = {f: sp.Dummy() for f in expr.atoms(sp.sin, sp.cos, sp.exp)}
    poly = expr.xreplace(reps)
    return int(sp.Poly(poly, lam).degree())
