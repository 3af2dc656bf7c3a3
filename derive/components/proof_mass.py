"""A proof-mass actuator at a beam tip: a mass on a spring, pushed by a force against the tip.

Seed 002 (flexible satellite appendage): a mass m rides on a spring k at the tip; a linear motor
between the mass and the tip pushes with force u. With v the stroke (the mass's displacement
relative to the tip, along the beam's transverse direction),

    T = ½ m (ẏ(L) + v̇)²,   V = ½ k v²,   δW = u δv

(u acts on the mass and −u on the tip, so its virtual work is u δ(y_m − y(L)) = u δv). The
stroke does not move in a rigid-body rotation of the whole (v = 0 there).
"""
import sympy as sp

from .base import Component, Input, Output, ParameterSpec, rotation, t


class ProofMass(Component):
    """A proof-mass actuator at a beam tip: mass m on a spring k, stroke v, motor force between
    mass and tip (seed 002)."""
    type_name = "proof_mass"
    stage = 70
    roles = {"mass": ParameterSpec("mass", doc="proof mass m"),
             "stiffness": ParameterSpec("translational stiffness", doc="suspension spring k")}
    connections = {"on": ("euler_bernoulli_beam",)}
    assumptions = {"pma": (False, "a proof-mass actuator (mass m on spring k, force u "
                                         "between mass and tip) at the beam tip")}
    offers = {"stroke": "v(t), proof-mass displacement relative to the tip",
              "proof_mass_position": "y(L, t) + v(t), inertial proof-mass displacement"}
    input_kinds = {"force": "motor force between proof mass and tip (δW = u δv)"}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add T = ½ m (ẏ(L) + v̇)², V = ½ k v² and the stroke coordinate v."""
        port = system.ports.get(decl.options["on"], {})
        if "field" not in port:
            raise ValueError(f"{decl.name}: the proof mass needs a flexible beam to sit on")
        beam = port["field"]
        if port.get("spin") is not None or port.get("flapwise"):
            raise ValueError(f"{decl.name}: a proof-mass actuator on a rotating (stiffened) or "
                             "flapwise beam is not modelled")
        v = rotation(f"v_{decl.name}")
        system.add_coordinate(v, decl.name, rigid=0)
        # x-jet of the beam: the variational engine evaluates point terms at the tip
        beam.point_T["tip"] += sym["mass"] * (beam.absolute_velocity() + sp.diff(v, t)) ** 2 / 2
        system.discrete_V += sym["stiffness"] * v ** 2 / 2
        system.ports[decl.name] = {"stroke": v, "beam": beam}

    @classmethod
    def output(cls, system, kind, decl, assumptions):
        """The stroke v or the proof mass's position y(L) + v."""
        port = system.ports[decl.name]
        v, beam = port["stroke"], port["beam"]
        if kind == "stroke":
            return Output(kind, v, "length")
        if kind == "proof_mass_position":
            theta, offset = beam.frame
            return Output(kind, (offset + beam.length) * theta + beam.at("tip") + v, "length")
        return super().output(system, kind, decl, assumptions)

    @classmethod
    def input(cls, system, kind, decl, assumptions, symbol):
        """The motor force: δW = u δv (equal and opposite on mass and tip)."""
        if kind != "force":
            return super().input(system, kind, decl, assumptions, symbol)
        return Input(kind, symbol, {system.coordinate_of[decl.name]: 1}, "force")
