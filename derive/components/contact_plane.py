"""A smooth rigid plane the arm's tip slides on: a bilateral holonomic constraint (seed 003)."""
import sympy as sp

from .base import Component, ParameterSpec
from ..motion import axis_rotation


class ContactPlane(Component):
    """The tip stays on the plane n·r_tip + h = 0, n = R_X(α) e_Y: a horizontal plane a height h
    below the joints, tilted by α about the inertial X axis (the arm's projected axis at
    φ = 0; seed 003 eq. 2.6). The contact force is the Lagrange multiplier λ, positive when the
    plane pushes the tip (along n): M q̈ + h = Q u + Gᵀ λ, G = ∂g/∂q, g = n·r_tip + h."""
    type_name = "contact_plane"
    stage = 70
    motion_only = True
    roles = {"height": ParameterSpec("length", doc="distance h of the plane below the joints"),
             "tilt": ParameterSpec("dimensionless", "real",
                                   doc="tilt α of the plane about the inertial X axis [rad]")}
    assumptions = {"contact": (True, "the tip is held on the surface (bilateral contact, "
                                     "a DAE); false: the free arm")}
    offers = {"contact_force": "the normal contact force λ on the tip [N] (a multiplier)"}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """No linear model: a constraint of the large-motion model."""
        raise ValueError(f"{decl.name}: a contact plane has only a large-motion model")

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Add the constraint g(q) = n·r_tip + h."""
        if not chain.tip:
            raise ValueError(f"{decl.name}: a contact plane needs a flexible member's tip")
        normal = axis_rotation("x", sym["tilt"]) * sp.Matrix([0, 1, 0])
        tip = chain.tip_inertial()
        chain.constraints.append((decl.name, sp.expand((normal.T * tip)[0] + sym["height"])))

    @classmethod
    def motion_output(cls, chain, kind, decl, assumptions):
        """The contact force: the multiplier of this constraint."""
        if kind != "contact_force":
            return super().motion_output(chain, kind, decl, assumptions)
        names = [c for c, _g in chain.constraints]
        return ("multiplier", names.index(decl.name)), "force"
