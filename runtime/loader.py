"""Load generated artifacts: metadata, the pure-CasADi module, the compiled library.

Nothing here derives or renders: a folder of generated artifacts (the committed
``generated/<name>/`` or one generated on demand by :mod:`flexsym.templates.ondemand`) is all
it reads.

- ``library(folder)``: ``gcc`` builds ``lib<name>.so`` once per input hash; before use, the
  library's own ``<name>_input_hash()`` must equal the expected hash, so a library built from
  different inputs is never loaded;
- the pure-CasADi module is imported from the same folder.
"""
from __future__ import annotations

import ctypes
import importlib.util
import json
import os
import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

import casadi as ca

from .errors import BuildError

GENERATED_DIR = Path(__file__).resolve().parent.parent / "generated"


def cache_root() -> Path:
    return Path(os.environ.get("FLEXSYM_CACHE", Path.home() / ".cache" / "flexsym"))


def committed(name: str) -> Path:
    """generated/<name>/ of the installed package (it may not exist)."""
    return GENERATED_DIR / name


def read_metadata(folder: Path) -> dict:
    path = Path(folder) / "metadata.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise BuildError(f"{folder}: no metadata.json (not a generated configuration)") from None
    except (OSError, ValueError) as exc:
        raise BuildError(f"{path}: unreadable ({exc})") from None


@lru_cache(maxsize=None)
def module(folder: str, digest: str):
    path = next(Path(folder).glob("*_casadi_module.py"))
    spec = importlib.util.spec_from_file_location(f"_flexsym_{digest[:12]}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    if mod.INPUT_HASH != digest:
        raise BuildError(f"{path} was generated from other inputs")
    return mod


def library(folder: Path, name: str, digest: str, progress=None) -> Path:
    """Compile (once per input hash) and return the shared library path."""
    build = cache_root() / "lib" / f"{name}-{digest[:16]}"
    lib = build / f"lib{name}.so"
    if not lib.is_file():
        if shutil.which(os.environ.get("CC", "gcc")) is None:
            raise BuildError("no C compiler found (install gcc)")
        if progress:
            progress(f"compiling {name} ({digest[:12]}) with gcc")
        build.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=build.parent))
        try:
            srcs = [folder / f"{name}_casadi.c", folder / f"{name}_wrapper.c"]
            cmd = [os.environ.get("CC", "gcc"), "-O2", "-fPIC", "-shared", "-std=c99",
                   "-I", str(folder), "-o", str(tmp / lib.name)] + [str(s) for s in srcs] + ["-lm"]
            res = subprocess.run(cmd, capture_output=True, text=True)
            if res.returncode != 0:
                raise BuildError(f"gcc failed: {res.stderr.strip().splitlines()[-1:]}")
            try:
                os.replace(tmp, build)
            except OSError:
                pass  # another process built it first
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    handle = ctypes.CDLL(str(lib))
    fn = getattr(handle, f"{name}_input_hash")
    fn.restype = ctypes.c_char_p
    if fn().decode() != digest:
        raise BuildError(f"{lib} was built from different inputs; refusing to load it")
    return lib


@lru_cache(maxsize=None)
def handle(lib: str, prefix: str) -> ctypes.CDLL:
    """ctypes view of the flexsym helpers in the library (root finder, D(λ))."""
    h = ctypes.CDLL(lib)
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
    f = getattr(h, f"{prefix}_eigenvalues_batch")
    f.argtypes = [ctypes.c_int, dp, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                  ctypes.c_double, ctypes.c_double, dp, ip]
    f.restype = ctypes.c_int
    return h


@lru_cache(maxsize=None)
def external(lib: str, function: str) -> ca.Function:
    return ca.external(function, lib)
