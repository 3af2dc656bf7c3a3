"""C export of a discrete controller (and optionally its plant, for hardware-in-the-loop).

``export(design, out_dir)`` writes a self-contained folder::

    <prefix>_controller.h/.c   step function, state in a caller-owned struct, no allocation
    <prefix>_plant.h/.c        ZOH plant model (optional)
    check.c                    harness: replays a closed-loop trajectory computed here
    Makefile, CMakeLists.txt, README.md

Numbers are printed with Python's shortest round-trip repr (exact in double; C's strtod reads
them back bit for bit), so the output is deterministic and the harness can demand 1e-10.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .controllers import check_identifier
from .design import Design
from .simulation import maneuver_samples, simulate_discrete, slew

TOL = 1e-10
TOL_SINGLE, TOL_SINGLE_CL = 1e-6, 1e-4   # replay is bit-exact; the loop sees float rounding
TEMPLATE_DIR = Path(__file__).resolve().parents[2] / "templates" / "controller"


def _renderer():
    """Jinja environment on templates/controller (imported here: jinja2 is an export-only
    dependency, and ``flexsym.templates`` would load sympy)."""
    import jinja2
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
                             undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True)
    return lambda template, /, **ctx: env.get_template(template).render(**ctx)


def _num(v, single=False) -> str:
    if single:   # the float32 value, printed exactly (shortest repr of its double), suffix f
        v = float(np.float32(v))
        if not math.isfinite(v):
            raise ConfigError(f"cannot export {v} in single precision")
        return ("0.0" if v == 0.0 else _num(v)) + "f"
    v = float(v)
    if not math.isfinite(v):
        raise ConfigError(f"cannot export a non-finite number ({v})")
    if v == 0.0:
        return "0.0"        # also -0.0: no sign-of-zero noise in the sources
    s = repr(v)
    return s if any(c in s for c in ".en") else s + ".0"


def _rows(M, single=False):
    return [[_num(v, single) for v in row] for row in np.atleast_2d(M)]


def default_prefix(config_name, ctrl_name):
    """C symbol prefix ``<config>_<controller>`` (at most 32 characters)."""
    p = f"{config_name}_{ctrl_name}"[:32]
    return p


def reference_trajectory(plant, real, steps, amplitude=0.5, profile="step", single=False,
                         move_time=None, x0=None):
    """The trajectory the harness replays: sampled closed loop, exact-order controller step,
    ``steps`` samples of the reference (the controller's tuned profile when it records one);
    a regulator (``x0`` given): r = 0 from the plant state x0."""
    if x0 is not None:
        return simulate_discrete(plant, real, np.zeros(steps), x0=x0, exact_order=True,
                                 single=single)
    move = move_time if move_time is not None else min(0.5, steps * real.ts)
    _t, r = slew(amplitude, move, max(move, steps * real.ts), real.ts, profile)
    return simulate_discrete(plant, real, r[:steps], exact_order=True, single=single)


def after_maneuver(plant, real, maneuver):
    """Plant state when the configuration's ``maneuver`` ends, under this loop (sampled, with
    the exact-order controller): the residual vibration the harness then sees damped."""
    _t, d, t_end = maneuver_samples(plant, maneuver, real.ts, None)
    n = int(round(t_end / real.ts))
    tr = simulate_discrete(plant, real, np.zeros(n + 1), exact_order=True, d=d[:n + 1])
    return tr.x[-1], t_end      # x at t_n = t_end


def export(design: Design, out_dir, prefix=None, plant=True, steps=400, amplitude=0.5,
           profile="step", real=None, precision="double", progress=None,
           move_time=None, maneuver=None) -> dict:
    """Write the folder; returns {"dir", "files", "prefix", "trajectory"}.

    ``precision = "single"`` generates float arithmetic for the controller (FPUs such as the
    Cortex-M4F's are single precision); the harness then replays a float32 emulation of it
    (:meth:`Realization.step_single`), the plant stays double."""
    if precision not in ("double", "single"):
        raise ConfigError(f"--precision must be double or single, got {precision!r}")
    single = precision == "single"
    P = design.plant
    model = P.model
    real = real or design.realize()
    prefix = check_identifier(prefix or default_prefix(model.name, real.name), "C prefix")
    if real.nx < 1:
        raise ConfigError("controller without states cannot be exported (C99 forbids empty arrays)")
    if steps < 2:
        raise ConfigError("--steps must be >= 2")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out_dir} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    if progress:
        progress(f"reference trajectory: {steps} samples")
    x0 = None
    if P.regulator:
        if maneuver is None:
            raise ConfigError(f"a {real.kind} controller is exported with the maneuver it "
                              f"regulates (--maneuver NAME or its [reference])")
        x0, t_end = after_maneuver(P, real, maneuver)
        excitation_doc = (f"free decay from the state at the end of maneuver {maneuver} "
                          f"(t = {t_end:g} s)")
        command = f"{P.actuator} ({model.input_kind(P.actuator)})"
        torque_u = model.input_unit(P.actuator)
    else:
        excitation_doc = f"{_num(amplitude)} rad {profile} slew"
        # the command's unit: torque, or volts for a motor-driven plant (P.command: its inputs)
        command = "hub torque" if model.input_kind(P.actuator) == "torque" else \
            f"command to {', '.join(P.command)} ({model.input_kind(P.actuator)})"
        torque_u = model.input_unit(P.actuator)
    traj = reference_trajectory(P, real, steps, amplitude, profile, single, move_time, x0)
    num = (lambda v: _num(v, single))   # noqa: E731  (controller-side numbers)
    length_u = model.unit_of("length")
    outs = [{"name": o, "kind": model.output_kind(o), "unit": model.output_unit(o)}
            for o in real.inputs[1:]]
    render = _renderer()
    saturated = math.isfinite(real.u_max)
    coords = ", ".join(["theta"] + [f"q{i}" for i in range(1, P.nx // 2)]) if not P.regulator \
        else f"model states {', '.join(str(int(i)) for i in P.keep)} (those the actuator reaches)"
    ctx = dict(
        prefix=prefix, guard=prefix.upper(), name=real.name, kind=real.kind, config=model.name,
        model=f"{model.method}, n = {model.n}", description=design.ctrl.description,
        units_doc=f"command {torque_u}, angles rad, positions {length_u}, time s",
        command=command, excitation_doc=excitation_doc,
        torque_unit=torque_u, outputs=outs, nx=real.nx, ny=len(outs), ts=_num(real.ts),
        saturated=saturated, u_max=num(real.u_max) if saturated else "",
        real="float" if single else "double", zero="0.0f" if single else "0.0",
        anti_windup=real.anti_windup if real.kind == "pid" else
        ("observer fed the saturated torque" if real.kind == "lqg" else "none"),
        state_doc=", ".join(real.state_names),
        Ac=_rows(real.Ac, single), Bc=_rows(real.Bc, single), Cc=[num(v) for v in real.Cc],
        Dc=[num(v) for v in real.Dc], has_aw=bool(np.any(real.Baw != 0)),
        Baw=[num(v) for v in real.Baw], has_clamp=bool(real.int_mask.any()),
        clamp=[str(int(b)) for b in real.int_mask], plant=bool(plant),
        gains=[(k, _num(v)) for k, v in real.gains.items()],
        steps=steps, amplitude=_num(amplitude), profile=profile,
        tol=f"{TOL_SINGLE if single else TOL:.0e}", tol_cl=f"{TOL_SINGLE_CL if single else TOL:.0e}",
    )
    files = {f"{prefix}_controller.h": render("controller.h.j2", **ctx),
             f"{prefix}_controller.c": render("controller.c.j2", **ctx)}
    sources = [f"{prefix}_controller.c"]
    if plant:
        Ad, Bd = P.discrete(real.ts)
        pctx = dict(ctx, nxp=P.nx, Ad=_rows(Ad), Bd=[_num(v) for v in Bd[:, 0]],
                    Cp=_rows(P.output_rows(real.inputs[1:])), zeta=_num(P.zeta),
                    params=[(k, _num(v)) for k, v in zip(model.parameter_names, P.p)],
                    coords=coords, x0=None if x0 is None else [_num(v) for v in x0],
                    x0_doc=excitation_doc)
        files[f"{prefix}_plant.h"] = render("plant.h.j2", **pctx)
        files[f"{prefix}_plant.c"] = render("plant.c.j2", **pctx)
        sources.append(f"{prefix}_plant.c")
    W = _rows(traj.w, single)
    U = [[num(v) for v in traj.u[i:i + 4]] for i in range(0, len(traj.u), 4)]
    idx = [P.outputs.index(o) for o in real.inputs[1:]]
    ctx.update(sources=sources, W=W, U=U, Y=_rows(traj.y[:, idx]))
    files["check.c"] = render("check.c.j2", **ctx)
    files["Makefile"] = render("Makefile.j2", **ctx)
    files["CMakeLists.txt"] = render("CMakeLists.txt.j2", **ctx)
    files["README.md"] = render("README.md.j2", **ctx)
    for name, text in files.items():
        (out / name).write_text(text)
    return {"dir": str(out), "files": sorted(files), "prefix": prefix, "trajectory": traj}
