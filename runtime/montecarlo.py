"""Monte Carlo over uncertain parameters: distributions, samples, summary statistics.

    dists = parse_dists(["E=normal:3e7:2%,rho=uniform:2.6:2.8"])
    X = sample(dists, 1000, seed=1, lhs=True)          # (1000, 2), columns in dists' order

A distribution is ``NAME=KIND:A:B``; a ``%`` on B makes it relative to A:

- ``normal:MEAN:SD`` — N(MEAN, SD²); ``normal:3e7:2%`` has SD = 6e5;
- ``uniform:LOW:HIGH`` — U(LOW, HIGH); ``uniform:C:H%`` is C ± H % of C;
- ``lognormal:MEDIAN:S`` — ln X ~ N(ln MEDIAN, S²); ``S%`` means S/100 (≈ relative spread).

Samples are quantiles of scipy.stats distributions at uniform variates: numpy's PCG64 with the
seed, or a scrambled Latin hypercube (scipy.stats.qmc) with ``lhs``. The same seed gives the
same samples on every machine and engine.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigError

KINDS = ("normal", "uniform", "lognormal")
QUANTILES = (0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99)
MAX_SAMPLES = 1_000_000


@dataclass(frozen=True)
class Dist:
    """A parameter distribution from ``--dist``: uniform, normal or lognormal with its numbers."""
    name: str
    kind: str
    a: float
    b: float

    def frozen(self):
        """The scipy.stats frozen distribution."""
        from scipy import stats
        if self.kind == "normal":
            return stats.norm(self.a, self.b)
        if self.kind == "uniform":
            return stats.uniform(self.a, self.b - self.a)
        return stats.lognorm(self.b, scale=self.a)

    def label(self) -> str:
        """A label such as ``E ~ normal(3e7, 2 %)``."""
        return f"{self.name} ~ {self.kind}({self.a:g}, {self.b:g})"


def _number(text, what):
    try:
        v = float(text)
    except ValueError:
        raise ConfigError(f"--dist: {what} must be a number, got {text!r:.30}") from None
    if not np.isfinite(v):
        raise ConfigError(f"--dist: {what} must be finite, got {text!r:.30}")
    return v


def parse_dist(text: str) -> Dist:
    """One ``NAME=KIND:A:B[%]``."""
    name, _, spec = str(text).partition("=")
    parts = spec.split(":")
    name = name.strip()
    if not name or len(parts) != 3 or parts[0] not in KINDS:
        raise ConfigError(f"--dist expects NAME=normal|uniform|lognormal:A:B[%], "
                          f"got {text!r:.60}")
    kind = parts[0]
    a = _number(parts[1], f"{name}: {kind} first value")
    rel = parts[2].strip().endswith("%")
    b = _number(parts[2].strip().rstrip("%"), f"{name}: {kind} second value")
    if kind == "lognormal":
        if a <= 0:
            raise ConfigError(f"--dist {name}: lognormal median must be > 0")
        b = b / 100 if rel else b
    elif rel:
        b = abs(a) * b / 100
    if kind == "uniform" and rel:
        a, b = a - b, a + b
    if kind in ("normal", "lognormal") and not b > 0:
        raise ConfigError(f"--dist {name}: {kind} spread must be > 0")
    if kind == "uniform" and not b > a:
        raise ConfigError(f"--dist {name}: uniform needs LOW < HIGH")
    return Dist(name, kind, a, b)


def parse_dists(items) -> list:
    """All ``--dist`` options (each may hold several, comma-separated); names unique."""
    dists = [parse_dist(t) for item in items for t in str(item).split(",") if t.strip()]
    if not dists:
        raise ConfigError("--sample needs at least one --dist NAME=KIND:A:B")
    names = [d.name for d in dists]
    if len(set(names)) != len(names):
        raise ConfigError(f"--dist: a parameter is given twice ({', '.join(names)})")
    return dists


def check_samples(n) -> int:
    """The number of samples, checked (N > 0, bounded), else a one-line ConfigError."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_SAMPLES:
        raise ConfigError(f"--sample must be an integer in 1..{MAX_SAMPLES}, got {n!r:.30}")
    return int(n)


def sample(dists, n: int, seed: int = 0, lhs: bool = False) -> np.ndarray:
    """(n, len(dists)) samples, one column per distribution."""
    from scipy.stats import qmc
    check_samples(n)
    d = len(dists)
    if lhs:
        U = qmc.LatinHypercube(d, seed=np.random.default_rng(seed)).random(n)
    else:
        U = np.random.default_rng(seed).random((n, d))
    return np.column_stack([dist.frozen().ppf(U[:, j]) for j, dist in enumerate(dists)])


def summary(values: np.ndarray, ok: np.ndarray, names) -> dict:
    """{name: {mean, std, min, max, q01..q99, n}} over the rows with ``ok`` of values (n, m)."""
    out = {}
    for j, name in enumerate(names):
        v = values[ok, j]
        v = v[np.isfinite(v)]          # e.g. an infinite gain margin (no phase crossover)
        if v.size == 0:
            out[name] = {"n": 0}
            continue
        qs = np.quantile(v, QUANTILES)
        out[name] = {"n": int(v.size), "mean": float(v.mean()),
                     "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                     "min": float(v.min()), "max": float(v.max()),
                     **{f"q{round(q * 100):02d}": float(x) for q, x in zip(QUANTILES, qs)}}
    return out
