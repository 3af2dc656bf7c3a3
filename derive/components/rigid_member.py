"""A rigid member of an arm's last link (seed 003: the first beam, density ρ₁, length L₁)."""
from .base import Component, ParameterSpec


class RigidMember(Component):
    """A uniform rigid bar along the arm axis from the joints (or the member before it):
    T = ½ ∫ ρ₁A₁ |ω × r|² ds, V = ∫ ρ₁A₁ g Y ds (seed 003 eqs. 2.3–2.4)."""
    type_name = "rigid_member"
    stage = 30
    motion_only = True
    roles = {"density": ParameterSpec("density", doc="mass density ρ₁"),
             "area": ParameterSpec("area", doc="section area A₁"),
             "length": ParameterSpec("length", "nonnegative", doc="member length L₁ (the flexible member "
                                                   "starts at this distance from the joints)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """No linear (field) model."""
        raise ValueError(f"{decl.name}: a rigid member has only a large-motion model")

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Add the member's kinetic and gravity energies; the reach moves to its end."""
        chain.add_rigid_member(sym["density"] * sym["area"], sym["length"])
