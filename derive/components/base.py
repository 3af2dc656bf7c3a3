"""What every component builds on: the Lagrangian under assembly, its fields, ports and outputs.

A configuration is a set of components. Each one owns its parameters (with the physical kind
and sign they must have), the assumptions that change it, and what it adds to the system:

    T − V = Σ_fields [∫ ℓ dx + point terms at the field's ends] + discrete terms,
    δW    = Σ_inputs u_j · δ(target_j),

plus the outputs it offers, each a *linear expression of point quantities*: rigid coordinates
q(t) and field end values ∂ᵏf/∂xᵏ(end, t) written as boundary functions ``w_x(L, t)``.
Every method (exact, assumed modes, system modes, FEM, lumped) reads outputs and inputs through
that one definition, so they cannot disagree.
"""
from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import sympy as sp

x, t = sp.symbols("x t", real=True)


@dataclass(frozen=True)
class ParameterSpec:
    """A parameter role: its physical kind (checked against its unit) and its sign."""
    kind: str                      # modulus, density, length, area, inertia, mass, ...
    constraint: str = "positive"   # positive | nonnegative
    doc: str = ""


def boundary_function(k: int, name: str = "w"):
    """The sympy function standing for ∂ᵏf/∂xᵏ at an end: w, w_x, w_xx, ..., phi_x, ..."""
    return sp.Function(name if k == 0 else name + "_" + "x" * k, real=True)


def rotation(name):
    """A rigid coordinate q(t)."""
    return sp.Function(name, real=True)(t)


@dataclass
class Field:
    """A 1-D continuum on 0 ≤ x ≤ L: its unknown, energy densities and end bodies."""
    name: str
    func: sp.Expr                 # f(x, t)
    length: sp.Symbol
    order: int                    # 4: bending (Euler–Bernoulli), 2: wave (torsion)
    component: str
    density_T: sp.Expr = sp.Integer(0)
    density_V: sp.Expr = sp.Integer(0)
    # second-order (axial-force) potential: part of V, kept apart so that the Ritz matrices of
    # a model without it are printed exactly as before (K = K₁ + K₂, each integrated alone)
    density_V2: sp.Expr = sp.Integer(0)
    # linear potential (a dead load such as the weight, V₁ = −∫ q y dx): no part of the
    # equations' homogeneous operator, it gives the load vector F = −∂V₁/∂q of the statics
    density_V1: sp.Expr = sp.Integer(0)
    point_V1: dict = dc_field(default_factory=lambda: {"root": sp.Integer(0),
                                                        "tip": sp.Integer(0)})
    point_T: dict = dc_field(default_factory=lambda: {"root": sp.Integer(0),
                                                       "tip": sp.Integer(0)})
    point_V: dict = dc_field(default_factory=lambda: {"root": sp.Integer(0),
                                                       "tip": sp.Integer(0)})
    clamped_root: bool = False
    pinned_tip: bool = False      # f(L) = 0 (a hinge), f_x(L) free
    frame: tuple = None           # (coordinate q, offset R): y = (R + x) q + w
    rigid_value: int = 0          # f in the rigid-body mode at unit rate (0: rides its frame)

    def end(self, which):
        """The x of an end (``root``: 0, ``tip``: the length)."""
        return 0 if which == "root" else self.length

    def frame_displacement(self, at=x):
        """The rigid displacement of the frame the field rides (e.g. (R + x) θ)."""
        if self.frame is None:
            return sp.Integer(0)
        q, offset = self.frame
        return (offset + at) * q

    def absolute_velocity(self):
        """ẏ(x, t) = (R + x) θ̇ + ẇ (x-jet of the field)."""
        return sp.diff(self.frame_displacement(x), t) + sp.diff(self.func, t)

    def at(self, which, k=0):
        """The point quantity ∂ᵏf/∂xᵏ at an end, as a boundary function of (end, t)."""
        return boundary_function(k, self.name)(self.end(which), t)

    def at_point(self, fraction, k=0):
        """∂ᵏf/∂xᵏ at the interior point x = fraction·L (an exact rational fraction)."""
        return boundary_function(k, self.name)(sp.Rational(str(fraction)) * self.length, t)

    @property
    def end_quantities(self) -> int:
        """How many end values a body can attach to: f and f_x (beam), f (shaft)."""
        return self.order // 2


@dataclass
class Output:
    """y = expr, linear in point quantities; ``unit``: a quantity kind (angle, length)."""
    kind: str
    expr: sp.Expr
    unit: str


