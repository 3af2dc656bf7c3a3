"""A DC motor with its amplifier, driving a rigid body (Craig et al. 1990, App. F).

The amplifier turns the command voltage e(t) into K_a e across the armature (linear for
|e| ≤ e_max, the amplifier's range; beyond it saturates — assumption
``amplifier_saturation``, applied in simulation). The armature circuit (Kirchhoff's voltage law)
and the motor torque on the body the motor is mounted on (angle θ):

    L di/dt = −R i − K_b θ̇ + K_a e,        τ = K_t i        (App. F, p. 15)

The current is a first-order coordinate (:class:`~.base.FirstOrder`). The motor adds no
energy: it acts on the mechanics through an internal channel (the torque τ, δW = τ δθ) and
reads them through an internal output (θ, whose rate drives the back-emf). In the Laplace
domain the motor is the impedance seen by the body,

    τ = K_t (K_a E − K_b s Θ) / (L s + R),

so torque per volt K_t K_a/(L s + R) and back-emf damping K_t K_b s/(L s + R); every method
couples it to its mechanical model through those two rows.
"""

from .base import Component, FirstOrder, Input, ParameterSpec


class DcMotor(Component):
    """A DC motor with amplifier on a rigid body: L di/dt = −R i − K_b θ̇ + K_a e, torque K_t i
    (seed 000 App. F)."""
    type_name = "dc_motor"
    stage = 80
    roles = {"resistance": ParameterSpec("resistance", doc="armature resistance R"),
             "inductance": ParameterSpec("inductance", doc="armature inductance L"),
             "amplifier_gain": ParameterSpec("dimensionless", doc="amplifier gain K_a (V/V)"),
             "torque_constant": ParameterSpec("torque constant", doc="torque constant K_t"),
             "back_emf": ParameterSpec("back-emf constant", doc="back-emf constant K_b"),
             "input_limit": ParameterSpec("voltage", doc="amplifier linear range: |e| <= e_max")}
    connections = {"on": ("hub",)}
    assumptions = {"motors": (False, "DC motors with amplifiers drive the hub (voltage inputs, "
                                     "armature currents as states; App. F)"),
                   "amplifier_saturation": (True, "the amplifier saturates beyond its linear "
                                                  "range |e| <= e_max (simulation)")}
    input_kinds = {"voltage": "the amplifier's command voltage e(t)"}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """Add the armature current as a first-order coordinate coupled through internal channels."""
        channel, angle = system.add_axis_channel(decl.name, decl.options["on"],
                                                 ("motor_torque", "motor_angle"))
        system.first_order.append(FirstOrder(
            f"i_{decl.name}", sym["inductance"], sym["resistance"],
            rate={angle: sym["back_emf"]}, drive={}, force={channel: sym["torque_constant"]}))
        system.ports[decl.name] = {"motor": system.first_order[-1],
                                   "gain": sym["amplifier_gain"], "limit": sym["input_limit"],
                                   "saturates": assumptions.get("amplifier_saturation", True)}

    @classmethod
    def input(cls, system, kind, decl, assumptions, symbol):
        """The amplifier's input voltage e."""
        if kind != "voltage":
            return super().input(system, kind, decl, assumptions, symbol)
        port = system.ports[decl.name]
        name = symbol.func.__name__
        port["motor"].drive[name] = port["gain"]
        if port["saturates"]:
            system.limits[name] = port["limit"]
        return Input(kind, symbol, {}, "voltage")
