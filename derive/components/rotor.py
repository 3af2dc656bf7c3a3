"""A rigid rotor (motor armature) at the driven end of a shaft (Kural & Ozkaya, seed 001)."""
import sympy as sp

from .base import Component, Input, Output, ParameterSpec, rotation, t


class Rotor(Component):
    """T = ½ J_R ψ̇²; J_R = 0 is a free shaft end (Table 1's disk on a free–free shaft)."""
    type_name = "rotor"
    stage = 0
    roles = {"inertia": ParameterSpec("inertia", "nonnegative",
                                      doc="rotor (motor armature) inertia J_R")}
    offers = {"rotor_angle": "ψ(t), the rotor rotation"}
    input_kinds = {"torque": "a torque on the rotor (δW = u δψ)"}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add a rotor inertia J_R with its angle coordinate."""
        psi = rotation("psi")
        system.add_coordinate(psi, decl.name)
        system.discrete_T += sym["inertia"] * sp.diff(psi, t) ** 2 / 2

    @classmethod
    def output(cls, system, kind, decl, assumptions):
        """The rotor angle."""
        if kind != "rotor_angle":
            return super().output(system, kind, decl, assumptions)
        return Output(kind, system.coordinate_of[decl.name], "angle")

    @classmethod
    def input(cls, system, kind, decl, assumptions, symbol):
        """A torque on the rotor (δW = u δψ)."""
        if kind != "torque":
            return super().input(system, kind, decl, assumptions, symbol)
        return Input(kind, symbol, {system.coordinate_of[decl.name]: 1}, "torque")
