"""Second-order beam theory: the axial force's effect on bending (geometric stiffness).

Foreshortening. An inextensible beam axis that deflects by w(x) pulls its points towards the
root by u_c(x) = −½ ∫₀ˣ w'(s)² ds (second order in w). Axial loads — a load density p(x) along
the beam and a force P at the tip, positive outwards (away from the root) — do work on it:

    ∫₀ᴸ p u_c dx + P u_c(L) = −½ ∫₀ᴸ N(x) w'(x)² dx,   N(x) = ∫ₓᴸ p(s) ds + P,

(the order of integration swapped), N the axial force (tension positive). In T − V this is the
geometric-stiffness energy  V_G = ½ ∫₀ᴸ N w'² dx  (Meirovitch, *Fundamentals of Vibrations*,
§ 8.4; seed 003 § 3; BRIEF § E). Hamilton's principle then gives EI w'''' − (N w')' + ρA ẅ = 0
and, at a free tip, EI w'''(L) = N(L) w'(L).

Steady rotation. A body point at r = (R + x + u, w, 0) (in-plane bending) or (R + x + u, 0, w)
(flapwise) of a frame turning at Ω + θ̇ about z has the inertial velocity
v = ṙ + (Ω + θ̇) ẑ × r. Of ½ m |v|², kept to second order in the small quantities (θ, w first
order; the axial displacement u second order, like u_c), constant and first-order terms drop out
of the equations (a constant, and total time derivatives at constant Ω):

    T⁽²⁾ = ½ m [((R + x) θ̇ + ẇ)² + Ω² w²] + m Ω² (R + x) u      (in-plane)
    T⁽²⁾ = ½ m [ẇ² + (R + x)² θ̇²] + m Ω² (R + x) u              (flapwise)

The velocity-quadratic part is the kinetic energy; the part without velocities, T₀ = ½ m Ω² w²,
enters as the dynamic potential −T₀ (the in-plane softening −ρAΩ² w of the field equation);
the coefficient of u is the centrifugal axial load m Ω² (R + x), the p (or P) above.
"""
from __future__ import annotations

import sympy as sp

# the same symbols as derive.components.base's x, t (SymPy symbols are equal by name and
# assumptions); not imported from there, so that components may import this module.
x, t = sp.symbols("x t", real=True)


def axial_force(load_density, tip_load, length) -> sp.Expr:
    """N(x) = ∫ₓᴸ p(s) ds + P (tension positive): axial equilibrium of the beam's axis."""
    s = sp.Dummy("s")
    return sp.expand(sp.integrate(sp.sympify(load_density).subs(x, s), (s, x, length))
                     + tip_load)


def geometric_stiffness(force, w) -> sp.Expr:
    """½ N w'², the energy density of the axial force N on the foreshortening (tension +)."""
    return force * sp.diff(w, x) ** 2 / 2


def dead_load(force, displacement) -> sp.Expr:
    """−q y, the potential (density) of a dead load q acting along the displacement y (the
    weight ρA g_n of a beam element, or M g_n of a body): V₁ = −∫ q y dx is linear in y, so
    its variation δV₁ = −∫ q δy dx is the load's virtual work with the sign changed and
    −∂V₁/∂q the generalized load of any Ritz basis (Meirovitch, *Fundamentals of
    Vibrations*, § 7.2)."""
    return -force * displacement


def rotating_kinetic(mass, radius, w, theta, Omega, flapwise):
    """(T₂, −T₀, p): the second-order kinetic energy of a point of mass (density) ``mass`` at
    radius ``radius`` (+ u) deflecting by w in a frame turning at Ω + θ̇ — velocity-quadratic
    part, dynamic potential, and the centrifugal axial load ∂T/∂u (see the module docstring).
    ``theta`` may be None (no hub angle: a frame turning at Ω only)."""
    e, u, ud = sp.Dummy("e"), sp.Dummy("u"), sp.Dummy("ud")
    wd = sp.diff(w, t)
    rate = Omega + (e * sp.diff(theta, t) if theta is not None else 0)
    radial = radius + e ** 2 * u
    if flapwise:
        r, vr = (radial, 0, e * w), (e ** 2 * ud, 0, e * wd)
    else:
        r, vr = (radial, e * w, 0), (e ** 2 * ud, e * wd, 0)
    v = (vr[0] - rate * r[1], vr[1] + rate * r[0], vr[2])
    T = sp.expand(mass * sum(c ** 2 for c in v) / 2)
    T2 = T.coeff(e, 2)
    if T2.has(ud):
        raise ValueError("axial velocity in the second-order kinetic energy")
    load = T2.coeff(u)
    rest = sp.expand(T2 - load * u)
    velocities = [wd] + ([sp.diff(theta, t)] if theta is not None else [])
    moving, still = sp.Integer(0), sp.Integer(0)
    for term in sp.Add.make_args(rest):
        if any(term.has(vel) for vel in velocities):
            moving += term
        else:
            still += term
    return moving, -still, load
