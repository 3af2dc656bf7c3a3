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


# Wavenumbers of an axially loaded beam, kept as symbols while the boundary rows are built
# (their λ-degree is 1) and replaced by their expressions in λ at the end.
dlt = sp.Symbol("δ", positive=True)
eps = sp.Symbol("ε", positive=True)


def loaded_basis(kind="real"):
    """sin δξ/δ, cos δξ, e^{−εξ}, e^{−ε} sinh(εξ)/ε: the axially loaded beam's solutions,
    bounded on [0, 1] and independent as δ → 0 (tension, λ → 0) or ε → 0 (compression, λ → 0,
    the approach to buckling): there they tend to ξ and 1 (e^{−εξ}, e^{ε(ξ−1)} would merge).
    e^{−ε} sinh εξ overflows only for ε > 700 (lambda_max ≤ 700 with an end load)."""
    if kind != "real":
        raise ValueError("the axially loaded beam has a real basis only (no complex λ)")
    return [sp.sin(dlt * xi) / dlt, sp.cos(dlt * xi), sp.exp(-eps * xi),
            sp.exp(-eps) * sp.sinh(eps * xi) / eps]


def loaded_wavenumbers(n):
    """(δ, ε) of Y⁽⁴⁾ + n Y″ − λ⁴ Y = 0 (d/dξ; n = NL²/EI, compression positive): the roots
    of r⁴ + n r² − λ⁴ are ±iδ, ±ε with

        δ² = n/2 + √(n²/4 + λ⁴),   ε² = −n/2 + √(n²/4 + λ⁴)

    (seed 003 eqs. 3.3–3.8, BRIEF § E; basis :func:`loaded_basis`). n = 0 gives δ = ε = λ."""
    mu = sp.sqrt(n ** 2 / 4 + lam ** 4)
    return sp.sqrt(n / 2 + mu), sp.sqrt(mu - n / 2)


def stable_wavenumbers(n):
    """The same δ, ε without cancellation for λ⁴ ≪ n² (near λ = 0, where μ ∓ |n|/2 would lose
    every digit and even turn negative): with big = μ + |n|/2 and small = λ⁴/big (δ²ε² = λ⁴),
    δ² is big in compression and small in tension, ε² the other (sign(n) selects)."""
    mu = sp.sqrt(n ** 2 / 4 + lam ** 4)
    big = mu + sp.sqrt(n ** 2) / 2
    small = lam ** 4 / big
    sg = sp.sign(n)
    return (sp.sqrt(((1 + sg) * big + (1 - sg) * small) / 2),
            sp.sqrt(((1 - sg) * big + (1 + sg) * small) / 2))


@dataclass
class FieldSolution:
    """The separable solution of one field: its basis (scaled, overflow-free), coefficients and
    wavenumber relation."""
    name: str
    order: int
    wavenumber: sp.Expr          # Λ(λ): λ for the beam, η(λ) for a shaft
    coefficients: list           # symbols
    basis: sp.Matrix             # rows F, F', ... (d/dx), columns: basis functions at ξ
    frame: sp.Expr               # R + Lξ for the beam (W = Y − frame·Θ), 0 otherwise
    slice: tuple                 # (start, stop) in z
    funcs: list = None           # the basis functions of ξ (columns of ``basis``)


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
    waves: dict = None           # {δ, ε: expression in λ} of an axially loaded beam, else {}


def _coefficient_pair(field_eq, func):
    """(a, b) of a·f⁽ⁿ⁾ + b·f_tt (+ frame terms) = 0 for the field's top x-derivative."""
    top = max((d for d in field_eq.atoms(sp.Derivative) if d.expr == func
               and all(v == x for v, _ in d.variable_count)),
              key=lambda d: d.derivative_count)
    a = field_eq.coeff(top)
    b = field_eq.coeff(sp.diff(func, t, 2))
    return top.derivative_count, a, b


def _axial_coefficient(field_eq, func, a, length):
    """n = c L²/a of a bending equation a f⁽⁴⁾ + c f″ + b f_tt + … = 0 (constant c: the
    axial end load, n = NL²/EI compression positive); 0 for other fields or without load."""
    if not any(d.expr == func and d.derivative_count == 4 for d in field_eq.atoms(sp.Derivative)):
        return sp.Integer(0)
    return sp.simplify(sp.expand(field_eq).coeff(sp.diff(func, x, 2)) * length ** 2 / a)


