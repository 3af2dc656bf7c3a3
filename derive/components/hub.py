"""A rigid disk turning about a fixed axis, driven by a torque (Craig et al. 1990, seed 000)."""
import sympy as sp

from .base import Component, Input, Output, ParameterSpec, rotation, t


class Hub(Component):
    """T = ½ J θ̇²; the beams clamped to its rim ride the frame y = (R + x) θ.

    R = 0 (assumption ``hub_radius = false``) clamps the beam on the axis and drops R."""
    type_name = "hub"
    stage = 10
    roles = {"radius": ParameterSpec("length", "nonnegative", doc="hub (disk) radius R"),
             "inertia": ParameterSpec("inertia", doc="hub inertia J about its axis")}
    assumptions = {"hub_radius": (True, "beam root offset by the hub radius R (false: R = 0, "
                                        "clamped on the axis)")}
    offers = {"hub_angle": "θ(t), the hub rotation"}
    input_kinds = {"torque": "a torque about the hub axis (δW = u δθ)"}

    @classmethod
    def parameter_roles(cls, assumptions, options):
        return ["radius", "inertia"] if assumptions.get("hub_radius", True) else ["inertia"]

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        theta = rotation("theta")
        system.add_coordinate(theta, decl.name)
        system.discrete_T += sym["inertia"] * sp.diff(theta, t) ** 2 / 2
        radius = sym["radius"] if assumptions.get("hub_radius", True) else sp.Integer(0)
        system.ports[decl.name] = {"frame": (theta, radius)}

    @classmethod
    def output(cls, system, kind, decl, assumptions):
        if kind != "hub_angle":
            return super().output(system, kind, decl, assumptions)
        return Output(kind, system.coordinate_of[decl.name], "angle")

    @classmethod
    def input(cls, system, kind, decl, assumptions, symbol):
        if kind != "torque":
            return super().input(system, kind, decl, assumptions, symbol)
        return Input(kind, symbol, {system.coordinate_of[decl.name]: 1}, "torque")
