"""Coulomb friction on a rigid body's axis (Craig et al. 1990, p. 15: ±0.39 in·lbf on the disk).

    T_f = −T_c sgn(θ̇)

Dry friction is not linear: it acts through an internal channel (a torque on the body,
δW = T_f δθ) closed by a :class:`~.base.Nonlinear` law in simulation only. Linear analysis
(eigenvalues, transfer functions, state space, controller design) omits it, and the metadata
says so (``nonlinear``). The runtime integrates the regularised law −T_c tanh(θ̇/v_ε) and shows
that the response converges as v_ε → 0.
"""
from .base import Component, Nonlinear, ParameterSpec


class CoulombFriction(Component):
    """Coulomb friction on a rigid coordinate: T_f = −T_c sign(q̇), regularised in simulation,
    omitted in linear analysis."""
    type_name = "coulomb_friction"
    stage = 80
    roles = {"torque": ParameterSpec("torque", doc="Coulomb friction torque T_c")}
    connections = {"on": ("hub",)}
    assumptions = {"friction": (False, "Coulomb friction T_f = -T_c sgn(theta') on the hub "
                                       "axis (simulation only; linear analysis omits it)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Register the nonlinear friction law on the coordinate (simulation only)."""
        channel, angle = system.add_axis_channel(decl.name, decl.options["on"],
                                                 ("friction_torque", "friction_angle"))
        system.nonlinear.append(Nonlinear(channel, "coulomb", sym["torque"], angle,
                                          f"Coulomb friction {sym['torque']} on the "
                                          f"{decl.options['on']} axis"))