def _reference_frequency(eom):
    """s²(λ): λ is the beam's eigenvalue (or, without a beam, the first field's wavenumber):
    a Y + b s² Y = 0, Y = (λ/L)⁴ Y  →  s² = −a λ⁴/(b L⁴);
    a F'' + b s² F = 0,  F'' = −(λ/L)² F    →  s² = a λ²/(b L²)."""
    system = eom.system
    ref = system.beam if system.has_beam else system.fields[0]
    n_r, a_r, b_r = _coefficient_pair(eom.field_equations[ref.name], ref.func)
    if n_r == 4:
        return ref, sp.simplify(-a_r * lam ** 4 / (b_r * ref.length ** 4))
    return ref, sp.simplify(a_r * lam ** 2 / (b_r * ref.length ** 2))


class _Harmonic:
    """f = F(x) eˢᵗ, q = Q eˢᵗ, u = U eˢᵗ: each field in its scaled basis, each free coordinate
    an unknown amplitude, each coordinate attached to a field end that field's end value."""

    def __init__(self, eom, basis):
        self.system = system = eom.system
        self.basis = basis
        self.waves = self.numeric_waves = {}
        self.ref, self.s2 = _reference_frequency(eom)
        omega2 = -self.s2
        self.U = [sp.Symbol(f"U_{name}") for name in system.inputs]
        self.solutions, self.z, self.unknowns = {}, [], []
        start = 0
        for fld in system.fields:
            n, a, b = _coefficient_pair(eom.field_equations[fld.name], fld.func)
            if n != fld.order:
                raise ValueError(f"field {fld.name}: unexpected order {n}")
            wave_exp = None      # ε of an axially loaded beam
            load = _axial_coefficient(eom.field_equations[fld.name], fld.func, a, fld.length)
            if fld is self.ref and load != 0:   # Y⁽⁴⁾ + n Y″ − λ⁴ Y = 0 (d/dξ)
                wave, wave_exp = dlt, eps
                self.waves = dict(zip((dlt, eps), loaded_wavenumbers(load)))
                self.numeric_waves = dict(zip((dlt, eps), stable_wavenumbers(load)))
            elif load != 0:
                raise ValueError(f"field {fld.name}: an axial load on a second beam")
            elif fld is self.ref:
                wave = lam
            elif n == 2:   # a F'' + b s² F = 0, s² = −ω²  →  F'' = −(Λ/L)² F, (Λ/L)² = −b ω²/a
                wave = sp.sqrt(sp.simplify(-b * omega2 / a)) * fld.length
            else:
                wave = sp.root(sp.simplify(-b * self.s2 / a), 4) * fld.length
            funcs = (loaded_basis(basis) if wave_exp is not None
                     else scaled_basis(n, basis, wave))
            coeffs = list(sp.symbols(f"{fld.name}_c1:{len(funcs) + 1}"))
            frame = (fld.frame[1] + fld.length * xi) if fld.frame else sp.Integer(0)
            rows = sp.Matrix([[sp.diff(f, xi, k) / fld.length ** k for f in funcs]
                              for k in range(n)])
            self.solutions[fld.name] = FieldSolution(fld.name, n, wave, coeffs, rows, frame,
                                                     (start, start + len(coeffs)), funcs)
            start += len(coeffs)
            self.z += coeffs
            self.unknowns += [str(c) for c in coeffs]
        self.amplitude = {}
        for q in system.coords:
            if q not in system.identified:
                Q = sp.Symbol(f"{q.func.__name__.capitalize()}")
                self.amplitude[q] = Q
                self.z.append(Q)
                self.unknowns.append(str(Q))
        for q, (fld, which) in system.identified.items():
            self.amplitude[q] = self.field_value(fld.name, 0, fld.end(which))

    def field_x(self, fname, k):
        """∂ᵏF/∂xᵏ of the *physical* field in x (W = Y − (R + x)Θ for the beam)."""
        fld = self.system.field_named(fname)
        sol = self.solutions[fname]
        val = sum(c * sp.diff(f, xi, k) / fld.length ** k for c, f in
                  zip(sol.coefficients, sol.funcs))
        val = val.subs(xi, x / fld.length)
        if fld.frame is not None:
            q, offset = fld.frame
            val -= sp.diff(offset + x, x, k) * self.amplitude[q]
        return val

    def field_value(self, fname, k, at):
        return self.field_x(fname, k).subs(x, at)

    def __call__(self, expr):
        """Time functions → harmonic amplitudes (∂ₜ → s), fields → their solutions."""
        system, amplitude = self.system, self.amplitude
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
                    reps[d] = s ** kt * self.field_x(fname, kx)
                else:
                    reps[d] = s ** kt * self.field_value(fname, k, base.args[0])
        out = expr.xreplace(reps)
        reps = {inp.symbol: Uj for inp, Uj in zip(system.inputs.values(), self.U)}
        reps.update({q: amplitude[q] for q in system.coords})
        for f in out.atoms(sp.Function):
            if len(f.args) == 2 and f.args[1] == t:
                fname, k = boundary_order(f)
                reps[f] = (self.field_x(fname, 0) if f.args[0] == x
                           else self.field_value(fname, k, f.args[0]))
        return out.xreplace(reps)

    def row(self, val, what):
        """Coefficients in z of an expression linear in the unknowns."""
        val = sp.expand(val)
        r = sp.Matrix([[sp.expand(val.coeff(z)) for z in self.z]])
        if sp.expand(val - (r * sp.Matrix(self.z))[0]) != 0:
            raise ValueError(f"{what} is not linear in the unknowns")
        return r