@dataclass
class Input:
    """δW = u · Σ coefficient · δ(point quantity): a generalized force and where it works.

    ``prescribes``: a rigid coordinate q whose motion is given instead (u = q̈, the prescribed
    acceleration; ``work`` is then empty): q leaves the unknowns and its own equation is
    replaced by q̈ = u (every method; see :mod:`derive.variational`)."""
    kind: str
    symbol: sp.Expr               # u(t)
    work: dict                    # point quantity -> coefficient (δW / u)
    unit: str
    prescribes: sp.Expr = None


@dataclass
class FirstOrder:
    """A first-order coordinate c(t) (an armature current) beside the second-order mechanics:

        L ċ + R c + Σ_o b_o d/dt y_o = Σ_j g_j u_j,        Q_k = Σ (force_k) c

    ``rate``: internal output name -> b_o (the back-emf reads the rate of a point quantity),
    ``drive``: input name -> g_j (amplifier gain on a voltage input), ``force``: internal
    channel name -> coefficient of c in the generalized force that channel applies (torque
    constant). Channels and internal outputs are ordinary inputs/outputs of the mechanical
    model (every method reads them through the same rows), hidden from the user's view."""
    name: str
    inductance: sp.Expr
    resistance: sp.Expr
    rate: dict
    drive: dict
    force: dict


@dataclass
class Nonlinear:
    """A nonlinear law closing an internal channel on the rate of an internal output, used in
    simulation only (linear analysis omits it): ``law`` "coulomb": u = −level · sgn(ẏ)."""
    channel: str
    law: str
    level: sp.Expr
    rate: str
    doc: str


@dataclass
class System:
    """The Lagrangian of a configuration, assembled from its components."""
    fields: list = dc_field(default_factory=list)
    coords: list = dc_field(default_factory=list)
    rigid_rate: dict = dc_field(default_factory=dict)      # q -> value in the rigid mode
    coordinate_of: dict = dc_field(default_factory=dict)   # component name -> coordinate
    ports: dict = dc_field(default_factory=dict)           # component name -> port data
    discrete_T: sp.Expr = sp.Integer(0)
    discrete_V: sp.Expr = sp.Integer(0)
    discrete_V1: sp.Expr = sp.Integer(0)                   # linear potential (dead loads)
    inputs: dict = dc_field(default_factory=dict)          # name -> Input
    outputs: dict = dc_field(default_factory=dict)         # name -> Output
    identified: dict = dc_field(default_factory=dict)      # coordinate -> (Field, "root"|"tip")
    symbols: dict = dc_field(default_factory=dict)         # parameter name -> Symbol
    aliases: dict = dc_field(default_factory=dict)         # coordinate -> the one it moves with
    prescribed: dict = dc_field(default_factory=dict)      # coordinate -> input name (q̈ = u)
    first_order: list = dc_field(default_factory=list)     # [FirstOrder] (motor currents)
    channels: dict = dc_field(default_factory=dict)        # internal input name -> Input
    internal_outputs: dict = dc_field(default_factory=dict)  # internal output name -> Output
    nonlinear: list = dc_field(default_factory=list)       # [Nonlinear] (simulation only)
    limits: dict = dc_field(default_factory=dict)          # input name -> symbol (|u| <= limit)
    owner: dict = dc_field(default_factory=dict)           # internal channel/output -> component

    @property
    def beam(self) -> Field:
        """The first bending field (the reference for λ and the modes' sign)."""
        for f in self.fields:
            if f.order == 4:
                return f
        raise ValueError("this configuration has no flexible beam")

    @property
    def has_beam(self) -> bool:
        """Whether the system has a bending (fourth-order) field."""
        return any(f.order == 4 for f in self.fields)

    @property
    def has_load(self) -> bool:
        """Whether a dead load (a linear potential V₁: the weight) acts anywhere."""
        return self.discrete_V1 != 0 or any(
            f.density_V1 != 0 or any(v != 0 for v in f.point_V1.values()) for f in self.fields)

    def field_named(self, name) -> Field:
        """The field of a given name."""
        return next(f for f in self.fields if f.name == name)

    def free_coords(self):
        """Rigid coordinates not identified with a field end (they get their own equation)."""
        return [q for q in self.coords if q not in self.identified]

    def add_axis_channel(self, owner: str, body: str, kinds: tuple) -> tuple:
        """An internal channel — a torque about the axis of ``body``'s coordinate θ, δW = τ δθ —
        and the internal output θ that a law acting on it reads (its rate: back-emf,
        friction). ``kinds``: (input kind, output kind). Returns (channel, output) names."""
        theta = self.coordinate_of.get(body)
        if theta is None:
            raise ValueError(f"{owner}: {body} has no coordinate to act on")
        channel, angle = f"{owner}_torque", f"{owner}_angle"
        self.channels[channel] = Input(kinds[0], sp.Function(channel, real=True)(t),
                                       {theta: 1}, "torque")
        self.internal_outputs[angle] = Output(kinds[1], theta, "angle")
        self.owner.update({channel: owner, angle: owner})
        return channel, angle

    def add_coordinate(self, q, component: str, rigid: int = 1):
        """Add a rigid coordinate (with its value in the rigid mode)."""
        self.coords.append(q)
        self.coordinate_of[component] = q
        self.rigid_rate[q] = rigid

    def forces(self) -> dict:
        """Generalized force of every input on each point quantity: {pq: Σ u_j c_j}."""
        out = {}
        for inp in self.inputs.values():
            for pq, c in inp.work.items():
                out[pq] = out.get(pq, 0) + c * inp.symbol
        return out

    def point_quantities(self) -> list:
        """The basis every method reads bodies, inputs and outputs through: the coordinates,
        then ∂ᵏf/∂xᵏ (k < order/2) at both ends of every field, then the interior points the
        outputs read (sensors at x = a)."""
        pqs = list(self.coords)
        for f in self.fields:
            for which in ("root", "tip"):
                pqs += [f.at(which, k) for k in range(f.end_quantities)]
        interior = set()
        for out in self.outputs.values():
            for g in sp.sympify(out.expr).atoms(sp.Function):
                if len(g.args) == 2 and g.args[1] == t and g not in pqs and g not in self.coords:
                    interior.add(g)
        return pqs + sorted(interior, key=sp.default_sort_key)


