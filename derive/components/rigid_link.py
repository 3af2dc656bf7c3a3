"""A rigid link of a lumped beam model (Craig et al. 1990, p. 12), small rotations."""
import sympy as sp

from .base import Component, ParameterSpec, rotation, t
from .beam import hub_frame


class RigidLink(Component):
    """Link i turns by αᵢ (absolute); its root joint sits ``offset`` beyond the end of the
    previous body (the hub rim for the first link) and holds a torsion spring k(αᵢ − α_prev);
    its centre of mass is at mid-length:

        T = ½ m (ẏ_root + L/2 α̇)² + ½ I α̇²,   V = ½ k (α − α_prev)².

    The chain's end is the port ``link_end`` (tip position and angle) for the beam's tip
    output and for a tip mass."""
    type_name = "rigid_link"
    stage = 40
    roles = {"mass": ParameterSpec("mass", doc="link mass m"),
             "inertia": ParameterSpec("inertia", doc="link inertia I about its centre of mass"),
             "length": ParameterSpec("length", doc="link length L"),
             "joint_stiffness": ParameterSpec("stiffness", doc="root-joint torsion spring k"),
             "offset": ParameterSpec("length", "nonnegative",
                                     doc="rigid extension before the joint (a)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add a rigid link joined by a torsion spring: its kinetic energy and the spring's
        potential."""
        end = system.ports.get("link_end")
        if end is None:                    # the first link: from the hub rim
            theta, radius = hub_frame(system)
            end = {"tip": radius * theta, "tip_angle": theta}
        y_end, alpha_prev = end["tip"], end["tip_angle"]
        alpha = rotation(f"alpha_{decl.name}")
        system.add_coordinate(alpha, decl.name)
        y_root = y_end + sym["offset"] * alpha_prev
        y_cm = y_root + sym["length"] / 2 * alpha
        system.discrete_T += (sym["mass"] * sp.diff(y_cm, t) ** 2 / 2
                              + sym["inertia"] * sp.diff(alpha, t) ** 2 / 2)
        system.discrete_V += sym["joint_stiffness"] * (alpha - alpha_prev) ** 2 / 2
        tip = y_root + sym["length"] * alpha
        system.ports["link_end"] = {"tip": tip, "tip_angle": alpha,
                                    "tip_velocity": sp.diff(tip, t)}
