"""Output paths of the CLI verbs: checked before any work, written atomically, never destroyed.

The rule for every ``--out``:

- a *directory* output (generate, sweep, report, export-c) refuses an existing file; into an
  existing directory it writes only its own files, each atomically (temporary file in the same
  directory + ``os.replace``), and leaves everything else there; ``force=True`` replaces the
  whole directory (atomically: built beside it, then swapped in);
- a *file* output (bode, simulate: a plot) must have a known suffix, refuses a directory or
  anything but a regular file in its place, and replaces a regular file atomically;
- a missing parent directory, one that cannot be written (permissions, read-only or immutable)
  or a file in the way is a one-line :class:`ConfigError` raised before any work.

    out = prepare_out_dir(args.out, force=args.force)    # validate first
    ...                                                   # compute
    write_text_atomic(out / "sweep.csv", text)            # then write, file by file
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from .errors import ConfigError

PLOT_SUFFIXES = (".png", ".svg", ".pdf")


def _probe_writable(folder: Path, what: str) -> None:
    """ConfigError unless a file can be created in ``folder`` (the probe is removed again)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".flexsym-probe.", dir=folder)
    except OSError as exc:
        raise ConfigError(f"{what}: cannot write into {folder}: "
                          f"{exc.strerror or exc.__class__.__name__}") from None
    os.close(fd)
    os.unlink(probe)


def _existing_parent(path: Path, what: str) -> Path:
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise ConfigError(f"{what}: parent directory {parent} does not exist")
    if not parent.is_dir():
        raise ConfigError(f"{what}: {parent} is not a directory")
    return parent


def prepare_out_dir(path, force: bool = False, what: str = "--out") -> Path:
    """Validate a directory output before any work; returns it as a Path (not created yet).

    Raises ConfigError when ``path`` is an existing non-directory, its parent is missing, or it
    (or, when it does not exist, its parent) cannot be written."""
    out = Path(path)
    if str(path) == "" or "\0" in str(path):
        raise ConfigError(f"{what}: empty or invalid path")
    if out.is_symlink() and not out.is_dir():
        raise ConfigError(f"{what}: {out} is a dangling symbolic link")
    if out.exists():
        if not out.is_dir():
            raise ConfigError(f"{what}: {out} exists and is not a directory (refusing to "
                              f"replace it)")
        _probe_writable(out, what)
        if force:
            _probe_writable(_existing_parent(out.resolve(), what), what)
        return out
    _probe_writable(_existing_parent(out, what), what)
    return out


def prepare_out_file(path, suffixes=PLOT_SUFFIXES, what: str = "--out") -> Path:
    """Validate a file output before any work: known suffix, parent writable, and nothing but
    a writable regular file (which will be replaced atomically) in its place."""
    out = Path(path)
    if str(path) == "" or "\0" in str(path):
        raise ConfigError(f"{what}: empty or invalid path")
    if suffixes and out.suffix.lower() not in suffixes:
        raise ConfigError(f"{what}: {out} must end in {', '.join(suffixes)}")
    if out.exists() or out.is_symlink():
        if out.is_dir():
            raise ConfigError(f"{what}: {out} is a directory")
        if out.is_symlink() or not out.is_file():
            raise ConfigError(f"{what}: {out} exists and is not a regular file")
        if not os.access(out, os.W_OK):
            raise ConfigError(f"{what}: {out} is not writable")
    _probe_writable(_existing_parent(out, what), what)
    return out


def ensure_dir(path: Path) -> Path:
    """Create a validated output directory (its parent exists) if it is not there yet."""
    path = Path(path)
    path.mkdir(exist_ok=True)
    return path


def _replace_via_temp(path, write, suffix=".tmp") -> Path:
    """``write(tmp)`` into a temporary file beside ``path``, then os.replace (never half a
    file at ``path``; the temporary file is removed on failure)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def write_bytes_atomic(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same directory + os.replace."""
    def write(tmp):
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    return _replace_via_temp(path, write)


def write_text_atomic(path, text: str) -> Path:
    """Write text to a temporary file beside ``path`` and replace it (readers never see half a
    file)."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def save_figure_atomic(fig, path, **kwargs) -> Path:
    """``fig.savefig`` into a temporary file beside ``path``, then os.replace."""
    return _replace_via_temp(path, lambda tmp: fig.savefig(tmp, **kwargs),
                             suffix=Path(path).suffix)


def move_into(stage, target, force: bool = False) -> Path:
    """Move the files of a finished staging folder into ``target``: each by an atomic rename
    (other files in ``target`` stay), or with ``force`` the folder as a whole."""
    stage, target = Path(stage), Path(target)
    if force:
        old = None
        if target.exists():
            old = target.parent / f".{target.name}.old.{os.getpid()}"
            os.replace(target, old)
        os.replace(stage, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return target
    ensure_dir(target)
    for entry in sorted(stage.iterdir()):
        os.replace(entry, target / entry.name)
    return target


def write_files(target, files: dict, force: bool = False) -> Path:
    """Write {name: text} into directory ``target``.

    Without ``force`` each file is written atomically and nothing else in ``target`` is touched;
    with ``force`` the directory is replaced as a whole by one holding exactly ``files``
    (built beside it, then swapped in by rename, so readers see the old or the new one)."""
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise ConfigError(f"{target} exists and is not a directory (refusing to replace it)")
    if not force:
        ensure_dir(target)
        for name, text in files.items():
            write_text_atomic(target / name, text)
        return target
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    os.chmod(tmp, 0o755)
    try:
        for name, text in files.items():
            (tmp / name).write_text(text)
        old = None
        if target.exists():
            old = target.parent / f".{target.name}.old.{os.getpid()}"
            os.replace(target, old)
        os.replace(tmp, target)
        if old is not None:
            shutil.rmtree(old)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target
