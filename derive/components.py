"""Physical components: each one adds kinetic energy, potential energy and virtual work.

A configuration is a chain of rigid bodies and 1-D continua. Rigid bodies own a rotation
coordinate (θ of a hub, ψ of a rotor); continua own a field on 0 ≤ x ≤ L_f; a continuum's end may
be *attached* to a rigid body, which identifies that body's coordinate with the field's end value
(a torsion shaft between rotor and hub: ψ ≡ φ(0, t), θ ≡ φ(L_s, t)).

Kinematics (Craig, Mattice & Coleman 1990, seed 000; Kural & Ozkaya, seed 001): a beam clamped
radially to the rim (radius R) of a hub turning by θ(t) carries the elastic deflection w(x, t),
so a beam point moves laterally by y(x, t) = (R + x) θ(t) + w(x, t).

- ``hub``:    T = ½ J θ̇²;  the beam root is clamped to it: w(0) = w'(0) = 0.
- ``rotor``:  T = ½ J_R ψ̇²  (motor armature).
- ``euler_bernoulli_beam``: T = ½ ∫ ρA ẏ² dx,  V = ½ ∫ EI w''² dx
  (no rotary inertia, shear or axial force — each a separate assumption to add later);
  section ``round`` (E, ρ, d: A = πd²/4, I = πd⁴/64) or ``general`` (E, ρ, A, I).
- ``torsion_shaft``: T = ½ ∫ ρ_s I_s φ̇² dx,  V = ½ ∫ G I_s φ'² dx  (wave equation), its ends
  attached to the rigid bodies named by ``root`` and ``tip``.
- ``tip_mass``: T = ½ M ẏ(L)² + ½ J_tip (θ̇ + ẇ'(L))²  (a rigid body at the beam tip).
- an input ``torque`` on a rigid body adds δW = u δq.
"""
from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import sympy as sp

x, t = sp.symbols("x t", real=True)


@dataclass(frozen=True)
class ParameterSpec:
    kind: str              # length, modulus, density, inertia, mass, ...
    constraint: str = "positive"   # positive | nonnegative
    doc: str = ""


@dataclass
class Field:
    """A 1-D continuum: its unknown, energy densities and end bodies."""
    name: str
    func: sp.Expr                 # f(x, t)
    length: sp.Symbol
    order: int                    # 4: bending (Euler–Bernoulli), 2: wave (torsion)
    component: str
    density_T: sp.Expr = sp.Integer(0)
    density_V: sp.Expr = sp.Integer(0)
    point_T: dict = dc_field(default_factory=lambda: {"root": sp.Integer(0),
                                                       "tip": sp.Integer(0)})
    clamped_root: bool = False
    frame: tuple = None           # (coordinate q, offset R): y = (R + x) q + w
    inertia: sp.Expr = None       # coefficient of ½ f_t² per unit length (ρA, ρ_s I_s)
    stiffness: sp.Expr = None     # EI or G I_s

    def end(self, which):
        return 0 if which == "root" else self.length

    def frame_displacement(self, at=x):
        if self.frame is None:
            return sp.Integer(0)
        q, offset = self.frame
        return (offset + at) * q

    def absolute_velocity(self):
        """ẏ(x, t) = (R + x) θ̇ + ẇ (x-jet of the field)."""
        return sp.diff(self.frame_displacement(x), t) + sp.diff(self.func, t)