def _boundary_matrix(h: _Harmonic, rows):
    """M(λ), B(λ) from the harmonic rows (M z = B U); each row divided by (1 + λ)^degree."""
    M_rows, b_rows, degrees = [], [], []
    for r in rows:
        r = sp.expand(r.subs(s ** 2, h.s2))
        if r.has(s):
            raise ValueError("odd powers of s in a boundary row (damping is not supported here)")
        coeffs = [r.coeff(z) for z in h.z]
        rest = sp.expand(r - sum(cf * z for cf, z in zip(coeffs, h.z)))
        b = [-rest.coeff(Uj) for Uj in h.U]
        if sp.expand(rest + sum(bj * Uj for bj, Uj in zip(b, h.U))) != 0:
            raise ValueError(f"boundary row is not linear in the unknowns: {r}")
        deg = max(_lambda_degree(e) for e in coeffs + b)
        scale = (1 + lam) ** deg
        # No simplify(): it would fold e^{-λ} factors into e^{+λ} (overflow for large λ).
        M_rows.append([sp.expand(cf) / scale for cf in coeffs])
        b_rows.append([sp.expand(bj) / scale for bj in b])
        degrees.append(deg)
    return sp.Matrix(M_rows), sp.Matrix(b_rows), degrees


def _modal_kinetic(h: _Harmonic):
    """2T of a mode: the density per unit ξ (all fields) and the point and rigid bodies, with
    the velocities replaced by the mode's amplitudes."""
    system = h.system
    vel = {sp.diff(q, t): h.amplitude[q] for q in system.coords}
    dens_total, lumped = sp.Integer(0), sp.Integer(0)
    for fld in system.fields:
        W = h.field_x(fld.name, 0)
        v = dict(vel)
        v.update({sp.diff(fld.func, x, t): sp.diff(W, x), sp.diff(fld.func, t): W})
        dens_total += fld.length * (2 * fld.density_T).xreplace(v).subs(x, fld.length * xi)
        lumped += 2 * fld.point_T["tip"].xreplace(v).subs(x, fld.length)
        lumped += 2 * fld.point_T["root"].xreplace(v).subs(x, 0)
    lumped += 2 * system.discrete_T.xreplace(vel)
    return sp.expand(dens_total), sp.expand(lumped)


