"""Uniform Euler–Bernoulli beam clamped to the rim of a rotating hub (seeds 000, 001), with
the second-order (axial-force) effects of :mod:`derive.axial` as assumptions."""
import sympy as sp

from ..axial import axial_force, dead_load, geometric_stiffness, rotating_kinetic
from .base import Component, Field, Input, Output, ParameterSpec, t, x


def hub_frame(system):
    """(θ, R) of the body the beam is clamped to: the one component that offers a frame."""
    frames = [p["frame"] for p in system.ports.values() if "frame" in p]
    if len(frames) != 1:
        raise ValueError("a beam needs exactly one hub to be clamped to")
    return frames[0]


class EulerBernoulliBeam(Component):
    """y(x, t) = (R + x) θ(t) + w(x, t) in the hub frame, small deflection:

        T = ½ ∫₀ᴸ ρA ẏ² dx,   V = ½ ∫₀ᴸ EI w''² dx,   w(0) = w'(0) = 0 (clamped).

    ``rigid_beam``: w ≡ 0, the beam adds ½ ∫ρA((R + x)θ̇)² dx to the hub (seed 001 eq. 14);
    ``lumped_beam``: replaced by its rigid-link components (Sheth & Craig's lumped model).

    Second-order theory (:mod:`derive.axial`), any combination:

    - ``centrifugal_stiffening``: the hub turns steadily at Ω (parameter role ``rate``) and θ
      is the small motion about that rotation; T is the second-order kinetic energy in the
      rotating frame, so V gains ½ ∫ N(x) w'² dx with N(x) = ρAΩ² ∫ₓᴸ (R + s) ds (+ the tip
      body's M Ω² (R + L)) and, bending in the plane of rotation, −½ ∫ ρAΩ² w² dx:
      EI w'''' − (N w')' − ρAΩ² w + ρA ÿ = 0 (in-plane; flapwise without −ρAΩ² w);
    - ``flapwise``: the beam bends out of the plane of rotation: y = w (the hub angle does not
      move it), T = ½ ∫ ρA (ẇ² + (R + x)² θ̇²) dx;
    - ``end_load``: a dead axial force N at the tip (role ``end_load``, compression positive):
      V gains −½ ∫ N w'² dx, EI w'''' + N w'' + ρA ẅ = 0, EI w'''(L) = −N w'(L);
    - ``pinned_tip``: a hinge at the tip, w(L) = 0 and w''(L) = 0 (with an end load the
      clamped–hinged column, buckling at NL²/EI = 20.19);
    - ``gravity``: the gravity vector in the plane of bending, g along the axis (role
      ``gravity``, root → tip positive) and g_n along the deflection (role
      ``gravity_transverse``, the direction of +w). The axial part: the weight's axial force
      N(x) = ρAg(L − x) (+ M g of a tip mass) in ½ ∫ N w'² dx; a standing cantilever (g < 0)
      buckles under its own weight at ρA|g|L³/EI = 7.837 (Greenhill). The transverse part is a
      dead load, the linear potential V₁ = −∫₀ᴸ ρA g_n y dx (− M g_n y(L) of a tip mass): it
      adds the load q = ρA g_n to the field equation, EI w'''' − (N w')' = q in the statics, whose
      cantilever solution (N = 0) is w(x) = q x²(6L² − 4Lx + x²)/(24EI) + P x²(3L − x)/(6EI),
      P = M g_n (Timoshenko & Gere, *Mechanics of Materials*, App. G). With
      ``centrifugal_stiffening`` gravity is constant in the rotating frame only along the hub
      axis: flapwise bending, g = 0 (in-plane it is refused)."""
    type_name = "euler_bernoulli_beam"
    stage = 20
    roles = {"modulus": ParameterSpec("modulus", doc="Young's modulus E"),
             "density": ParameterSpec("density", doc="mass density ρ"),
             "diameter": ParameterSpec("length", doc="round section diameter d"),
             "area": ParameterSpec("area", doc="section area A (general section)"),
             "second_moment": ParameterSpec("second moment", doc="area moment I (general)"),
             "length": ParameterSpec("length", doc="beam length L"),
             "rate": ParameterSpec("angular velocity", "nonnegative",
                                   doc="steady hub rate Ω (centrifugal stiffening)"),
             "end_load": ParameterSpec("force", "real",
                                       doc="axial tip force N, compression positive"),
             "gravity": ParameterSpec("acceleration", "real",
                                      doc="gravity along the beam axis, root to tip (positive: "
                                          "the beam hangs, in tension)"),
             "gravity_transverse": ParameterSpec("acceleration", "real",
                                                 doc="gravity along the deflection +w (the "
                                                     "weight sags the beam)")}
    options = {"section": ("round", ("round", "general"))}
    assumptions = {
        "rigid_beam": (False, "the beam does not bend: it adds its rigid inertia to the hub"),
        "lumped_beam": (False, "the beam is a chain of rigid links joined by torsion springs "
                               "(the rigid_link components; Sheth & Craig's lumped model)"),
        "centrifugal_stiffening": (False, "the hub turns steadily at the rate Omega: the "
                                          "centrifugal axial force stiffens the beam (and, in "
                                          "the plane of rotation, softens it by rho*A*Omega^2)"),
        "flapwise": (False, "the beam bends out of the plane of rotation (flapwise) instead "
                            "of in it"),
        "end_load": (False, "a dead axial force N at the tip (compression positive)"),
        "gravity": (False, "gravity g along the beam axis (root to tip positive) and g_n "
                           "along the deflection: the axial force N(x) = rho*A*g*(L - x) "
                           "(+ M_tip*g) stiffens (g > 0) or softens the beam, the transverse "
                           "weight rho*A*g_n (+ M_tip*g_n at the tip) sags it (flexsym static)"),
        "pinned_tip": (False, "the tip is hinged (w(L) = 0, free slope) instead of free"),
        "first_order_kinematics": (False, "with centrifugal_stiffening: drop the axial "
                                          "foreshortening (no geometric stiffness, softening "
                                          "kept): the conventional linear model that diverges "
                                          "in a fast spin-up (Kane, Ryan & Banerjee 1987)")}
    offers = {"position": "y(a, t) at x = a (an output with at = a/L)",
              "deflection": "w(a, t) at x = a (an output with at = a/L)",
              "tip_position": "y(L, t) = (R + L) θ + w(L, t), inertial tip displacement",
              "tip_deflection": "w(L, t), elastic tip deflection in the hub frame"}
    input_kinds = {"force": "a transverse force at the tip, fixed in direction (a thruster): "
                            "δW = u δy(L) = u ((R + L) δθ + δw(L))"}

    @classmethod
    def parameter_roles(cls, assumptions, options):
        """The beam's parameter roles under the assumptions (section, rate, end load, gravity)."""
        if assumptions.get("lumped_beam"):
            return []                     # replaced by its rigid_link components
        if options.get("section", "round") == "round":
            roles = ["modulus", "density", "diameter", "length"]
        else:
            roles = ["modulus", "density", "area", "second_moment", "length"]
        if assumptions.get("rigid_beam"):
            return roles
        return (roles + ["rate"] * bool(assumptions.get("centrifugal_stiffening"))
                + ["end_load"] * bool(assumptions.get("end_load"))
                + ["gravity", "gravity_transverse"] * bool(assumptions.get("gravity")))

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add the beam field (energies, clamped root, frame) and its axial-force energies when
        assumed."""
        if assumptions.get("lumped_beam"):
            return
        if decl.options.get("section", "round") == "round":
            d = sym["diameter"]
            area, second_moment = sp.pi * d ** 2 / 4, sp.pi * d ** 4 / 64
        else:
            area, second_moment = sym["area"], sym["second_moment"]
        rhoA = sym["density"] * area
        EI = sym["modulus"] * second_moment
        theta, offset = hub_frame(system)
        L = sym["length"]
        if assumptions.get("rigid_beam"):
            system.discrete_T += sp.integrate(rhoA * ((offset + x) * sp.diff(theta, t)) ** 2 / 2,
                                              (x, 0, L))
            system.ports[decl.name] = {"tip": (offset + L) * theta, "tip_angle": theta,
                                       "tip_velocity": (offset + L) * sp.diff(theta, t)}
            return
        w = sp.Function("w", real=True)(x, t)
        flapwise = bool(assumptions.get("flapwise"))
        beam = Field("w", w, L, 4, decl.name, clamped_root=True,
                     frame=None if flapwise else (theta, offset))
        beam.pinned_tip = bool(assumptions.get("pinned_tip"))
        beam.density_V = EI * sp.diff(w, x, 2) ** 2 / 2
        spin = sym["rate"] if assumptions.get("centrifugal_stiffening") else None
        if spin is None and not flapwise:
            beam.density_T = rhoA * beam.absolute_velocity() ** 2 / 2
        else:
            cls._rotating_frame(beam, (theta, offset), rhoA, spin, flapwise, assumptions)
        if assumptions.get("end_load"):
            beam.density_V2 += geometric_stiffness(-sym["end_load"], w)
        gravity = sym["gravity"] if assumptions.get("gravity") else None
        sag = sym["gravity_transverse"] if assumptions.get("gravity") else None
        if gravity is not None:      # axial weight ρA g on the foreshortening
            if spin is not None and not flapwise:
                raise ValueError("gravity with centrifugal_stiffening: in the plane of rotation "
                                 "the weight turns with the frame (no steady load); bend "
                                 "flapwise (gravity along the hub axis)")
            beam.density_V2 += geometric_stiffness(axial_force(rhoA * gravity, 0, L), w)
            beam.density_V1 += dead_load(rhoA * sag, beam.frame_displacement(x) + w)
        system.fields.append(beam)
        system.ports[decl.name] = {"field": beam, "spin": spin, "flapwise": flapwise,
                                   "gravity": gravity, "gravity_transverse": sag,
                                   "foreshortening": not assumptions.get(
                                       "first_order_kinematics"),
                                   "hub": (theta, offset), "section": (EI, rhoA, L),
                                   "axial": {"rate": decl.params.get("rate"),
                                             "end_load": decl.params.get("end_load"),
                                             "gravity": decl.params.get("gravity"),
                                             "gravity_transverse": decl.params.get(
                                                 "gravity_transverse"),
                                             "radius": str(offset) if offset != 0 else None}}

    @classmethod
    def _rotating_frame(cls, beam, hub, rhoA, spin, flapwise, assumptions):
        """T, V of the beam in a frame turning at Ω + θ̇ (:func:`derive.axial.rotating_kinetic`):
        the velocity-quadratic T₂, the dynamic potential (in-plane softening) and, unless
        ``first_order_kinematics``, the geometric stiffness of the centrifugal force N(x)."""
        w, L = beam.func, beam.length
        theta, offset = hub
        T2, V_dyn, load = rotating_kinetic(rhoA, offset + x, w, theta, spin or 0, flapwise)
        if not flapwise:     # T₂ is the first-order model's ½ρAẏ²: keep its printed form
            linear = rhoA * beam.absolute_velocity() ** 2 / 2
            if sp.expand(T2 - linear) != 0:
                raise ValueError("rotating-frame kinetic energy differs from ½ρAẏ²")
            T2 = linear
        beam.density_T = T2
        beam.density_V2 += V_dyn
        if not assumptions.get("first_order_kinematics"):
            beam.density_V2 += geometric_stiffness(axial_force(load, 0, L), w)

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Large motion (:mod:`derive.motion`): the beam as a flexible member bending in one
        direction — in the plane of rotation (body z) or, ``flapwise``, out of it (body y) —
        with cantilever functions (clamped–hinged with ``pinned_tip``); the foreshortening is
        kept under ``centrifugal_stiffening`` unless ``first_order_kinematics``."""
        if assumptions.get("rigid_beam") or assumptions.get("lumped_beam") or decl.options.get(
                "section", "round") == "round":
            raise ValueError(f"{decl.name}: the large-motion model needs a flexible beam of "
                             "general section")
        family = "clamped_hinged" if assumptions.get("pinned_tip") else "clamped_free"
        d = "v" if assumptions.get("flapwise") else "w"
        keep = bool(assumptions.get("centrifugal_stiffening")) and not assumptions.get(
            "first_order_kinematics")
        chain.add_flexible_member(
            decl.name, sym["density"] * sym["area"], sym["length"],
            {d: sym["modulus"] * sym["second_moment"]}, chain.functions,
            {d: {"family": family, "weight": None, "loaded_end": "free"}}, keep)

    @classmethod
    def motion_output(cls, chain, kind, decl, assumptions):
        """The tip deflection (body frame) and the tip position (R + L)θ + w(L) (large
        motion)."""
        d = "v" if assumptions.get("flapwise") else "w"
        if kind == "tip_deflection":
            return chain.tip["deflection"][d], "length"
        if kind == "tip_position" and d == "v":        # flapwise: y = w (as the linear model)
            return chain.tip["deflection"][d], "length"
        if kind == "tip_position" and "theta" in chain.joint_of.values():
            return (chain.reach * chain.coordinate("theta").q
                    + chain.tip["deflection"][d]), "length"
        return super().motion_output(chain, kind, decl, assumptions)

    @classmethod
    def output(cls, system, kind, decl, assumptions):
        """Tip or interior position/deflection of the beam."""
        if kind == "tip_deflection":
            port = system.ports.get(decl.name, {})
            if "field" not in port:
                raise ValueError(f"{decl.name}: a rigid or lumped beam has no deflection")
            return Output(kind, port["field"].at("tip"), "length")
        if kind != "tip_position":
            return super().output(system, kind, decl, assumptions)
        port = system.ports.get(decl.name) or system.ports.get("link_end")
        if port is None:
            raise ValueError(f"{decl.name}: no tip to read")
        if "field" in port:
            beam = port["field"]      # flapwise: y = w (the frame does not move it)
            return Output(kind, beam.frame_displacement(beam.length) + beam.at("tip"), "length")
        return Output(kind, port["tip"], "length")

    @classmethod
    def output_at(cls, system, kind, decl, assumptions, fraction):
        """A sensor at x = a·L: ``position`` y(a) = (R + a)θ + w(a), ``deflection`` w(a)."""
        port = system.ports.get(decl.name, {})
        if "field" not in port:
            raise ValueError(f"{decl.name}: a rigid or lumped beam has no interior sensor")
        beam = port["field"]
        w = beam.at_point(fraction)
        if kind == "deflection":
            return Output(kind, w, "length")
        if kind == "position":
            at = sp.Rational(str(fraction)) * beam.length
            return Output(kind, beam.frame_displacement(at) + w, "length")
        raise ValueError(f"{decl.name}: at an interior point the beam offers position or "
                         f"deflection, not {kind!r}")

    @classmethod
    def input(cls, system, kind, decl, assumptions, symbol):
        """A transverse tip force (δW = u δy(L))."""
        if kind != "force":
            return super().input(system, kind, decl, assumptions, symbol)
        port = system.ports.get(decl.name, {})
        if "field" not in port:
            raise ValueError(f"{decl.name}: a tip force needs the flexible beam")
        beam = port["field"]
        if beam.frame is None:    # flapwise: a force normal to the plane of rotation
            return Input(kind, symbol, {beam.at("tip"): 1}, "force")
        theta, offset = beam.frame
        return Input(kind, symbol, {theta: offset + beam.length, beam.at("tip"): 1}, "force")