@dataclass
class System:
    """The Lagrangian of a configuration, assembled from its components."""
    fields: list = dc_field(default_factory=list)
    coords: list = dc_field(default_factory=list)
    coordinate_of: dict = dc_field(default_factory=dict)   # component name -> coordinate
    discrete_T: sp.Expr = sp.Integer(0)
    discrete_V: sp.Expr = sp.Integer(0)
    forces: dict = dc_field(default_factory=dict)
    inputs: list = dc_field(default_factory=list)
    identified: dict = dc_field(default_factory=dict)      # coordinate -> (Field, "root"|"tip")
    symbols: dict = dc_field(default_factory=dict)         # parameter name -> Symbol
    hub_frame: tuple = None                                # (θ, R) of the hub
    rigid_arm: tuple = None                                # (L, R) of a rigid beam
    aliases: dict = dc_field(default_factory=dict)         # coordinate -> the one it moves with
    link_end: tuple = None                                 # (lateral y, angle) at a link chain's end

    # -- the beam carried by the hub (most methods are about it) ------------------------------
    @property
    def beam(self) -> Field:
        for f in self.fields:
            if f.order == 4:
                return f
        raise ValueError("this configuration has no flexible beam")

    @property
    def has_beam(self) -> bool:
        return any(f.order == 4 for f in self.fields)

    @property
    def field(self):
        return self.beam.func

    @property
    def length(self):
        return self.beam.length

    @property
    def theta(self):
        return self.beam.frame[0]

    @property
    def frame_offset(self):
        return self.beam.frame[1]

    @property
    def mass_per_length(self):
        return self.beam.inertia

    @property
    def bending_stiffness(self):
        return self.beam.stiffness

    @property
    def density_T(self):
        return self.beam.density_T

    @property
    def density_V(self):
        return self.beam.density_V

    @property
    def point_T(self):
        return self.beam.point_T["tip"]

    @property
    def clamped_at_root(self):
        return self.beam.clamped_root

    def field_named(self, name) -> Field:
        return next(f for f in self.fields if f.name == name)

    def free_coords(self):
        """Rigid coordinates not identified with a field end (they get their own equation)."""
        return [q for q in self.coords if q not in self.identified]

    def frame_displacement(self, at):
        return self.beam.frame_displacement(at)


class Component:
    roles: dict = {}
    options: dict = {}      # option -> (default, allowed values)
    connections: tuple = ()

    @classmethod
    def parameter_roles(cls, assumptions, options) -> list[str]:
        return list(cls.roles)

    @classmethod
    def contribute(cls, system: System, sym: dict, assumptions: dict, decl) -> None:
        raise NotImplementedError


def _rotation(name):
    return sp.Function(name, real=True)(t)


class Hub(Component):
    # r = 0 is a physical case (beam clamped on the axis); the assumption hub_radius = false
    # removes the parameter altogether
    roles = {"radius": ParameterSpec("length", "nonnegative", doc="hub (disk) radius R"),
             "inertia": ParameterSpec("inertia", doc="hub inertia J about its axis")}

    @classmethod
    def parameter_roles(cls, assumptions, options):
        return ["radius", "inertia"] if assumptions.get("hub_radius", True) else ["inertia"]

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        theta = _rotation("theta")
        system.coords.append(theta)
        system.coordinate_of[decl.name] = theta
        system.discrete_T += sym["inertia"] * sp.diff(theta, t) ** 2 / 2
        radius = sym["radius"] if assumptions.get("hub_radius", True) else sp.Integer(0)
        system.hub_frame = (theta, radius)


