"""Open-loop runs of a model under a waveform input (seed 000 App. F: both motors driven by a
0.5 V sine at 8.5 Hz, and by a 0.125 V triangle wave at 0.5 Hz).

:func:`drive` turns a waveform into the input vector: a waveform with a unit drives every input
of that unit (``sine:0.5V@8.5Hz`` drives every voltage input: both motors), ``NAME=WAVE`` one
input. :func:`run` simulates it (cvodes; amplifier saturation and nonlinear laws on unless
switched off), :func:`compare` runs several models of one configuration, each with and without
its nonlinear laws (Coulomb friction), on the same input.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .waveforms import Waveform, is_waveform, parse

RTOL, ATOL = 1e-10, 1e-9     # cvodes tolerances of the runs (≈ 2e-5 relative)


@dataclass
class Run:
    """One open-loop waveform run of one model: times, the output, the command, with or without
    friction."""
    label: str
    t: np.ndarray
    y: np.ndarray            # (len(t), outputs)
    u: np.ndarray            # (len(t), inputs), as applied (after saturation)
    outputs: list
    inputs: list


def drive(model, spec: str, set_name=None):
    """(waveform, [input indices]) of ``WAVE`` or ``NAME=WAVE``."""
    name, _, wave = spec.partition("=") if "=" in spec else ("", "", spec)
    if not is_waveform(wave):
        raise ConfigError(f"--input {spec[:40]!r}: expected a waveform such as sine:0.5V@8.5Hz "
                          "(or NAME=WAVE)")
    w = parse(wave)
    if name:
        cols = [model.input_index(name.strip())]
    elif w.unit:
        cols = [j for j, n in enumerate(model.inputs) if model.input_unit(n, set_name) == w.unit]
        if not cols:
            units = sorted({model.input_unit(n, set_name) for n in model.inputs})
            raise ConfigError(f"no input of {model.name} has unit {w.unit!r} "
                              f"(input units: {', '.join(units)})")
    else:
        cols = [0]
    for j in cols:
        unit = model.input_unit(model.inputs[j], set_name)
        if w.unit and unit != w.unit:
            raise ConfigError(f"input {model.inputs[j]} is in {unit}, the waveform in {w.unit}")
    return w, cols


def input_function(model, w: Waveform, cols):
    """u(t) for the model's inputs from a waveform (every input of the waveform's unit, or one
    named input)."""
    n = len(model.inputs)

    def u(t):
        v = np.zeros(n)
        v[cols] = w(t)
        return v
    return u


def run(model, w: Waveform, cols, t, p, zeta=0.0, label="", nonlinear=True,
        friction_eps=None, saturate=True) -> Run:
    """Simulate a waveform on one model (cvodes), with or without its nonlinear laws."""
    from .simulation import FRICTION_EPS
    from . import electromechanical as em
    u = input_function(model, w, cols)
    _, y, _ = model.simulate(u, t, p, zeta=zeta, rtol=RTOL, atol=ATOL, saturate=saturate,
                             friction_eps=friction_eps or FRICTION_EPS, nonlinear=nonlinear)
    U = np.array([u(tt) for tt in t])
    if saturate:
        for j, lim in em.limits(model, p).items():
            U[:, j] = np.clip(U[:, j], -lim, lim)
    return Run(label, t, y, U, list(model.outputs), list(model.inputs))


def compare(models: dict, w: Waveform, cols, t, p, zeta=0.0, friction_eps=None) -> list:
    """Every model (label -> Model) with its nonlinear laws and, if it has any, without."""
    from .electromechanical import nonlinear
    runs = []
    for label, model in models.items():
        has = bool(nonlinear(model))
        runs.append(run(model, w, cols, t, p, zeta, f"{label}" + (", friction" if has else ""),
                        True, friction_eps))
        if has:
            runs.append(run(model, w, cols, t, p, zeta, f"{label}, no friction", False))
    return runs
