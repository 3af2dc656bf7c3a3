"""Large motion: the Lagrangian of a chain of revolute joints, rigid members and a flexible
member (Galerkin), with gravity and holonomic constraints, to second order in the deflection.

Kinematics (seed 003 § 2, Hu & Ulsoy 1994). The joints turn a body frame (e₁ along the arm);
R(q) maps it to the inertial frame (Y up), ω(q, q̇) is its angular velocity in body axes. A
point of the flexible member at a distance s = r₀ + x (0 ≤ x ≤ L) from the joints is at

    r = (s + u, v, w),   u = −½ ∫₀ˣ (v'² + w'²) dξ   (inextensible axis: foreshortening),

with v along e₂ and w along e₃. Its inertial velocity in body axes is ṙ + ω × r. With the
bookkeeping v, w ~ ε, u ~ ε², T = ½ ∫ ρ |ṙ + ω × r|² dx and V = ∫ ρ g Y(r) dx + ½ ∫ (EI_z v''²
+ EI_y w''²) dx are kept to O(ε²): joint angles and rates large and exact, the coupling of
deflection and joint motion (Coriolis, centrifugal, gravity) and the axial-force effects
(centrifugal stiffening, gravity, contact force through u at the tip) kept to the order that
makes the equations of motion consistent to O(ε) — the second-order beam theory of
:mod:`derive.axial`, now with large joint motion. Without foreshortening (``axial_force`` off)
u ≡ 0: the first-order model that loses the stiffening (Kane, Ryan & Banerjee 1987).

Galerkin. v = Σᵢ ψᵢ(x/L) Vᵢ(t) (w alike), ψ from a family chosen at run time
(:mod:`derive.families`); every x-integral becomes a *basis* number — ∫ξᵏψᵢ, ∫ψᵢψⱼ,
∫ψᵢ''ψⱼ'', ∫ξᵏψᵢ'ψⱼ', ψᵢ(1) — a symbol here, an input b of the generated functions, so one
generated model serves every family (the runtime integrates the sampled shapes it finds in
the metadata). The foreshortening's work uses ∫₀ᴸ c(x) u dx = −½ ∫₀ᴸ F(x)(v'² + w'²) dx,
F(x) = ∫ₓᴸ c(s) ds (the axial force of the load density c).

Equations (Lagrange, T = ½ q̇ᵀ M(q) q̇ since the base is fixed):

    M(q) q̈ + h(q, q̇) = Q u + Gᵀ λ,   h = (∂²T/∂q̇∂q) q̇ − ∂T/∂q + ∂V/∂q,   g(q) = 0,

with G = ∂g/∂q and γ = (∂(G q̇)/∂q) q̇ (so that g̈ = G q̈ + γ).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

EPS = sp.Symbol("epsilon_order", positive=True)
AXES = {"x": 0, "y": 1, "z": 2}


def axis_rotation(axis: str, angle) -> sp.Matrix:
    """Rotation matrix about a body axis (x, y or z) by ``angle`` (right hand)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return {"x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _truncate(expr, order=2):
    """Terms of ``expr`` up to εᵒʳᵈᵉʳ, ε then set to 1."""
    poly = sp.Poly(sp.expand(expr), EPS)
    return sum((c * 1 for (k,), c in poly.terms() if k <= order), sp.Integer(0))


@dataclass
class Coordinate:
    """A generalized coordinate: a joint angle or a modal amplitude of a bending direction."""
    name: str
    kind: str                      # joint | modal
    component: str
    unit: str
    direction: str | None = None
    index: int | None = None
    q: sp.Symbol = None
    qd: sp.Symbol = None
    initial: str | None = None     # parameter name of q(0) (joints)
    rate: str | None = None        # parameter name of a steady rate (prescribed joints)


@dataclass
class MotionInput:
    """An input: generalized force u·Q (column over the coordinates) or a prescribed q̈ = u."""
    kind: str
    column: dict                   # coordinate name -> coefficient
    unit: str
    prescribes: str | None = None


@dataclass
class Chain:
    """The Lagrangian under assembly (components add to it in stage order)."""
    coords: list = field(default_factory=list)
    R: sp.Matrix = field(default_factory=lambda: sp.eye(3))
    omega: sp.Matrix = field(default_factory=lambda: sp.zeros(3, 1))
    reach: sp.Expr = sp.Integer(0)          # distance along e₁ where the next member starts
    T: sp.Expr = sp.Integer(0)
    V: sp.Expr = sp.Integer(0)
    gravity: sp.Expr | None = None           # g [m/s²], along −Y (inertial)
    inputs: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)      # name -> (kind, expr, unit)
    constraints: list = field(default_factory=list)  # [(component, g(q))]
    basis: dict = field(default_factory=dict)        # Symbol -> (direction(s), key, i, j)
    directions: dict = field(default_factory=dict)   # v/w -> {"component", "n", "family", ...}
    tip: dict = field(default_factory=dict)          # body-frame tip position, member data
    joint_of: dict = field(default_factory=dict)     # component -> coordinate name
    prescribed: dict = field(default_factory=dict)   # coordinate name -> rate parameter

    def coordinate(self, name) -> Coordinate:
        """The coordinate of a given name."""
        return next(c for c in self.coords if c.name == name)

    def add_joint(self, name, component, axis, inertia=None):
        """A revolute joint about the body ``axis`` (after the joints before it): R ← R·Rₐ(q),
        ω ← Rₐᵀω + q̇ eₐ; T += ½ J q̇² of the body it turns (``inertia``, optional)."""
        q, qd = sp.Symbol(name, real=True), sp.Symbol(f"{name}_dot", real=True)
        self.coords.append(Coordinate(name, "joint", component, "angle", q=q, qd=qd))
        Ra = axis_rotation(axis, q)
        e = sp.zeros(3, 1)
        e[AXES[axis]] = 1
        self.R = self.R * Ra
        self.omega = Ra.T * self.omega + qd * e
        if inertia is not None:
            self.T += inertia * qd ** 2 / 2
        self.joint_of[component] = name
        return q

    def _kinetic(self, mass, r, rdot):
        return mass * sum(c ** 2 for c in (rdot + self.omega.cross(r))) / 2

    def _height(self, r):
        return (self.R * r)[1]

    def add_rigid_member(self, density, length):
        """A uniform rigid member along e₁ from the reach r₀ to r₀ + L₁: T = ½∫ρ₁|ω × r|² ds,
        V = ∫ρ₁ g Y ds; the reach moves to its end."""
        s = sp.Dummy("s")
        r = sp.Matrix([s, 0, 0])
        dens = self._kinetic(density, r, sp.zeros(3, 1))
        self.T += sp.integrate(sp.expand(dens), (s, self.reach, self.reach + length))
        if self.gravity is not None:
            self.V += sp.integrate(density * self.gravity * self._height(r),
                                   (s, self.reach, self.reach + length))
        self.reach = self.reach + length

    def add_offset(self, length):
        """A massless radial offset (a hub radius): the next member starts further out."""
        self.reach = self.reach + length

    def add_flexible_member(self, component, density, length, stiffness: dict, n: int,
                            families: dict, foreshortening: bool):
        """The flexible member: modal coordinates per bending direction (``stiffness``: {"v":
        EI_z, "w": EI_y}), its T, V (module docstring) with the basis as symbols."""
        L = length
        xs = sp.Symbol("x_member", nonnegative=True)
        P = {d: sp.Symbol(f"P_{d}") for d in "vw"}
        D = {d: sp.Symbol(f"D_{d}") for d in "vw"}
        U = sp.Symbol("U_axial")
        amp, rate = {}, {}
        for d in stiffness:
            amp[d], rate[d] = [], []
            for i in range(n):
                name = f"{d}{i + 1}"
                q, qd = sp.Symbol(name, real=True), sp.Symbol(f"{name}_dot", real=True)
                self.coords.append(Coordinate(name, "modal", component, "length", d, i, q, qd))
                amp[d].append(q)
                rate[d].append(qd)
            self.directions[d] = {"component": component, "n": n, "family": families[d]}
        on = {d: (1 if d in stiffness else 0) for d in "vw"}
        r = sp.Matrix([self.reach + xs + EPS ** 2 * U, EPS * on["v"] * P["v"],
                       EPS * on["w"] * P["w"]])
        rdot = sp.Matrix([0, EPS * on["v"] * D["v"], EPS * on["w"] * D["w"]])
        gens = (P["v"], P["w"], D["v"], D["w"], U, xs)
        ctx = dict(L=L, amp=amp, rate=rate, gens=gens, foreshortening=foreshortening)
        self.T += self._galerkin(_truncate(self._kinetic(density, r, rdot)), ctx)
        if self.gravity is not None:
            self.V += self._galerkin(_truncate(density * self.gravity * self._height(r)), ctx)
        for d, EI in stiffness.items():
            self.V += EI / (2 * L ** 3) * sum(
                self._b(d, "stiffness", i, j) * amp[d][i] * amp[d][j]
                for i in range(n) for j in range(n))
        u_tip = -sum(self._b(d, "slope0", i, j) * amp[d][i] * amp[d][j] / (2 * L)
                     for d in stiffness for i in range(n) for j in range(n))
        tip = {d: sum(self._b(d, "tip", i) * amp[d][i] for i in range(n)) if d in amp else 0
               for d in "vw"}
        tip_rate = {d: sum(self._b(d, "tip", i) * rate[d][i] for i in range(n))
                    if d in amp else 0 for d in "vw"}
        # the tip in placeholders (P: deflection, D: its rate, U: foreshortening) and the
        # values they stand for: products are truncated before the sums are substituted
        self.tip = {"position": sp.Matrix([self.reach + L + EPS ** 2 * U,
                                           EPS * on["v"] * P["v"], EPS * on["w"] * P["w"]]),
                    "velocity": sp.Matrix([0, EPS * on["v"] * D["v"], EPS * on["w"] * D["w"]]),
                    "values": {P["v"]: tip["v"], P["w"]: tip["w"], D["v"]: tip_rate["v"],
                               D["w"]: tip_rate["w"],
                               U: u_tip if foreshortening else sp.Integer(0)},
                    "deflection": tip}
        self.reach = self.reach + L

    def _at_tip(self, expr):
        """An O(ε²)-truncated expression of the tip placeholders, with their values."""
        return _truncate(expr).xreplace(self.tip["values"])

    def add_point_mass(self, mass):
        """A point mass at the tip of the flexible member (T, V to O(ε²))."""
        r, rdot = self.tip["position"], self.tip["velocity"]
        self.T += self._at_tip(self._kinetic(mass, r, rdot))
        if self.gravity is not None:
            self.V += self._at_tip(mass * self.gravity * self._height(r))

    def tip_inertial(self):
        """Inertial position of the tip, to O(ε²)."""
        return (self.R * self.tip["position"]).applyfunc(self._at_tip)

    def _b(self, d, key, i, j=None):
        """The basis symbol of direction(s) ``d`` (``vw``: the cross-direction mass)."""
        if j is not None and key != "mass_vw" and j < i:
            i, j = j, i                                # symmetric matrices
        name = f"b_{d}_{key}_{i + 1}" + ("" if j is None else f"_{j + 1}")
        sym = sp.Symbol(name, real=True)
        self.basis.setdefault(sym, (d, key, i, j))
        return sym

    def _galerkin(self, density, ctx):
        """∫₀ᴸ density dx with v = Σψᵢ(x/L)Vᵢ (w alike): each monomial of the placeholders
        becomes basis symbols (module docstring)."""
        L, amp, rate = ctx["L"], ctx["amp"], ctx["rate"]
        Pv, Pw, Dv, Dw, U, xs = ctx["gens"]
        field_of = {0: ("v", amp), 1: ("w", amp), 2: ("v", rate), 3: ("w", rate)}
        total = sp.Integer(0)
        for powers, coeff in sp.Poly(sp.expand(density), *ctx["gens"]).terms():
            k = powers[5]
            shapes = [g for g in range(4) for _ in range(powers[g])]
            if powers[4]:                                  # the foreshortening's work
                if powers[4] > 1 or shapes:
                    raise ValueError("foreshortening beyond second order")
                if not ctx["foreshortening"]:
                    continue
                total += coeff * self._foreshortening(k, ctx)
                continue
            if not shapes:
                total += coeff * L ** (k + 1) / (k + 1)
            elif len(shapes) == 1:
                d, var = field_of[shapes[0]]
                key = {0: "int", 1: "int_xi"}.get(k)
                if key is None:
                    raise ValueError(f"no basis integral for x^{k} ψ")
                total += coeff * L ** (k + 1) * sum(self._b(d, key, i) * var[d][i]
                                                    for i in range(len(var[d])))
            else:
                if k:
                    raise ValueError(f"no basis integral for x^{k} ψψ")
                (d1, v1), (d2, v2) = field_of[shapes[0]], field_of[shapes[1]]
                n1, n2 = len(v1[d1]), len(v2[d2])
                if d1 == d2:
                    s = sum(self._b(d1, "mass", i, j) * v1[d1][i] * v2[d2][j]
                            for i in range(n1) for j in range(n2))
                else:
                    (d1, v1, n1), (d2, v2, n2) = sorted([(d1, v1, n1), (d2, v2, n2)],
                                                        key=lambda e: e[0])
                    s = sum(self._b("vw", "mass_vw", i, j) * v1[d1][i] * v2[d2][j]
                            for i in range(n1) for j in range(n2))
                total += coeff * L * s
        return total

    def _foreshortening(self, k, ctx):
        """∫₀ᴸ xᵏ u dx = −½ ∫₀ᴸ (Lᵏ⁺¹ − xᵏ⁺¹)/(k+1) (v'² + w'²) dx in basis symbols."""
        L, amp = ctx["L"], ctx["amp"]
        if k + 1 > 2:
            raise ValueError(f"no basis integral for x^{k + 1} ψ'ψ'")
        out = sp.Integer(0)
        for d, a in amp.items():
            n = len(a)
            quad = sum((self._b(d, "slope0", i, j) * L ** (k + 1)
                        - self._b(d, f"slope{k + 1}", i, j) * L ** (k + 1)) * a[i] * a[j]
                       for i in range(n) for j in range(n))
            out += -quad / (2 * (k + 1) * L)
        return out


