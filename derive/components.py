"""Physical components: each one adds kinetic energy, potential energy and virtual work.

Kinematics (Craig, Mattice & Coleman 1990, seed 000): a rigid hub of radius R turns by θ(t);
a beam clamped radially to its rim carries the elastic deflection w(x, t), 0 ≤ x ≤ L, so the
inertial lateral displacement of a beam point is y(x, t) = (R + x) θ(t) + w(x, t).

- ``hub``:   T = ½ J θ̇²,  δW = u δθ; the beam root is clamped to it: w(0) = w'(0) = 0.
- ``euler_bernoulli_beam``: T = ½ ∫ ρA ẏ² dx,  V = ½ ∫ EI w''² dx
  (no rotary inertia, shear, axial force — each a separate assumption to add later).
- ``tip_mass``: T = ½ M ẏ(L)² + ½ J_tip (θ̇ + ẇ'(L))²  (a rigid body at x = L).
"""
from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import sympy as sp

x, t = sp.symbols("x t", real=True)


@dataclass(frozen=True)
class ParameterSpec:
    kind: str              # length, modulus, density, inertia, mass
    constraint: str = "positive"   # positive | nonnegative
    doc: str = ""


@dataclass
class System:
    """The Lagrangian of a hub–beam family, assembled from components.

    ``density_T``/``density_V`` are integrated over 0 ≤ x ≤ L; ``point_T`` terms are evaluated at
    ``x = L`` (written in the x-jet of w, explicit ``x`` replaced by L); ``discrete_T`` depend on
    the rigid coordinates only; ``forces`` maps a coordinate to its generalized force.
    """
    length: sp.Symbol = None
    field: sp.Function = None           # w(x, t)
    coords: list = dc_field(default_factory=list)
    density_T: sp.Expr = sp.Integer(0)
    density_V: sp.Expr = sp.Integer(0)
    point_T: sp.Expr = sp.Integer(0)    # at x = L
    discrete_T: sp.Expr = sp.Integer(0)
    discrete_V: sp.Expr = sp.Integer(0)
    forces: dict = dc_field(default_factory=dict)
    clamped_at_root: bool = False
    frame_offset: sp.Expr = sp.Integer(0)   # y = (frame_offset + x) θ + w
    inputs: list = dc_field(default_factory=list)
    symbols: dict = dc_field(default_factory=dict)  # parameter name -> Symbol
    mass_per_length: sp.Expr = None
    bending_stiffness: sp.Expr = None

    @property
    def theta(self):
        return self.coords[0]

    def frame_displacement(self, at):
        """Rigid-body lateral displacement (R + x)·θ of the beam line at ``at``."""
        return (self.frame_offset + at) * self.theta

    def absolute_velocity(self):
        """ẏ(x, t) = (R + x) θ̇ + ẇ, in the x-jet of w."""
        return sp.diff(self.frame_displacement(x), t) + sp.diff(self.field, t)


class Component:
    roles: dict = {}

    @classmethod
    def parameter_roles(cls, assumptions) -> list[str]:
        return list(cls.roles)

    @classmethod
    def contribute(cls, system: System, sym: dict, assumptions: dict) -> None:
        raise NotImplementedError


class Hub(Component):
    roles = {"radius": ParameterSpec("length", doc="hub (disk) radius R"),
             "inertia": ParameterSpec("inertia", doc="hub inertia J about its axis")}

    @classmethod
    def parameter_roles(cls, assumptions):
        return ["radius", "inertia"] if assumptions.get("hub_radius", True) else ["inertia"]

    @classmethod
    def contribute(cls, system, sym, assumptions):
        theta = sp.Function("theta", real=True)(t)
        u = sp.Function("u", real=True)(t)
        system.coords.append(theta)
        system.inputs.append(u)
        system.discrete_T += sym["inertia"] * sp.diff(theta, t) ** 2 / 2
        system.forces[theta] = system.forces.get(theta, 0) + u
        system.frame_offset = sym["radius"] if assumptions.get("hub_radius", True) else 0
        system.clamped_at_root = True


class EulerBernoulliBeam(Component):
    roles = {"modulus": ParameterSpec("modulus", doc="Young's modulus E"),
             "density": ParameterSpec("density", doc="mass density ρ"),
             "diameter": ParameterSpec("length", doc="round section diameter d"),
             "length": ParameterSpec("length", doc="beam length L")}

    @classmethod
    def contribute(cls, system, sym, assumptions):
        d = sym["diameter"]
        area = sp.pi * d ** 2 / 4          # A = π d²/4
        second_moment = sp.pi * d ** 4 / 64  # I = π d⁴/64
        rhoA = sym["density"] * area
        EI = sym["modulus"] * second_moment
        w = sp.Function("w", real=True)(x, t)
        system.field = w
        system.length = sym["length"]
        system.mass_per_length, system.bending_stiffness = rhoA, EI
        system.density_T += rhoA * system.absolute_velocity() ** 2 / 2
        system.density_V += EI * sp.diff(w, x, 2) ** 2 / 2


class TipMass(Component):
    roles = {"mass": ParameterSpec("mass", "nonnegative", doc="tip mass M_tip"),
             "rotary_inertia": ParameterSpec("inertia", "nonnegative",
                                              doc="tip body inertia J_tip about its centre")}

    @classmethod
    def contribute(cls, system, sym, assumptions):
        # Written in the x-jet of w; the variational engine evaluates point terms at x = L.
        omega_tip = sp.diff(system.theta, t) + sp.diff(system.field, x, t)
        system.point_T += (sym["mass"] * system.absolute_velocity() ** 2 / 2
                           + sym["rotary_inertia"] * omega_tip ** 2 / 2)


COMPONENT_TYPES = {"hub": Hub, "euler_bernoulli_beam": EulerBernoulliBeam, "tip_mass": TipMass}
# Components that need another one already in place (the beam rides the hub's frame).
CONTRIBUTION_ORDER = ["hub", "euler_bernoulli_beam", "tip_mass"]


def build_system(config) -> System:
    """Assemble the Lagrangian of a configuration from its active components."""
    system = System()
    comps = sorted(config.active_components, key=lambda c: CONTRIBUTION_ORDER.index(c.type))
    for comp in comps:
        ctype = COMPONENT_TYPES[comp.type]
        sym = {}
        for role in ctype.parameter_roles(config.assumptions):
            name = comp.params[role]
            s = sp.Symbol(name, positive=True)
            sym[role] = s
            system.symbols[name] = s
        ctype.contribute(system, sym, config.assumptions)
    return system