class Rotor(Component):
    # J_R = 0 is a free shaft end (Table 1's disk on a free–free shaft)
    roles = {"inertia": ParameterSpec("inertia", "nonnegative",
                                      doc="rotor (motor armature) inertia J_R")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        psi = _rotation("psi")
        system.coords.append(psi)
        system.coordinate_of[decl.name] = psi
        system.discrete_T += sym["inertia"] * sp.diff(psi, t) ** 2 / 2


class EulerBernoulliBeam(Component):
    roles = {"modulus": ParameterSpec("modulus", doc="Young's modulus E"),
             "density": ParameterSpec("density", doc="mass density ρ"),
             "diameter": ParameterSpec("length", doc="round section diameter d"),
             "area": ParameterSpec("area", doc="section area A (general section)"),
             "second_moment": ParameterSpec("second moment", doc="area moment I (general)"),
             "length": ParameterSpec("length", doc="beam length L")}
    options = {"section": ("round", ("round", "general"))}

    @classmethod
    def parameter_roles(cls, assumptions, options):
        if assumptions.get("lumped_beam"):
            return []                     # replaced by its rigid_link components
        if options.get("section", "round") == "round":
            return ["modulus", "density", "diameter", "length"]
        return ["modulus", "density", "area", "second_moment", "length"]

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        if assumptions.get("lumped_beam"):
            return                        # the rigid_link components stand in for it
        if decl.options.get("section", "round") == "round":
            d = sym["diameter"]
            area, second_moment = sp.pi * d ** 2 / 4, sp.pi * d ** 4 / 64
        else:
            area, second_moment = sym["area"], sym["second_moment"]
        rhoA = sym["density"] * area
        EI = sym["modulus"] * second_moment
        if system.hub_frame is None:
            raise ValueError("a beam needs a hub to be clamped to")
        if assumptions.get("rigid_beam"):
            theta, offset = system.hub_frame
            system.discrete_T += sp.integrate(rhoA * ((offset + x) * sp.diff(theta, t)) ** 2 / 2,
                                              (x, 0, sym["length"]))
            system.rigid_arm = (sym["length"], offset)
            return
        w = sp.Function("w", real=True)(x, t)
        beam = Field("w", w, sym["length"], 4, decl.name, clamped_root=True,
                     frame=system.hub_frame, inertia=rhoA, stiffness=EI)
        beam.density_T = rhoA * beam.absolute_velocity() ** 2 / 2
        beam.density_V = EI * sp.diff(w, x, 2) ** 2 / 2
        system.fields.append(beam)


class TorsionShaft(Component):
    roles = {"shear_modulus": ParameterSpec("modulus", doc="shear modulus G"),
             "polar_moment": ParameterSpec("second moment", doc="polar area moment I_s"),
             "density": ParameterSpec("density", doc="mass density ρ_s"),
             "length": ParameterSpec("length", doc="shaft length L_s")}
    connections = ("root", "tip")

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        GI = sym["shear_modulus"] * sym["polar_moment"]
        rhoI = sym["density"] * sym["polar_moment"]
        root = system.coordinate_of[decl.options["root"]]
        tip = system.coordinate_of[decl.options["tip"]]
        if assumptions.get("rigid_shaft"):
            # rotor, shaft and hub turn together: the root body moves with the tip body
            system.discrete_T += rhoI * sym["length"] * sp.diff(tip, t) ** 2 / 2
            system.aliases[root] = tip
            return
        if assumptions.get("lumped_shaft"):
            # spring k = G I_s/L_s, the shaft inertia J_s = ρ_s I_s L_s at the root end
            system.discrete_T += rhoI * sym["length"] * sp.diff(root, t) ** 2 / 2
            system.discrete_V += GI / sym["length"] * (tip - root) ** 2 / 2
            return
        phi = sp.Function("phi", real=True)(x, t)
        shaft = Field("phi", phi, sym["length"], 2, decl.name, inertia=rhoI, stiffness=GI)
        shaft.density_T = rhoI * sp.diff(phi, t) ** 2 / 2
        shaft.density_V = GI * sp.diff(phi, x) ** 2 / 2
        system.fields.append(shaft)
        system.identified[root] = (shaft, "root")
        system.identified[tip] = (shaft, "tip")


class TipMass(Component):
    roles = {"mass": ParameterSpec("mass", "nonnegative", doc="tip mass M_tip"),
             "rotary_inertia": ParameterSpec("inertia", "nonnegative",
                                              doc="tip body inertia J_tip about its centre")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        if system.link_end is not None:    # at the end of a lumped link chain
            y_end, alpha = system.link_end
            system.discrete_T += (sym["mass"] * sp.diff(y_end, t) ** 2 / 2
                                  + sym["rotary_inertia"] * sp.diff(alpha, t) ** 2 / 2)
            return
        if not system.has_beam:      # on a rigid arm: a rigid body at radius R + L
            theta, _ = system.hub_frame
            L, offset = system.rigid_arm
            system.discrete_T += (sym["mass"] * ((offset + L) * sp.diff(theta, t)) ** 2 / 2
                                  + sym["rotary_inertia"] * sp.diff(theta, t) ** 2 / 2)
            return
        beam = system.beam
        omega_tip = sp.diff(beam.frame[0], t) + sp.diff(beam.func, x, t)
        # x-jet of w; the variational engine evaluates point terms at the beam tip
        beam.point_T["tip"] += (sym["mass"] * beam.absolute_velocity() ** 2 / 2
                                + sym["rotary_inertia"] * omega_tip ** 2 / 2)


class RigidLink(Component):
    """A rigid link of a lumped beam model (Craig et al. 1990, p. 12), small rotations.

    Link i turns by αᵢ (absolute); its root joint sits ``offset`` beyond the end of the previous
    body (the hub rim for the first link) and holds a torsion spring k(αᵢ − α_prev); its centre
    of mass is at mid-length: T = ½ m (ẏ_root + L/2 α̇)² + ½ I α̇²,  V = ½ k (α − α_prev)².
    """
    roles = {"mass": ParameterSpec("mass", doc="link mass m"),
             "inertia": ParameterSpec("inertia", doc="link inertia I about its centre of mass"),
             "length": ParameterSpec("length", doc="link length L"),
             "joint_stiffness": ParameterSpec("stiffness", doc="root-joint torsion spring k"),
             "offset": ParameterSpec("length", "nonnegative",
                                     doc="rigid extension before the joint (a)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        theta, radius = system.hub_frame
        if system.link_end is None:        # the first link: from the hub rim
            system.link_end = (radius * theta, theta)
        y_end, alpha_prev = system.link_end
        alpha = _rotation(f"alpha_{decl.name}")
        system.coords.append(alpha)
        system.coordinate_of[decl.name] = alpha
        y_root = y_end + sym["offset"] * alpha_prev
        y_cm = y_root + sym["length"] / 2 * alpha
        system.discrete_T += (sym["mass"] * sp.diff(y_cm, t) ** 2 / 2
                              + sym["inertia"] * sp.diff(alpha, t) ** 2 / 2)
        system.discrete_V += sym["joint_stiffness"] * (alpha - alpha_prev) ** 2 / 2
        system.link_end = (y_root + sym["length"] * alpha, alpha)


COMPONENT_TYPES = {"hub": Hub, "rigid_link": RigidLink, "rotor": Rotor, "euler_bernoulli_beam": EulerBernoulliBeam,
                   "torsion_shaft": TorsionShaft, "tip_mass": TipMass}
# A component may only use what earlier ones have put in place (the beam rides the hub's frame,
# the shaft joins rotor and hub, the tip mass sits on the beam).
CONTRIBUTION_ORDER = ["rotor", "hub", "euler_bernoulli_beam", "rigid_link", "torsion_shaft",
                      "tip_mass"]


def build_system(config) -> System:
    """Assemble the Lagrangian of a configuration from its active components."""
    system = System()
    # links keep their order in the file (each one starts where the previous one ends)
    order = {c.name: i for i, c in enumerate(config.active_components)}
    comps = sorted(config.active_components,
                   key=lambda c: (CONTRIBUTION_ORDER.index(c.type), order[c.name]))
    for comp in comps:
        ctype = COMPONENT_TYPES[comp.type]
        sym = {}
        for role in ctype.parameter_roles(config.assumptions, comp.options):
            name = comp.params[role]
            s = system.symbols.get(name) or sp.Symbol(name, positive=True)
            sym[role] = s
            system.symbols[name] = s
        ctype.contribute(system, sym, config.assumptions, comp)
    for iname, spec in config.inputs.items():
        u = sp.Function(iname, real=True)(t)
        q = system.coordinate_of[spec["component"]]
        system.inputs.append(u)
        system.forces[q] = system.forces.get(q, 0) + u
    _apply_aliases(system)
    return system


def _apply_aliases(system: System) -> None:
    """A coordinate that moves with another (rigid shaft: ψ ≡ θ) is replaced by it."""
    if not system.aliases:
        return
    reps = dict(system.aliases)
    system.discrete_T = system.discrete_T.xreplace(reps)
    system.discrete_V = system.discrete_V.xreplace(reps)
    for fld in system.fields:
        fld.density_T = fld.density_T.xreplace(reps)
        fld.point_T = {k: v.xreplace(reps) for k, v in fld.point_T.items()}
    forces = {}
    for q, f in system.forces.items():
        q = reps.get(q, q)
        forces[q] = forces.get(q, 0) + f
    system.forces = forces
    system.coords = [q for q in system.coords if q not in reps]
    system.coordinate_of = {k: reps.get(q, q) for k, q in system.coordinate_of.items()}
