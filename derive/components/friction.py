"""Coulomb friction on a rigid body's axis (Craig et al. 1990, p. 15: ±0.39 in·lbf on the disk).

    T_f = −T_c sgn(θ̇)

Dry friction is not linear: it acts through an internal channel (a torque on the body,
δW = T_f δθ) closed by a :class:`~.base.Nonlinear` law in simulation only. Linear analysis
(eigenvalues, transfer functions, state space, controller design) omits it, and the metadata
says so (``nonlinear``). The runtime integrates the regularised law −T_c tanh(θ̇/v_ε) and shows
that the response converges as v_ε → 0.
"""
import sympy as sp

from .base import Component, Input, Nonlinear, Output, ParameterSpec, t


class CoulombFriction(Component):
    type_name = "coulomb_friction"
    stage = 80
    roles = {"torque": ParameterSpec("torque", doc="Coulomb friction torque T_c")}
    connections = {"on": ("hub",)}
    assumptions = {"friction": (False, "Coulomb friction T_f = -T_c sgn(theta') on the hub "
                                       "axis (simulation only; linear analysis omits it)")}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        theta = system.coordinate_of.get(decl.options["on"])
        if theta is None:
            raise ValueError(f"{decl.name}: friction needs its hub's coordinate")
        channel, angle = f"{decl.name}_torque", f"{decl.name}_angle"
        system.owner.update({channel: decl.name, angle: decl.name})
        system.channels[channel] = Input("friction_torque", sp.Function(channel, real=True)(t),
                                         {theta: 1}, "torque")
        system.internal_outputs[angle] = Output("friction_angle", theta, "angle")
        system.nonlinear.append(Nonlinear(channel, "coulomb", sym["torque"], angle,
                                          f"Coulomb friction {sym['torque']} on the "
                                          f"{decl.options['on']} axis"))
