"""A rigid body at the beam tip: payload or tip mass (seed 000 App. E, seed 001)."""
import sympy as sp

from ..axial import dead_load, geometric_stiffness, rotating_kinetic
from .base import Component, ParameterSpec, t, x


class TipMass(Component):
    """T = ½ M ẏ(L)² + ½ J_t (θ̇ + ẇ'(L))², attached to the tip of the beam (or, for a rigid
    or lumped arm, to its end).

    On a beam under ``centrifugal_stiffening`` (or bending ``flapwise``) the mass term is the
    second-order kinetic energy in the rotating frame (:func:`derive.axial.rotating_kinetic`):
    in-plane it softens the tip by −½ M Ω² w(L)², and its centrifugal force M Ω² (R + L) is an
    axial tip load on the beam, ½ M Ω² (R + L) ∫ w'² dx. Flapwise the body turns about the
    hub axis with θ̇ and about its own axis with ẇ'(L): ½ J_t (θ̇² + ẇ'(L)²) (a symmetric body:
    no centrifugal moment)."""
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
            port = beams[0]
            beam = port["field"]
            if port.get("gravity") is not None:     # its weight pulls on the beam's tip
                beam.density_V2 += geometric_stiffness(M * port["gravity"], beam.func)
                beam.point_V1["tip"] += dead_load(M * port["gravity_transverse"],
                                                  beam.frame_displacement(x) + beam.func)
            if port.get("spin") is not None or port.get("flapwise"):
                cls._on_rotating_beam(beam, port, M, J)
                return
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

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Large motion: a point mass at the flexible member's tip (its rotary inertia J_tip is
        left out of the large-motion model)."""
        if not chain.tip:
            raise ValueError(f"{decl.name}: a tip mass needs a flexible member to sit on")
        chain.add_point_mass(sym["mass"])

    @classmethod
    def _on_rotating_beam(cls, beam, port, M, J):
        theta, offset = port["hub"]
        T2, V_dyn, load = rotating_kinetic(M, offset + x, beam.func, theta, port["spin"] or 0,
                                           port["flapwise"])
        slope_rate = sp.diff(beam.func, x, t)
        if port["flapwise"]:
            T2 += J * (sp.diff(theta, t) ** 2 + slope_rate ** 2) / 2
        else:
            T2 += J * (sp.diff(theta, t) + slope_rate) ** 2 / 2
        beam.point_T["tip"] += T2
        beam.point_V["tip"] += V_dyn
        if port["foreshortening"]:
            beam.density_V2 += geometric_stiffness(load.subs(x, beam.length), beam.func)
