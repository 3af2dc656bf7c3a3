"""Dimensionless groups: a configuration may be given in them instead of physical parameters.

``driveline`` (Kural & Ozkaya, seed 001, eqs. 1–10), for rotor – torsion shaft – hub – beam –
payload, with J_B = ρA L_B³/3, M_B = ρA L_B, J_s = ρ_s I_s L_s:

    R_a = J_B/J_R,  R_b = (EI/L_B)/(G I_s/L_s),  R_c = J_B/J_s,  R_d = J_B/J_H,
    R_e = J_P/(3 J_B),  R_f = M_P/M_B,  r_bar = r/L_B.

The eigenvalue λ only depends on these, so a dimensionless set is mapped onto the normalized
physical set L_B = 1, EI = 1, ρA = 3 (J_B = 1), L_s = 1, I_s = 1:
G = 1/R_b, ρ_s = 1/R_c, J_R = 1/R_a, J_H = 1/R_d, J_P = 3R_e, M_P = 3R_f, r = r_bar.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Group:
    """A dimensionless group: its name, its expression in the physical parameters and its
    constraint."""
    name: str
    constraint: str   # positive | nonnegative
    doc: str


DRIVELINE_GROUPS = (
    Group("R_a", "positive", "J_B / J_R: beam to rotor inertia"),
    Group("R_b", "positive", "(EI/L_B) / (G I_s / L_s): beam to shaft stiffness"),
    Group("R_c", "positive", "J_B / J_s: beam to shaft inertia"),
    Group("R_d", "positive", "J_B / J_H: beam to hub inertia"),
    Group("R_e", "nonnegative", "J_P / (3 J_B): payload rotary inertia"),
    Group("R_f", "nonnegative", "M_P / M_B: payload to beam mass"),
    Group("r_bar", "nonnegative", "r / L_B: hub radius"),
)


class Driveline:
    """Physical <-> dimensionless for the rotor–shaft–hub–beam–payload chain (by roles)."""
    name = "driveline"
    groups = DRIVELINE_GROUPS

    def __init__(self, config):
        by_type = {}
        for c in config.components.values():
            by_type[c.type] = c
        need = ("rotor", "torsion_shaft", "hub", "euler_bernoulli_beam", "tip_mass")
        missing = [t for t in need if t not in by_type]
        if missing:
            raise ValueError(f"driveline groups need components of types {', '.join(missing)}")
        self.rotor, self.shaft = by_type["rotor"].params, by_type["torsion_shaft"].params
        self.hub, self.beam = by_type["hub"].params, by_type["euler_bernoulli_beam"].params
        self.tip = by_type["tip_mass"].params
        if by_type["euler_bernoulli_beam"].options.get("section") != "general":
            raise ValueError("driveline groups need a beam with section = 'general'")

    def to_physical(self, g: dict) -> dict:
        """Physical parameter values of a point given in the groups (the free scales set to 1)."""
        b, s = self.beam, self.shaft
        return {b["modulus"]: 1.0, b["second_moment"]: 1.0, b["density"]: 3.0, b["area"]: 1.0,
                b["length"]: 1.0, s["shear_modulus"]: 1.0 / g["R_b"], s["polar_moment"]: 1.0,
                s["density"]: 1.0 / g["R_c"], s["length"]: 1.0,
                self.rotor["inertia"]: 1.0 / g["R_a"], self.hub["inertia"]: 1.0 / g["R_d"],
                self.hub["radius"]: g["r_bar"], self.tip["rotary_inertia"]: 3.0 * g["R_e"],
                self.tip["mass"]: 3.0 * g["R_f"]}

    def to_groups(self, v: dict) -> dict:
        """The groups of physical parameter values."""
        b, s = self.beam, self.shaft
        rhoA = v[b["density"]] * v[b["area"]]
        EI = v[b["modulus"]] * v[b["second_moment"]]
        LB = v[b["length"]]
        JB = rhoA * LB ** 3 / 3
        Js = v[s["density"]] * v[s["polar_moment"]] * v[s["length"]]
        ks = v[s["shear_modulus"]] * v[s["polar_moment"]] / v[s["length"]]
        return {"R_a": JB / v[self.rotor["inertia"]], "R_b": (EI / LB) / ks, "R_c": JB / Js,
                "R_d": JB / v[self.hub["inertia"]],
                "R_e": v.get(self.tip["rotary_inertia"], 0.0) / (3 * JB),
                "R_f": v.get(self.tip["mass"], 0.0) / (rhoA * LB),
                "r_bar": v[self.hub["radius"]] / LB}

    @staticmethod
    def beta(g: dict) -> float:
        """β = R_b / (3 R_c): η = √β λ² relates the shaft and beam eigenvalues."""
        return g["R_b"] / (3.0 * g["R_c"])

    @staticmethod
    def sqrt_beta(g):
        """√β = √(R_b/(3 R_c)), the shaft-to-beam wavenumber scale (η = √β λ²)."""
        return math.sqrt(Driveline.beta(g))


SCALINGS = {"driveline": Driveline}
