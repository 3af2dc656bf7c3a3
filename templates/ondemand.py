"""The front layer: the generated artifacts for a configuration that is not the committed one.

The runtime reads ``generated/<name>/`` as it is (``flexsym generate --check`` and the tests
guard its freshness). A configuration file given by path, or a committed one with assumptions
switched (``--assume tip_mass=true``), is derived and generated here, once per input hash,
into ``$FLEXSYM_CACHE/<name>-<hash>/generated`` (default ``~/.cache/flexsym``); the committed
folder is used when its input hash matches. This is the only module the CLI and
``flexsym.load`` reach into derive/ and templates/ through, and only for such configurations.
Processes that ask for the same variant at once (test workers, two shells) take turns on a
lock file beside it: one generates, the others find its result.
"""
from __future__ import annotations

import contextlib
import json
from pathlib import Path

from ..runtime.loader import cache_root
from . import codegen


def artifacts(config, assumptions=None, progress=None) -> Path:
    """Folder of generated artifacts for a configuration (name, path or Configuration)."""
    from ..derive.config import Configuration, load_config

    cfg = config if isinstance(config, Configuration) else load_config(str(config), assumptions)
    if isinstance(config, Configuration) and assumptions:
        cfg.assumptions.update({k: bool(v) for k, v in assumptions.items()})
    digest = codegen.input_hash(cfg)
    committed = codegen.GENERATED_DIR / cfg.name
    meta = committed / "metadata.json"
    if meta.is_file() and json.loads(meta.read_text()).get("input_hash") == digest:
        return committed
    folder = cache_root() / f"{cfg.name}-{digest[:16]}" / "generated"
    if not (folder / "metadata.json").is_file():
        with _exclusive(folder.parent / ".generating.lock"):
            if not (folder / "metadata.json").is_file():     # not written while we waited
                if progress:
                    progress(f"{cfg.name}: not the committed configuration; generating into "
                             f"{folder}")
                codegen.generate_into(cfg, folder, progress)
    return folder


@contextlib.contextmanager
def _exclusive(lock: Path):
    """An exclusive advisory lock (POSIX flock) held for the block; none where unsupported."""
    try:
        import fcntl
    except ImportError:                  # not POSIX: generation stays atomic, maybe twice
        yield
        return
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def check_parameters(config, assumptions=None, set_name=None, overrides=None,
                     strict=False) -> None:
    """Validate a parameter choice against the configuration before anything is generated
    (a bad value is a one-line error in seconds, not after a derivation).

    Parameters
    ----------
    config : str
        Configuration name or TOML path.
    assumptions : dict, optional
        Assumption overrides ``{flag: bool}``.
    set_name : str, optional
        Parameter set (default: the configuration's).
    overrides : dict, optional
        ``{name: value}`` (strings or numbers).
    strict : bool
        A parameter the assumptions do not use is an error; otherwise it is left to the
        runtime's warning (given once, after generation).
    """
    import warnings
    from ..derive.config import load_config
    from ..runtime.errors import UnusedParameterWarning
    contract = load_config(str(config), assumptions).parameter_contract()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnusedParameterWarning)
        contract.resolve(set_name, overrides, strict)
