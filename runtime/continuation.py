"""Continuation of the exact roots along lines of a parameter grid (compiled, certified).

The roots at one point seed Newton at the next (linear extrapolation from the two before);
every continued point carries a root-count certificate — the sign changes of D(λ) on the
phase-rule grid (π/8 of phase per step of the fastest field, geometric near λ = 0, the cold
walk's trough probe for a pair between two nodes) number exactly k, one bracket around each
continued root — and where it fails (Newton diverges, roots veer closer than a grid step, the
count differs) the point is solved by the cold bracketing walk of the generated library. The
algorithm is ``continuation.c`` beside this file, generic over the generated
``characteristic`` (Newton) and ``characteristic_value`` (the certificate) functions; it is compiled once per source hash into the flexsym cache.

    roots, status = continue_grid(model, P, k, n_line)   # P: (lines · n_line, parameters)
    # status: 0 continued + certified, 1 cold walk, -1 fewer than k roots (NaN)
"""
from __future__ import annotations

import ctypes
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import loader
from .errors import ConfigError

SOURCE = Path(__file__).with_name("continuation.c")
CONTINUED, COLD, FEWER = 0, 1, -1


@lru_cache(maxsize=None)
def _library() -> ctypes.CDLL:
    """The compiled helper (built once per source hash, verified like the model libraries)."""
    lib = loader.compiled_source("flexsym_continuation", SOURCE.read_text())
    h = ctypes.CDLL(str(lib))
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
    f = h.flexsym_continue_lines
    f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ip, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                  dp, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                  ctypes.c_double, dp, ip]
    f.restype = ctypes.c_int
    return h


def continue_grid(model, P, k, n_line, lam_max=None):
    """First k roots at every row of P (n, parameters), continued along consecutive runs of
    ``n_line`` rows; returns roots (n, k) and status (n,) (CONTINUED, COLD or FEWER)."""
    from .model import ROOT_LAM_MIN, ROOT_STEP, ROOT_TOL
    P = np.ascontiguousarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] != len(model.parameter_names) or len(P) % n_line:
        raise ConfigError(f"P must be (lines · {n_line}, {len(model.parameter_names)})")
    lib = ctypes.CDLL(model._library())              # compiled once per input hash
    fn, fv = model.function("characteristic"), model.function("characteristic_value")
    sizes = [fn.nnz_out(i) for i in range(5)]
    sizes = (ctypes.c_int * 7)(int(np.sqrt(fn.nnz_out(0))), *sizes[1:],
                               max(fn.sz_iw(), fv.sz_iw()), max(fn.sz_w(), fv.sz_w()))
    roots = np.zeros((len(P), k))
    status = np.zeros(len(P), dtype=np.intc)
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
    rc = _library().flexsym_continue_lines(
        ctypes.cast(getattr(lib, f"{model.name}_characteristic"), ctypes.c_void_p),
        ctypes.cast(getattr(lib, f"{model.name}_characteristic_value"), ctypes.c_void_p),
        ctypes.cast(getattr(lib, f"{model.name}_eigenvalues"), ctypes.c_void_p), sizes,
        len(P) // n_line, n_line, P.shape[1], P.ctypes.data_as(dp), k, ROOT_LAM_MIN,
        lam_max or model.meta["lambda_max"], ROOT_STEP, ROOT_TOL, roots.ctypes.data_as(dp),
        status.ctypes.data_as(ip))
    if rc != 0:
        raise MemoryError("continuation: out of memory")
    return roots, status