def lagrange(chain: Chain):
    """(M, h, Q, g, G, γ, T, V) of the assembled chain (module docstring)."""
    q = sp.Matrix([c.q for c in chain.coords])
    qd = sp.Matrix([c.qd for c in chain.coords])
    T, V = sp.expand(chain.T), sp.expand(chain.V)
    n = len(q)
    # T = ½ q̇ᵀ M q̇ read off as a polynomial in q̇; then h from the Christoffel form
    # hᵢ = Σⱼₖ (∂Mᵢⱼ/∂qₖ − ½ ∂Mⱼₖ/∂qᵢ) q̇ⱼ q̇ₖ + ∂V/∂qᵢ (differentiating small entries only)
    M = sp.zeros(n, n)
    for powers, coeff in sp.Poly(T, *qd).terms():
        idx = [i for i, k in enumerate(powers) for _ in range(k)]
        if len(idx) != 2:
            raise ValueError("kinetic energy not a quadratic form of the rates")
        i, j = idx
        if i == j:
            M[i, i] += 2 * coeff
        else:
            M[i, j] += coeff
            M[j, i] += coeff
    symbols_of = [[M[i, j].free_symbols for j in range(n)] for i in range(n)]
    cache = {}

    def dM(i, j, k):            # ∂Mᵢⱼ/∂qₖ, skipping the entries qₖ does not enter
        if i > j:
            i, j = j, i
        if (i, j, k) not in cache:
            cache[i, j, k] = (sp.diff(M[i, j], q[k]) if q[k] in symbols_of[i][j]
                              else sp.Integer(0))
        return cache[i, j, k]

    h = sp.zeros(n, 1)
    for i in range(n):
        first = sum(dM(i, j, k) * qd[j] * qd[k] for j in range(n) for k in range(n))
        second = sum(dM(j, k, i) * qd[j] * qd[k] for j in range(n) for k in range(n))
        h[i] = first - second / 2 + sp.diff(V, q[i])
    names = [c.name for c in chain.coords]
    cols = []
    for inp in chain.inputs.values():
        col = sp.zeros(n, 1)
        for cname, coeff in inp.column.items():
            col[names.index(cname)] = coeff
        cols.append(col)
    Q = sp.Matrix.hstack(*cols) if cols else sp.zeros(n, 0)
    g = sp.Matrix([expr for _c, expr in chain.constraints])
    G = g.jacobian(q) if g.shape[0] else sp.zeros(0, n)
    Gqd = G * qd if g.shape[0] else sp.zeros(0, 1)
    gamma = (Gqd.jacobian(q) * qd) if g.shape[0] else sp.zeros(0, 1)
    return M, h, Q, g, G, gamma, T, V
