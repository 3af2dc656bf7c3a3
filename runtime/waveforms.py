"""Input waveforms from a short text: ``KIND:AMPLITUDE[UNIT]@FREQUENCY[Hz]``.

    sine:0.5V@8.5Hz        u(t) = A sin(2π f t)
    triangle:0.125V@0.5Hz  u(t) = A (2/π) arcsin(sin(2π f t))   (starts at 0, rising)
    square:1@2Hz           u(t) = A sgn(sin(2π f t))
    step:1                 u(t) = A for t >= 0

The unit, when given, must be the unit of the input it drives (checked by the caller).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError

_SPEC = re.compile(r"(sine|triangle|square|step):([-+0-9.eE]+)([A-Za-z*/^]*)"
                   r"(?:@([0-9.eE+-]+)Hz)?")


@dataclass(frozen=True)
class Waveform:
    """An input waveform: shape (sine, triangle, square, step), amplitude in a unit, frequency
    [Hz]."""
    kind: str
    amplitude: float
    unit: str
    frequency: float

    def __call__(self, t):
        t = np.asarray(t, float)
        w = 2 * math.pi * self.frequency * t
        if self.kind == "sine":
            return self.amplitude * np.sin(w)
        if self.kind == "triangle":
            return self.amplitude * (2 / math.pi) * np.arcsin(np.sin(w))
        if self.kind == "square":
            return self.amplitude * np.sign(np.sin(w))
        return self.amplitude * np.ones_like(t)

    @property
    def label(self) -> str:
        """A legend label such as ``sine 0.5 V at 8.5 Hz``."""
        f = f" at {self.frequency:g} Hz" if self.kind != "step" else ""
        return f"{self.kind} {self.amplitude:g} {self.unit}{f}".replace("  ", " ")


def is_waveform(text) -> bool:
    """Whether a text is a waveform spec rather than an input name."""
    return isinstance(text, str) and text.split(":", 1)[0] in ("sine", "triangle", "square",
                                                                "step") and ":" in text


def parse(text: str) -> Waveform:
    """A :class:`Waveform` from ``shape:AMPLITUDE[unit]@FREQUENCYHz`` (one-line ConfigError on bad
    text)."""
    m = _SPEC.fullmatch(str(text).strip())
    if not m:
        raise ConfigError(f"input waveform {str(text)[:40]!r}: expected KIND:AMPLITUDE[UNIT]"
                          "@FREQUENCYHz (sine, triangle, square; step:AMPLITUDE)")
    kind, amp, unit, freq = m.groups()
    try:
        amplitude = float(amp)
        frequency = float(freq) if freq is not None else 0.0
    except ValueError:
        raise ConfigError(f"input waveform {text!r}: bad number") from None
    if not (math.isfinite(amplitude) and math.isfinite(frequency)) or abs(amplitude) > 1e12:
        raise ConfigError(f"input waveform {text!r}: amplitude and frequency must be finite")
    if kind != "step" and not 0 < frequency <= 1e6:
        raise ConfigError(f"input waveform {text!r}: a {kind} needs a frequency in (0, 1e6] Hz")
    if kind == "step" and freq is not None:
        raise ConfigError(f"input waveform {text!r}: a step has no frequency")
    return Waveform(kind, amplitude, unit, frequency)
