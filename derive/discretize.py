"""Ritz discretizations of the same energies: assumed modes and Hermite-cubic finite elements.

Both substitute w(x, t) = Σ φₖ(x) qₖ(t) into T and V of the assembled :class:`System` and apply
Lagrange's equations,  d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q = Q.  The energies are quadratic, so this
gives  M q̈ + K q = B u  with  M = ∂²(2T)/∂q̇², K = ∂²(2V)/∂q², B = ∂Q/∂u; the generalized
coordinates are (θ, q₁, …, qₙ).

- assumed modes: φᵢ(x) = L ψᵢ(x/L), the cantilever modes of :mod:`.admissible` (Craig et al.
  1990, Appendix B: F1 = ∫ρA(R+x)² dx, F2ᵢ+F3ᵢ = 2∫ρA(R+x)φᵢ dx, F4ᵢ = ∫ρAφᵢ² dx,
  F5ᵢ = ∫EIφᵢ''² dx). The ξ-integrals of the admissible functions are taken by 200-point
  Gauss–Legendre quadrature (exact to rounding for the first 12 modes); the parameters stay
  symbolic.
- finite elements: on an element [xₑ, xₑ + h], w = N(ζ)·(w_a, w'_a, w_b, w'_b), ζ = (x − xₑ)/h,
  with the Hermite cubics; element matrices are integrated symbolically in ζ, so they are exact
  functions of (xₑ, h) and the parameters.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .admissible import cantilever_mode, cantilever_roots, gauss_legendre
from .components import System, t, x
from .exact import xi

zeta, x_e, h = sp.symbols("zeta x_e h", real=True)


def _lagrange_matrices(system: System, w_t, w_xt, w_xx, velocities, coordinates):
    """Substitute a discretization into T and V; return (density M, density K, point M)."""
    w, theta = system.field, system.theta
    thd = velocities[0]
    vel = {sp.diff(w, x, t): w_xt, sp.diff(w, t): w_t, sp.diff(theta, t): thd}
    T2 = sp.expand(2 * system.density_T.xreplace(vel))
    V2 = sp.expand(2 * system.density_V.xreplace({sp.diff(w, x, 2): w_xx}))
    P2 = sp.expand(2 * system.point_T.xreplace(vel))
    M = sp.hessian(T2, velocities) / 2
    K = sp.hessian(V2, coordinates[1:]) / 2
    P = sp.hessian(P2, velocities) / 2
    return M, K, P


def _discrete(system: System, velocities, coordinates):
    theta = system.theta
    D2 = 2 * system.discrete_T.xreplace({sp.diff(theta, t): velocities[0]})
    Md = sp.zeros(len(velocities))
    Md[0, 0] = sp.diff(D2, velocities[0], 2) / 2
    B = sp.zeros(len(velocities), 1)
    u = system.inputs[0]
    B[0, 0] = sp.diff(system.forces.get(theta, 0), u)
    return Md, B


@dataclass
class RitzModel:
    mass: sp.Matrix        # M, including the hub
    stiffness: sp.Matrix   # K
    input: sp.Matrix       # B (n×1)
    outputs: dict          # name -> 1×n row
    beam_mass: sp.Matrix   # the beam's share of M (for the report's F coefficients)
    roots: tuple = ()


def assumed_modes(system: System, outputs: dict, n: int, quadrature: int = 200) -> RitzModel:
    if len(system.fields) != 1 or len(system.coords) != 1:
        raise ValueError("assumed modes (cantilever functions) are derived for a hub and one beam")
    L = system.length
    roots = cantilever_roots(n)
    psi = [[sp.Function(f"psi{i}_{k}")(xi) for k in range(3)] for i in range(n)]
    qd = sp.symbols(f"thd qd1:{n + 1}")
    q = sp.symbols(f"th q1:{n + 1}")
    w_t = sum(L * psi[i][0] * qd[i + 1] for i in range(n))
    w_xt = sum(psi[i][1] * qd[i + 1] for i in range(n))
    w_xx = sum(psi[i][2] / L * q[i + 1] for i in range(n))
    Md, Kd, Pd = _lagrange_matrices(system, w_t, w_xt, w_xx, list(qd), list(q))

    nodes, weights = gauss_legendre(quadrature)
    table = {}
    for i in range(n):
        for k in range(3):
            table[psi[i][k]] = cantilever_mode(roots[i], nodes, k)
    funcs = set(table)

    def integrate(expr):
        """L ∫₀¹ expr dξ, with x = Lξ; parameters kept symbolic."""
        expr = sp.expand(expr.subs(x, L * xi))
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

    def at_tip(expr):
        expr = expr.subs(x, L)
        reps = {f: sp.Float(float(cantilever_mode(roots[i], np.array([1.0]), k)[0]), 17)
                for i in range(n) for k, f in enumerate(psi[i])}
        return expr.xreplace({f.func(xi): v for f, v in reps.items()}).subs(xi, 1)

    beam_M = Md.applyfunc(integrate)
    K_full = sp.zeros(n + 1)
    K_full[1:, 1:] = Kd.applyfunc(integrate)
    Mdisc, B = _discrete(system, list(qd), list(q))
    M = beam_M + Pd.applyfunc(at_tip) + Mdisc
    outs = {}
    for name, spec in outputs.items():
        row = sp.zeros(1, n + 1)
        if spec["kind"] == "hub_angle":
            row[0] = 1
        else:  # y(L) = (R + L)θ + Σ L ψᵢ(1) qᵢ
            row[0] = system.frame_offset + L
            for i in range(n):
                row[i + 1] = L * sp.Float(float(cantilever_mode(roots[i], np.array([1.0]))[0]),
                                          17)
        outs[name] = row
    return RitzModel(M, K_full, B, outs, beam_M, roots)


HERMITE = [1 - 3 * zeta ** 2 + 2 * zeta ** 3, h * (zeta - 2 * zeta ** 2 + zeta ** 3),
           3 * zeta ** 2 - 2 * zeta ** 3, h * (-zeta ** 2 + zeta ** 3)]


@dataclass
class ElementModel:
    mass: sp.Matrix         # 5×5 beam element on (θ, w_a, w'_a, w_b, w'_b), in (x_e, h, params)
    stiffness: sp.Matrix    # 4×4 on the beam element's nodal DOFs
    tip_mass: sp.Matrix     # 3×3 on (θ, w_N, w'_N): point bodies at the beam tip
    coord_mass: sp.Matrix   # rigid bodies on the coordinates (θ, ψ, ...)
    coord_input: sp.Matrix  # generalized force on each coordinate per unit input
    tip_output: sp.Expr     # coefficient of θ in y(L) = (R + L)θ + w_N
    shaft_mass: sp.Matrix = None       # 2×2 linear torsion element, in (h, params)
    shaft_stiffness: sp.Matrix = None
    layout: dict = None     # coordinate names, frame index, shaft end coordinates


LINEAR = [1 - zeta, zeta]


def finite_element(system: System) -> ElementModel:
    """Element matrices from the same energy densities, exact in ζ.

    Beam: Hermite cubics (C¹); torsion shaft: linear elements (C⁰), whose end nodes are the
    rigid coordinates the shaft is attached to (rotor ψ, hub θ).
    """
    qd = sp.symbols("thd qd1:5")
    q = sp.symbols("th q1:5")
    w_t = sum(N * v for N, v in zip(HERMITE, qd[1:]))
    w_xt = sum(sp.diff(N, zeta) / h * v for N, v in zip(HERMITE, qd[1:]))
    w_xx = sum(sp.diff(N, zeta, 2) / h ** 2 * v for N, v in zip(HERMITE, q[1:]))
    Md, Kd, _ = _lagrange_matrices(system, w_t, w_xt, w_xx, list(qd), list(q))

    def integrate(expr):
        return sp.factor_terms(sp.expand(
            h * sp.integrate(sp.expand(expr.subs(x, x_e + h * zeta)), (zeta, 0, 1))))

    Me = Md.applyfunc(integrate)
    Ke = Kd.applyfunc(integrate)
    tq = sp.symbols("thd wN_t wNx_t")
    w, theta = system.field, system.theta
    vel = {sp.diff(w, x, t): tq[2], sp.diff(w, t): tq[1], sp.diff(theta, t): tq[0]}
    P2 = sp.expand(2 * system.point_T.xreplace(vel).subs(x, system.length))
    Pt = sp.hessian(P2, list(tq)) / 2

    cd = sp.symbols(f"cd0:{len(system.coords)}")
    D2 = sp.expand(2 * system.discrete_T.xreplace(
        {sp.diff(c, t): v for c, v in zip(system.coords, cd)}))
    Mc = sp.hessian(D2, list(cd)) / 2
    u = system.inputs[0]
    Bc = sp.Matrix([sp.diff(system.forces.get(c, 0), u) for c in system.coords])
    layout = {"coords": [c.func.__name__ for c in system.coords],
              "frame": system.coords.index(theta), "shaft": None}
    shaft_M = shaft_K = None
    shafts = [f for f in system.fields if f.order == 2]
    if shafts:
        sh = shafts[0]
        sd, sq = sp.symbols("sd0:2"), sp.symbols("sq0:2")
        f_t = sum(N * v for N, v in zip(LINEAR, sd))
        f_x = sum(sp.diff(N, zeta) / h * v for N, v in zip(LINEAR, sq))
        T2 = sp.expand(2 * sh.density_T.xreplace({sp.diff(sh.func, t): f_t}))
        V2 = sp.expand(2 * sh.density_V.xreplace({sp.diff(sh.func, x): f_x}))
        shaft_M = (sp.hessian(T2, list(sd)) / 2).applyfunc(
            lambda e: sp.factor_terms(h * sp.integrate(e, (zeta, 0, 1))))
        shaft_K = (sp.hessian(V2, list(sq)) / 2).applyfunc(
            lambda e: sp.factor_terms(h * sp.integrate(e, (zeta, 0, 1))))
        ends = {which: None for which in ("root", "tip")}
        for c, (fld, which) in system.identified.items():
            if fld is sh:
                ends[which] = system.coords.index(c)
        if None in ends.values():
            raise ValueError("a torsion shaft must have both ends attached to rigid bodies")
        layout["shaft"] = ends
    return ElementModel(Me, Ke, Pt, Mc, Bc, system.frame_offset + system.length,
                        shaft_M, shaft_K, layout)


def lumped_model(system: System):
    """M q̈ + K q = B u of a system of rigid bodies and springs only (no continuum left):
    M = ∂²(2T)/∂q̇², K = ∂²(2V)/∂q², B = ∂Q/∂u — Lagrange's equations on the coordinates."""
    if system.fields:
        raise ValueError("lumped_model is for systems without continua")
    qd = sp.symbols(f"qd0:{len(system.coords)}")
    q = sp.symbols(f"q0:{len(system.coords)}")
    vel = {sp.diff(c, t): v for c, v in zip(system.coords, qd)}
    T2 = sp.expand(2 * system.discrete_T.xreplace(vel))
    V2 = sp.expand(2 * system.discrete_V.xreplace(dict(zip(system.coords, q))))
    M = sp.hessian(T2, list(qd)) / 2
    K = sp.hessian(V2, list(q)) / 2
    u = system.inputs[0]
    B = sp.Matrix([sp.diff(system.forces.get(c, 0), u) for c in system.coords])
    return M, K, B


def lumped_outputs(system: System, outputs: dict) -> sp.Matrix:
    """Output rows of a lumped model on its coordinates: hub angle, tip y (end of the chain)."""
    q = sp.symbols(f"q0:{len(system.coords)}")
    sub = dict(zip(system.coords, q))
    rows = []
    for name, spec in outputs.items():
        if spec["kind"] == "hub_angle":
            expr = system.hub_frame[0]
        elif spec["kind"] == "tip_position" and system.link_end is not None:
            expr = system.link_end[0]
        else:
            raise ValueError(f"output {name}: not defined for this lumped model")
        expr = sp.expand(expr.xreplace(sub))
        rows.append([expr.coeff(v) for v in q])
    return sp.Matrix(rows)
