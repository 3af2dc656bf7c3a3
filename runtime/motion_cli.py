"""The verbs on a large-motion (galerkin) model: ``simulate``, ``eig``, ``modes``, ``static``.

    flexsym simulate CONFIG --tfinal 2 --json        # its first maneuver (the arm: the paper's run)
    flexsym simulate CONFIG --maneuver none --input tau_theta --torque -5
    flexsym eig CONFIG --assume contact=false -k 6 --json
    flexsym eig CONFIG --assume contact=false --assume prescribed_joints=true \\
        --param Omega=10 --param g=0

``simulate --json`` prints {"t", "outputs": {name: [...]}, "diagnostics":
{"constraint_residual_max", "energy_drift", ...}} (:mod:`.motion_run`); ``eig`` the
frequencies of the linearised model (:mod:`.motion_linear`) in rad/s and Hz.
"""
from __future__ import annotations

import json

import numpy as np

from .errors import ConfigError


def is_motion(args) -> bool:
    """Whether the verb's model is the large-motion one (asked for, or the only one)."""
    if getattr(args, "method", None) == "galerkin":
        return True
    from .loader import locate, read_metadata
    meta = read_metadata(locate(args.config))     # the kind of model: as committed
    return list(meta["methods"]) == ["galerkin"]


def _load(args):
    from .cli_args import _model
    from .motion import Motion
    args.method = "galerkin"
    model, values, p = _model(args)
    functions = {}
    for text in getattr(args, "functions", None) or []:
        d, _, fam = text.partition("=")
        fam, _, eta = fam.partition(":")
        functions[d] = (fam, float(eta)) if eta else fam
    return model, values, p, Motion(model, functions or None, args.modes,
                                    compiled=getattr(args, "compiled", False))


def segments(model, name, extra=()):
    """A configuration maneuver as [(t0, t1, {input index: value})] (``none``: no input)."""
    inputs = [i["name"] for i in model.meta["motion"]["inputs"]]
    out = list(extra)
    if name in (None, "none"):
        return out
    man = model.meta.get("maneuvers", {}).get(name)
    if man is None:
        raise ConfigError(f"unknown maneuver {name!r} (known: "
                          f"{', '.join(model.meta.get('maneuvers', {})) or 'none'})")
    if man["input"] not in inputs:
        raise ConfigError(f"maneuver {name}: input {man['input']} is not active")
    j = inputs.index(man["input"])
    return out + [(a, b, {j: u}) for a, b, u in man["segments"]]


def run(args, model, p, motion):
    """The simulation of ``simulate`` (maneuver, extra step input), as :func:`motion_run.simulate`."""
    from .cli_args import _solve
    from .motion_run import simulate
    inputs = [i["name"] for i in model.meta["motion"]["inputs"]]
    extra = []
    if args.input is not None:
        if args.input not in inputs:
            raise ConfigError(f"unknown input {args.input!r} (known: {', '.join(inputs)})")
        extra = [(0.0, float(args.tfinal) + 1.0, {inputs.index(args.input): args.torque})]
    name = args.maneuver
    if name is None and args.input is None:
        name = next((k for k, v in model.meta.get("maneuvers", {}).items()
                     if v["input"] in inputs), None)
    segs = segments(model, name, extra)
    t = np.linspace(0.0, args.tfinal, args.points)
    return _solve("large-motion simulation", {}, simulate, motion, t, p, segs)


