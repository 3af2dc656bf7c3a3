"""A rigid disk turning about a fixed axis, driven by a torque (Craig et al. 1990, seed 000)."""
import sympy as sp

from .base import Component, Input, Output, ParameterSpec, rotation, t


class Hub(Component):
    """T = ½ J θ̇²; the beams clamped to its rim ride the frame y = (R + x) θ.

    R = 0 (assumption ``hub_radius = false``) clamps the beam on the axis and drops R.

    Input kind ``prescribed_acceleration``: the hub angle is a given function of time (an
    attitude maneuver) instead of an unknown; the input is u = θ̈. The beam then sees base
    excitation: its equations lose the hub's, and in every method θ̈ drives the inertial
    coupling (−M_fθ θ̈ in a Ritz model, the clamped-root conditions W(0) = 0, W'(0) = 0 with
    Y = W + (R + x)Θ, Θ = U/s², in the exact one). A configuration switches between the free
    and the prescribed hub with ``when = "prescribed_hub"`` / ``"not prescribed_hub"``."""
    type_name = "hub"
    stage = 10
    roles = {"radius": ParameterSpec("length", "nonnegative", doc="hub (disk) radius R"),
             "inertia": ParameterSpec("inertia", doc="hub inertia J about its axis")}
    assumptions = {"hub_radius": (True, "beam root offset by the hub radius R (false: R = 0, "
                                        "clamped on the axis)"),
                   "prescribed_hub": (False, "the hub angle is a given function of time (input "
                                             "kind prescribed_acceleration) instead of an "
                                             "unknown driven by a torque")}
    offers = {"hub_angle": "θ(t), the hub rotation"}
    input_kinds = {"torque": "a torque about the hub axis (δW = u δθ)",
                   "prescribed_acceleration": "the hub angle is prescribed: u = θ̈(t), the "
                                              "maneuver's angular acceleration"}

    @classmethod
    def parameter_roles(cls, assumptions, options):
        """The hub's parameter roles under the assumptions (radius only with ``hub_radius``)."""
        return ["radius", "inertia"] if assumptions.get("hub_radius", True) else ["inertia"]

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add T = ½ J θ̇², the angle θ and the frame the beams ride (or a prescribed θ)."""
        theta = rotation("theta")
        system.add_coordinate(theta, decl.name)
        system.discrete_T += sym["inertia"] * sp.diff(theta, t) ** 2 / 2
        radius = sym["radius"] if assumptions.get("hub_radius", True) else sp.Integer(0)
        system.ports[decl.name] = {"frame": (theta, radius)}

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Large motion: a joint about the vertical axis with T = ½ J θ̇²; the beam starts at
        the rim R."""
        chain.add_joint("theta", decl.name, "y", sym["inertia"])
        if assumptions.get("hub_radius", True):
            chain.add_offset(sym["radius"])

    @classmethod
    def motion_output(cls, chain, kind, decl, assumptions):
        """The hub angle θ (large motion)."""
        if kind != "hub_angle":
            return super().motion_output(chain, kind, decl, assumptions)
        return chain.coordinate("theta").q, "angle"

    @classmethod
    def motion_input(cls, chain, kind, decl, assumptions):
        """A hub torque, or the prescribed hub acceleration θ̈ = u (large motion)."""
        from ..motion import MotionInput
        if kind == "torque":
            return MotionInput(kind, {"theta": 1}, "torque")
        if kind == "prescribed_acceleration":
            return MotionInput(kind, {}, "angular acceleration", prescribes="theta")
        return super().motion_input(chain, kind, decl, assumptions)

    @classmethod
    def output(cls, system, kind, decl, assumptions):
        """The hub angle θ."""
        if kind != "hub_angle":
            return super().output(system, kind, decl, assumptions)
        return Output(kind, system.coordinate_of[decl.name], "angle")

    @classmethod
    def input(cls, system, kind, decl, assumptions, symbol):
        """A torque on the hub (δW = u δθ), or the prescribed acceleration θ̈ = u."""
        theta = system.coordinate_of[decl.name]
        if kind == "torque":
            return Input(kind, symbol, {theta: 1}, "torque")
        if kind == "prescribed_acceleration":
            return Input(kind, symbol, {}, "angular acceleration", prescribes=theta)
        return super().input(system, kind, decl, assumptions, symbol)
