"""A revolute joint of a robot arm, turning everything beyond it (seed 003, Hu & Ulsoy 1994)."""
from .base import Component, ParameterSpec
from ..motion import MotionInput


class RevoluteJoint(Component):
    """A joint angle q about the body axis ``axis`` (``vertical``: the inertial Y axis, for a
    first joint; ``horizontal``: the body z axis, an elevation joint): the body frame turns by
    R ← R·R_axis(q), ω ← R_axisᵀ ω + q̇ e_axis, and T gains ½ J q̇² of the body the joint turns
    alone (a robot's base, J_b of seed 003 eq. 2.4).

    ``prescribed_joints``: the joint angle is not an unknown but moves as given — for the
    linearisation about steady rotation, the joint with a rate ``rate`` turns steadily at it
    and the others stay at their ``initial`` angles (the hub of a rotating-cantilever test)."""
    type_name = "revolute_joint"
    stage = 10
    motion_only = True
    roles = {"inertia": ParameterSpec("inertia", "nonnegative",
                                      doc="inertia J of the body the joint alone turns"),
             "initial": ParameterSpec("dimensionless", "real", doc="initial angle q(0) [rad]"),
             "rate": ParameterSpec("angular velocity", "real",
                                   doc="steady rate Ω of the joint for prescribed_joints [rad/s]")}
    options = {"axis": ("vertical", ("vertical", "horizontal"))}
    assumptions = {"prescribed_joints": (False, "the joints move as prescribed (a steady rate "
                                                "Omega about the joint that has one, the others "
                                                "held) instead of being driven by torques")}
    offers = {"joint_angle": "the joint angle q(t) [rad]"}
    input_kinds = {"torque": "a torque about the joint axis (δW = u δq)"}

    @classmethod
    def contribute(cls, system, sym, assumptions, decl):
        """No linear (field) model: a joint of the large-motion model only."""
        raise ValueError(f"{decl.name}: a revolute joint has only a large-motion model")

    @classmethod
    def contribute_motion(cls, chain, sym, assumptions, decl):
        """Add the joint angle, turn the body frame, add ½ J q̇²."""
        axis = "y" if decl.options.get("axis", "vertical") == "vertical" else "z"
        name = f"{decl.name}"
        chain.add_joint(name, decl.name, axis, sym["inertia"])
        coord = chain.coordinate(name)
        coord.initial = decl.params["initial"]
        coord.rate = decl.params["rate"]
        if assumptions.get("prescribed_joints"):
            chain.prescribed[name] = coord.rate

    @classmethod
    def motion_output(cls, chain, kind, decl, assumptions):
        """The joint angle."""
        if kind != "joint_angle":
            return super().motion_output(chain, kind, decl, assumptions)
        return chain.coordinate(chain.joint_of[decl.name]).q, "angle"

    @classmethod
    def motion_input(cls, chain, kind, decl, assumptions):
        """A joint torque."""
        if kind != "torque":
            return super().motion_input(chain, kind, decl, assumptions)
        return MotionInput(kind, {chain.joint_of[decl.name]: 1}, "torque")