def cmd_simulate(args):
    """``flexsym simulate`` on a large-motion model."""
    from .files import prepare_out_file
    out = prepare_out_file(args.out) if args.out else None
    model, values, p, motion = _load(args)
    r = run(args, model, p, motion)
    names = output_names(model)
    series = outputs(model, r)
    diag = {"constraint_residual_max": r["constraint_residual_max"],
            "energy_drift": r["energy_drift"], "constraints": len(motion.meta["constraints"]),
            "solver": "idas (Baumgarte index 1)" if motion.m else "cvodes",
            "functions": {d: list(f) for d, f in motion.functions.items()},
            "coordinates": motion.names}
    if out:
        from .motion_plots import plot_run
        plot_run(out, model, r, series, f"{model.name}: large-motion run")
    if args.json:
        print(json.dumps({"t": r["t"].tolist(),
                          "outputs": {k: np.asarray(v).tolist() for k, v in series.items()},
                          "diagnostics": diag}))
    elif not out:
        print(f"{'t':>8} " + " ".join(f"{n:>14}" for n in names))
        for i in range(0, len(r["t"]), max(1, len(r["t"]) // 20)):
            print(f"{r['t'][i]:>8.4f} " + " ".join(f"{series[n][i]:>14.6e}" for n in names))
        print(f"constraint residual max {diag['constraint_residual_max']:.3e}, energy drift "
              f"{diag['energy_drift']:.3e} ({diag['solver']})")
    return 0


def output_names(model):
    """The declared outputs, multipliers included, in order."""
    return [o["name"] for o in model.meta["motion"]["outputs"]]


def outputs(model, r) -> dict:
    """{output: samples} of a run: the generated outputs and the multipliers (contact force)."""
    out, k = {}, 0
    for o in model.meta["motion"]["outputs"]:
        if o["multiplier"] is not None:
            out[o["name"]] = r["lam"][:, o["multiplier"]]
        else:
            out[o["name"]] = r["y"][:, k]
            k += 1
    return out


def cmd_eig(args):
    """``flexsym eig`` on a large-motion model: the linearised model's frequencies."""
    from .cli_args import _solve
    from .motion_linear import linearize, modes
    model, values, p, motion = _load(args)
    M, C, K, info = _solve("linearisation", values, linearize, motion, p)
    res = modes(M, C, K)
    w = res["omega"][:args.k]
    result = {"config": model.name, "method": "galerkin", "params": values,
              "lambda": [None] * len(w), "omega": w.tolist(), "hz": (w / 2 / np.pi).tolist(),
              "zeta": res["zeta"][:args.k].tolist(), "zero_modes": res["zero"],
              "divergent_modes": res["divergent"], "coordinates": info["names"],
              "functions": {d: list(f) for d, f in motion.functions.items()},
              "reference": {"q": dict(zip(motion.names, info["q0"].tolist())),
                            "contact_force": info["lam0"].tolist()}}
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{model.name} (galerkin, linearised about {'steady rotation' if motion.held else 'static equilibrium'}; "
          f"{res['zero']} zero, {res['divergent']} divergent eigenvalues)")
    print(f"{'mode':>4} {'omega [rad/s]':>16} {'f [Hz]':>14}")
    for i, v in enumerate(w, 1):
        print(f"{i:>4} {v:>16.6f} {v / 2 / np.pi:>14.6f}")
    return 0


def cmd_static(args):
    """``flexsym static`` on a large-motion model: the equilibrium outputs (joints held)."""
    import casadi as ca
    from .cli_args import _solve
    from .motion_run import static_equilibrium
    model, values, p, motion = _load(args)
    q0, lam0, _ = _solve("static equilibrium", values, static_equilibrium, motion, p)
    e = motion.expressions(p)
    y = np.asarray(ca.Function("y", [e["q"], e["qd"]], [e["y"]])(q0, 0 * q0)).ravel()
    vals, k = {}, 0
    for o in model.meta["motion"]["outputs"]:
        if o["multiplier"] is not None:
            vals[o["name"]] = float(lam0[o["multiplier"]])
        else:
            vals[o["name"]] = float(y[k])
            k += 1
    units = {o["name"]: o["unit"] for o in model.meta["motion"]["outputs"]}
    if args.json:
        print(json.dumps({"config": model.name, "method": "galerkin", "n": motion.n,
                          "params": values, "static": vals, "units": units}))
    else:
        for n, v in vals.items():
            print(f"{n:>16} {v:>16.8e}")
    return 0