def derive_exact(eom: EquationsOfMotion, basis: str = "real") -> ExactModel:
    """The exact method: boundary matrix M(λ), input columns, output rows, input-work rows and the
    modal kinetic energy."""
    system = eom.system
    if not system.fields:
        raise ValueError("no continuum left (rigid/lumped parts only): use the lumped method")
    h = _Harmonic(eom, basis)
    for fname, feq in eom.field_equations.items():
        residual = sp.simplify(sp.expand(h(feq).subs(s ** 2, h.s2)).subs(h.waves))
        if residual != 0:
            raise ValueError(f"basis does not solve the field equation of {fname}: {residual}")
    rows = [h(bc.expr) for bc in eom.boundary_conditions]
    rows += [h(eq) for eq in eom.coordinate_equations.values()]
    if len(rows) != len(h.z):
        raise ValueError(f"{len(rows)} conditions for {len(h.z)} unknowns")
    matrix, rhs, degrees = _boundary_matrix(h, rows)
    h.waves = h.numeric_waves      # checked above with the plain formulas
    matrix, rhs = matrix.subs(h.waves), rhs.subs(h.waves)
    out_rows = {name: h.row(h(sp.sympify(out.expr)), f"output {name}")
                for name, out in system.outputs.items()}
    in_rows = {name: h.row(h(sp.sympify(sum(c * pq for pq, c in inp.work.items()))),
                           f"input {name}") for name, inp in system.inputs.items()}
    # A prescribed acceleration u = q̈ drives a mode z through the inertial coupling: its
    # generalized force on the mode is −M_qz = E_q(z)/s², E_q the reaction of the prescribed
    # coordinate (E_q = −s² M_qz for a mode, which has Q = 0 and solves the field equations).
    no_inputs = {inp.symbol: 0 for inp in system.inputs.values()}
    for q, name in system.prescribed.items():
        val = sp.expand(h(eom.reactions[q].xreplace(no_inputs)).subs(s ** 2, h.s2) / h.s2)
        if val.has(s):
            raise ValueError("odd powers of s in a reaction (damping is not supported here)")
        in_rows[name] = h.row(val, f"reaction of {q}")
    density, lumped = _modal_kinetic(h)
    if h.waves:      # δ, ε → their expressions in λ (axially loaded beam)
        out_rows = {k: v.subs(h.waves) for k, v in out_rows.items()}
        in_rows = {k: v.subs(h.waves) for k, v in in_rows.items()}
        density, lumped = density.subs(h.waves), lumped.subs(h.waves)
        for sol in h.solutions.values():
            sol.basis, sol.wavenumber = sol.basis.subs(h.waves), sol.wavenumber.subs(h.waves)
            sol.funcs = [f.subs(h.waves) for f in sol.funcs]
    return ExactModel(matrix, rhs, out_rows, in_rows, h.unknowns, h.solutions, density, lumped,
                      -h.s2, _rigid_modal_mass(system), degrees, h.waves)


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
    reps = {f: sp.Dummy() for f in expr.atoms(sp.sin, sp.cos, sp.exp, sp.sinh, sp.cosh)}
    reps.update({p: sp.Dummy() for p in expr.atoms(sp.Pow)      # 1/δ, 1/ε of the basis
                 if p.base in (dlt, eps) and p.exp.is_negative})
    poly = expr.xreplace(reps)
    gens = [g for g in (lam, dlt, eps) if poly.has(g)] or [lam]
    return int(sp.Poly(poly, *gens).total_degree())


def separable(eom: EquationsOfMotion) -> str | None:
    """None when every field equation has constant coefficients (the exact solution applies),
    else the reason it does not: a coefficient of the field or one of its x-derivatives that
    varies along x — the centrifugal axial force N(x) in EI w'''' − (N w')' + ρA ẅ = 0."""
    for name, feq in eom.field_equations.items():
        fld = eom.system.field_named(name)
        jet = {d: sp.Dummy() for d in sp.sympify(feq).atoms(sp.Derivative) if d.expr == fld.func}
        expr = sp.expand(feq.xreplace(jet).xreplace({fld.func: (f0 := sp.Dummy())}))
        for d in list(jet.values()) + [f0]:
            if expr.coeff(d).has(x):
                return (f"the field equation of {name} has a coefficient varying along x (the "
                        "centrifugal axial force N(x)): no separable solution")
        if fld.order == 4 and expr.coeff(f0) != 0:
            return (f"the field equation of {name} has a term in {name} itself (the in-plane "
                    "softening ρAΩ²w without its axial force): not in the exact basis")
    return None
