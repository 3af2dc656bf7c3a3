"""The ``simulate`` verb: a step torque (default) or a waveform input, by cvodes.

    flexsym simulate CONFIG [--torque 1] [--tfinal 0.05] [--method M] [--modes N] [--json]
    flexsym simulate CONFIG --set apparatus --assume motors=true --input sine:0.5V@8.5Hz \
        --tfinal 2 [--zeta Z] [--friction-eps 1e-4] [--no-saturation] [--linear] [--out run.png]

``--zeta`` defaults to the configuration's modal damping for the set (``[modal_damping]``:
ζ = 0.01 for the rig's ``apparatus`` set, App. F), else 0.

``--input WAVE`` (sine, triangle, square, step; see :mod:`.waveforms`) drives every input of
the waveform's unit (``0.5V``: every voltage input, i.e. both motors), ``--input NAME=WAVE``
one input; ``--input NAME`` alone picks the column of the step torque.
"""
from __future__ import annotations

import json

import numpy as np

from .errors import SolverError


def add_options(s):
    """The options of ``simulate`` (waveform input, friction, saturation, tolerances)."""
    from .options import real
    s.add_argument("--friction-eps", type=real("--friction-eps", 0.0, 10.0, low_open=True),
                   default=None, metavar="V_EPS",
                   help="Coulomb friction regularisation tanh(rate/V_EPS) [rad/s] (default 1e-4)")
    s.add_argument("--no-saturation", action="store_true",
                   help="amplifiers linear beyond their range (no input clipping)")
    s.add_argument("--linear", action="store_true", help="omit nonlinear laws (friction)")
    s.add_argument("--compiled", action="store_true",
                   help="large-motion (galerkin) models: integrate the residual compiled by gcc "
                        "(once per model structure, cached; 3-4x faster on long runs)")


def cmd_simulate(args):
    """``flexsym simulate``: the time response to a step or a waveform (cvodes, nonlinear laws when
    the model has them)."""
    from .cli_args import _model, _point, _solve
    from .files import prepare_out_file
    from .openloop import ATOL, RTOL, drive, input_function
    from .simulation import FRICTION_EPS
    from .waveforms import is_waveform
    out = prepare_out_file(args.out) if args.out else None
    if args.method == "exact":
        args.method = "system_modes"
    spec = args.input if args.input and (is_waveform(args.input) or "=" in args.input) else None
    if spec:
        args.input = None
    model, values, p = _model(args)
    t = np.linspace(0.0, args.tfinal, args.points)
    eps = args.friction_eps if args.friction_eps else FRICTION_EPS
    if eps <= 0:
        raise SolverError("--friction-eps must be > 0")
    if spec:
        w, cols = drive(model, spec, args.set_name)
        u, tol = input_function(model, w, cols), (RTOL, ATOL)
    else:
        u0 = np.zeros(len(model.inputs))
        u0[model.input_index(args.input)] = args.torque
        u, tol, cols = (lambda _t: u0), (1e-10, 1e-12), [model.input_index(args.input)]
    zeta = model.modal_damping(args.set_name) if args.zeta is None else args.zeta
    _, y, _ = _solve("simulation (cvodes)", values, model.simulate, u, t, p, zeta=zeta,
                     rtol=tol[0], atol=tol[1], saturate=not args.no_saturation,
                     friction_eps=eps, nonlinear=not args.linear)
    if not np.all(np.isfinite(y)):
        raise SolverError(f"simulation (cvodes) gave non-finite outputs at {_point(values)}")
    U = np.array([u(tt) for tt in t])
    if not args.no_saturation:
        from .electromechanical import limits
        for j, lim in limits(model, p).items():
            U[:, j] = np.clip(U[:, j], -lim, lim)
    if args.out:
        _plot(out, model, t, y, U, cols, args.set_name)
    if args.json:
        print(json.dumps({"t": t.tolist(), **{n: y[:, i].tolist()
                                              for i, n in enumerate(model.outputs)},
                          "inputs": {model.inputs[j]: U[:, j].tolist() for j in cols}}))
    elif not args.out:
        print(f"{'t':>10} " + " ".join(f"{n:>14}" for n in model.outputs))
        for i in range(0, len(t), max(1, len(t) // 20)):
            print(f"{t[i]:>10.5f} " + " ".join(f"{v:>14.6e}" for v in y[i]))


def _plot(out, model, t, y, U, cols, set_name):
    from . import plots
    n = len(model.outputs) + 1
    fig, axes = plots.figure(n, 1, sharex=True, size=(7, 1.8 * n + 1))
    for ax, name, col in zip(axes, model.outputs, y.T):
        ax.plot(t, col)
        ax.set_ylabel(f"{name} [{model.output_unit(name, set_name)}]")
    for j in cols:
        axes[-1].step(t, U[:, j], where="post", label=model.inputs[j])
    name = model.inputs[cols[0]]
    axes[-1].set_ylabel(f"input [{model.input_unit(name, set_name)}]")
    plots.legend(axes[-1])
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{model.name}: time response ({model.method}"
                      + (f", n = {model.n}" if model.n else "") + ")")
    plots.save(fig, out)
