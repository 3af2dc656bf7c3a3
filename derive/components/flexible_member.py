"""The flexible member of an arm's last link, bending in two directions (seed 003 § 2)."""
from .base import Component, ParameterSpec
from ..families import FAMILIES

FAMILY_NAMES = tuple(f for f in FAMILIES)


class FlexibleMember(Component):
    """An inextensible Euler–Bernoulli member along the arm axis, clamped to what precedes it,
    bending by v (body y, stiffness E I_z) and w (body z, E I_y); large joint motion, second
    order in the deflection (:mod:`derive.motion`): T = ½ ∫ ρA |ṙ + ω × r|² dx,
    V = ∫ ρA g Y dx + ½ ∫ (E I_z v''² + E I_y w''²) dx, r = (s + u, v, w),
    u = −½ ∫₀ˣ (v'² + w'²) (seed 003 eqs. 2.3–2.4, 2.16–2.17; shear and rotary inertia
    neglected as there).

    Galerkin functions per direction (``functions_v``, ``functions_w``: the family the
    runtime uses unless told otherwise; :mod:`derive.families`); ``axial_force`` off drops the
    foreshortening (no centrifugal, gravity or contact-force stiffening: the first-order
    model)."""
    type_name = "flexible_member"
    stage = 40
    motion_only = True
    roles = {"modulus": ParameterSpec("modulus", doc="Young's modulus E"),
             "density": ParameterSpec("density", doc="mass density ρ"),
             "area": ParameterSpec("area", doc="section area A"),
             "second_moment_v": ParameterSpec("second moment", doc="I_z: bending v (vertical)"),
             "second_moment_w": ParameterSpec("second moment",
                                              doc="I_y: bending w (horizontal)"),
             "length": ParameterSpec("length", doc="member length L"),
             "weight_v": ParameterSpec("dimensionless", "nonnegative",
                                       doc="η of the weighted family in v (0: clamped–free, "
                                           "1: clamped–hinged)"),
             "weight_w": ParameterSpec("dimensionless", "nonnegative",
                                       doc="η of the weighted family in w")}
    options = {"functions_v": ("clamped_free", FAMILY_NAMES),
               "functions_w": ("clamped_free", FAMILY_NAMES),
               "loaded_end_v": ("hinged", ("free", "hinged")),
               "loaded_end_w": ("free", ("free", "hinged"))}
    assumptions = {"axial_force": (True, "second-order beam theory: the foreshortening of the "
                                         "axis (centrifugal, gravity and contact-force "
                                         "effects on bending); false: first-order kinematics")}
    offers = {"tip_deflection_v": "v(L, t): tip deflection along the body y axis [m]",
              "tip_deflection_w": "w(L, t): tip deflection along the body z axis [m]"}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """No linear field model: see ``euler_bernoulli_beam`` for that."""
        raise ValueError(f"{decl.name}: a flexible member has only a large-motion model")

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Add the member's modal coordinates and energies."""
        E = sym["modulus"]
        opts = decl.options
        families = {d: {"family": opts[f"functions_{d}"], "weight": decl.params[f"weight_{d}"],
                        "loaded_end": opts[f"loaded_end_{d}"]} for d in "vw"}
        chain.add_flexible_member(
            decl.name, sym["density"] * sym["area"], sym["length"],
            {"v": E * sym["second_moment_v"], "w": E * sym["second_moment_w"]},
            chain.functions, families, bool(assumptions.get("axial_force", True)))

    @classmethod
    def motion_output(cls, chain, kind, decl, assumptions):
        """The tip deflections v(L), w(L)."""
        if kind in ("tip_deflection_v", "tip_deflection_w"):
            return chain.tip["deflection"][kind[-1]], "length"
        return super().motion_output(chain, kind, decl, assumptions)