class Component:
    """One physical part. Subclasses set ``type_name`` and override :meth:`contribute`.

    ``roles``: parameter role -> ParameterSpec; ``options``: option -> (default, allowed);
    ``connections``: names of other components this one attaches to; ``assumptions``:
    flag -> (default, doc) that this component reacts to; ``offers``: output kind -> doc;
    ``input_kinds``: input kind -> doc; ``stage``: assembly order (a component may use only
    what lower stages have put in place).
    """
    type_name: str = ""
    roles: dict = {}
    options: dict = {}
    connections: tuple = ()
    assumptions: dict = {}
    offers: dict = {}
    input_kinds: dict = {}
    stage: int = 50
    motion_only: bool = False      # no linear (field) model: only the large-motion one

    registry: dict = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.type_name:
            Component.registry[cls.type_name] = cls

    @classmethod
    def parameter_roles(cls, assumptions, options) -> list[str]:
        """The parameter roles this component needs under the assumptions and options."""
        return list(cls.roles)

    @classmethod
    def contribute(cls, system: System, sym: dict, assumptions: dict, decl) -> None:
        """Add this component's energies, coordinates and point terms to the system."""
        raise NotImplementedError

    @classmethod
    def contribute_motion(cls, chain, sym: dict, assumptions: dict, decl) -> None:
        """Add this component to the large-motion Lagrangian (:class:`derive.motion.Chain`)."""
        raise ValueError(f"component {decl.name} ({cls.type_name}) has no large-motion model")

    @classmethod
    def motion_output(cls, chain, kind: str, decl, assumptions):
        """(expression in the coordinates, unit) of an output in the large-motion model."""
        raise ValueError(f"component {decl.name} ({cls.type_name}) offers no output {kind!r} "
                         "in the large-motion model")

    @classmethod
    def motion_input(cls, chain, kind: str, decl, assumptions):
        """A :class:`derive.motion.MotionInput` of an input kind in the large-motion model."""
        raise ValueError(f"component {decl.name} ({cls.type_name}) takes no input {kind!r} in "
                         "the large-motion model")

    @classmethod
    def output(cls, system: System, kind: str, decl, assumptions) -> Output:
        """The expression of an output kind this component offers (linear in point quantities)."""
        raise ValueError(f"component {decl.name} ({cls.type_name}) offers no output {kind!r}")

    @classmethod
    def output_at(cls, system: System, kind: str, decl, assumptions, fraction) -> Output:
        """An output read at an interior point x = fraction·L of this component's field."""
        raise ValueError(f"component {decl.name} ({cls.type_name}) offers no output at an "
                         "interior point")

    @classmethod
    def input(cls, system: System, kind: str, decl, assumptions, symbol) -> Input:
        """The virtual work of an input kind this component offers."""
        raise ValueError(f"component {decl.name} ({cls.type_name}) takes no input {kind!r}")
