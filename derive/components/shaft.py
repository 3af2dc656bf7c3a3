"""A uniform torsion shaft (wave equation) joining two rigid bodies (Kural & Ozkaya, seed 001)."""
import sympy as sp

from .base import Component, Field, ParameterSpec, t, x


class TorsionShaft(Component):
    """T = ½ ∫ ρ_s I_s φ̇² dx, V = ½ ∫ G I_s φ'² dx; φ(0) ≡ root body, φ(L_s) ≡ tip body.

    ``rigid_shaft``: root and tip bodies turn together and the shaft adds ρ_s I_s L_s;
    ``lumped_shaft``: a spring G I_s/L_s with the shaft inertia at the root end (Table 1)."""
    type_name = "torsion_shaft"
    stage = 30
    roles = {"shear_modulus": ParameterSpec("modulus", doc="shear modulus G"),
             "polar_moment": ParameterSpec("second moment", doc="polar area moment I_s"),
             "density": ParameterSpec("density", doc="mass density ρ_s"),
             "length": ParameterSpec("length", doc="shaft length L_s")}
    connections = ("root", "tip")
    assumptions = {
        "rigid_shaft": (False, "the shaft does not twist: rotor, shaft and hub turn together"),
        "lumped_shaft": (False, "the shaft is a torsion spring G I_s/L_s with its inertia at "
                                "the rotor end (the discrete model of Table 1)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add the shaft: a torsion field φ(x, t) between root and tip bodies (T = ½∫ρI φ̇², V =
        ½∫GI φ'²), or its rigid / lumped form."""
        GI = sym["shear_modulus"] * sym["polar_moment"]
        rhoI = sym["density"] * sym["polar_moment"]
        root = system.coordinate_of[decl.options["root"]]
        tip = system.coordinate_of[decl.options["tip"]]
        if assumptions.get("rigid_shaft"):
            system.discrete_T += rhoI * sym["length"] * sp.diff(tip, t) ** 2 / 2
            system.aliases[root] = tip
            return
        if assumptions.get("lumped_shaft"):
            system.discrete_T += rhoI * sym["length"] * sp.diff(root, t) ** 2 / 2
            system.discrete_V += GI / sym["length"] * (tip - root) ** 2 / 2
            return
        phi = sp.Function("phi", real=True)(x, t)
        shaft = Field("phi", phi, sym["length"], 2, decl.name, rigid_value=1)
        shaft.density_T = rhoI * sp.diff(phi, t) ** 2 / 2
        shaft.density_V = GI * sp.diff(phi, x) ** 2 / 2
        system.fields.append(shaft)
        system.identified[root] = (shaft, "root")
        system.identified[tip] = (shaft, "tip")
