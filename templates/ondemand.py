"""The front layer: the generated artifacts for a configuration that is not the committed one.

The runtime reads ``generated/<name>/`` as it is (``flexsym generate --check`` and the tests
guard its freshness). A configuration file given by path, or a committed one with assumptions
switched (``--assume tip_mass=true``), is derived and generated here, once per input hash,
into ``$FLEXSYM_CACHE/<name>-<hash>/generated`` (default ``~/.cache/flexsym``); the committed
folder is used when its input hash matches. This is the only module the CLI and
``flexsym.load`` reach into derive/ and templates/ through, and only for such configurations.
"""
from __future__ import annotations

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
        if progress:
            progress(f"{cfg.name}: not the committed configuration; generating into {folder}")
        codegen.generate_into(cfg, folder, progress)
    return folder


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
