"""Uniform gravity on every body of a large-motion model (seed 003: g along −Y)."""
from .base import Component, ParameterSpec


class Gravity(Component):
    """g along the inertial −Y axis: V = Σ ∫ ρA g Y dx + m g Y (every member and body added
    after it; it comes first in the assembly)."""
    type_name = "gravity"
    stage = 5
    motion_only = True
    roles = {"acceleration": ParameterSpec("acceleration", "nonnegative",
                                           doc="gravitational acceleration g (downwards)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """No linear model (see the beam's ``gravity`` assumption for the axial case)."""
        raise ValueError(f"{decl.name}: gravity as a component belongs to the large-motion "
                         "model")

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Set g for the bodies that follow."""
        chain.gravity = sym["acceleration"]
