"""A rigid body at the beam tip: payload or tip mass (seed 000 App. E, seed 001)."""
import sympy as sp

from .base import Component, ParameterSpec, t, x


class TipMass(Component):
    """T = ½ M ẏ(L)² + ½ J_t (θ̇ + ẇ'(L))², attached to the tip of the beam (or, for a rigid
    or lumped arm, to its end)."""
    type_name = "tip_mass"
    stage = 60
    roles = {"mass": ParameterSpec("mass", "nonnegative", doc="tip mass M_tip"),
             "rotary_inertia": ParameterSpec("inertia", "nonnegative",
                                              doc="tip body inertia J_tip about its centre")}
    assumptions = {"tip_mass": (False, "a rigid tip body of mass M_tip and rotary inertia "
                                       "J_tip at x = L")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add T = ½ M ẏ(L)² + ½ J_t (θ̇ + ẇ'(L))² at the tip of the beam (or the rigid body it
        rides)."""
        M, J = sym["mass"], sym["rotary_inertia"]
        beams = [p for p in system.ports.values() if "field" in p and p["field"].order == 4]
        if beams:
            beam = beams[0]["field"]
            omega_tip = sp.diff(beam.frame[0], t) + sp.diff(beam.func, x, t)
            # x-jet of w: the variational engine evaluates point terms at the beam tip
            beam.point_T["tip"] += M * beam.absolute_velocity() ** 2 / 2 + J * omega_tip ** 2 / 2
            return
        ends = [p for p in system.ports.values() if "tip_velocity" in p]
        if not ends:
            raise ValueError(f"{decl.name}: a tip mass needs a beam or an arm to sit on")
        end = ends[-1]
        system.discrete_T += (M * end["tip_velocity"] ** 2 / 2
                              + J * sp.diff(end["tip_angle"], t) ** 2 / 2)
