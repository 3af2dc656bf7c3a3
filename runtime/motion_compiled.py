"""Compiled residual of a large-motion model (``Motion(..., compiled=True)``).

The function the integrators call — without a constraint the ODE ẋ = (q̇, A⁻¹r, Ẇ), with one
the index-1 DAE ẋ = (q̇, z_q̈, Ẇ), 0 = A z − r, z = (q̈, λ) (:mod:`.motion_run`) — for this
Motion's coordinates, prescribed rows and stabilisation, with the parameters p and the basis
numbers b as inputs, so that one library serves every parameter point and every family of
approximating functions. It has CasADi's integrator form

    (t, x = (q, q̇, W), z, p = (u, p, b), []) → (ode, alg, [], []),

is written to C by CasADi's CodeGenerator together with its Jacobian (``jac_<name>``: the
symbol ``casadi.external`` looks for, so cvodes/IDAS get the derivatives of the compiled code)
and built by gcc once per source hash into the flexsym cache (:func:`.loader.compiled_source`).
gcc -O1: the Jacobian's long straight-line code compiles in about half the time of -O2 and runs
as fast (the constrained arm: 13 s vs 22 s once; 0.20 vs 0.21 s per simulated second, the SX
virtual machine 0.94 s).

The SX path (the default) needs no compiler and is the reference; the compiled one gives the
same numbers to rounding (tests).
"""
from __future__ import annotations

import hashlib
import os
import tempfile

import casadi as ca

from . import loader
from .motion import BAUMGARTE


_CACHE: dict = {}


def residual(motion, stab=BAUMGARTE, progress=None) -> ca.Function:
    """The compiled residual of ``motion`` (module docstring), built at most once per source."""
    key = (motion.model.digest, tuple(motion.active), tuple(motion.given), motion.m,
           tuple(stab))
    if key not in _CACHE:
        ins, outs = symbolic_residual(motion, stab)
        draft = ca.Function("motion_residual", ins, outs)
        name = "motion_" + hashlib.sha256(draft.serialize().encode()).hexdigest()[:16]
        f = ca.Function(name, ins, outs, ca.dyn_in(), ca.dyn_out())
        with tempfile.TemporaryDirectory(prefix="flexsym-motion-") as tmp:
            cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
            cg.add(f)
            cg.add(f.jacobian())
            cg.generate(tmp + os.sep)
            with open(os.path.join(tmp, f"{name}.c")) as fh:
                source = fh.read()
        lib = loader.compiled_source(name, source, "-O1", progress or motion.model._progress)
        _CACHE[key] = ca.external(name, str(lib))
    return _CACHE[key]


def symbolic_residual(motion, stab=BAUMGARTE):
    """(inputs, outputs) of the SX residual in the integrator form of the module docstring,
    p and b symbolic."""
    model = motion.model
    P = ca.SX.sym("p", len(model.parameter_names))
    B = ca.SX.sym("b", len(motion.meta["basis"]))
    e = motion.expressions(P, B)
    A, r = motion._acceleration_system(e, stab=stab)
    na = len(motion.names)
    x = ca.vertcat(e["q"], e["qd"], ca.SX.sym("W"))
    z = ca.SX.sym("z", na + motion.m if motion.m else 0)
    if motion.m:
        power = motion.power(e, z[:na], z[na:])
        ode, alg = ca.vertcat(e["qd"], z[:na], power), ca.mtimes(A, z) - r
    else:
        qdd = ca.solve(A, r)
        ode, alg = ca.vertcat(e["qd"], qdd, motion.power(e, qdd)), ca.SX(0, 1)
    return ([ca.SX.sym("t"), x, z, ca.vertcat(e["u"], P, B), ca.SX(0, 1)],
            [ode, alg, ca.SX(0, 1), ca.SX(0, 1)])
