"""Writing a calibration back as a new versioned design file.

The new file extends the calibrated design and lists only the calibrated blocks (each
written whole, so nothing of the parent's block survives by merging) with their
provenance. Files are created exclusively: an existing file is never overwritten, and a
file that does not validate is removed again, so a failed write leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from dashcad.errors import DashcadError, MachineError
from dashcad.params.resolve import SCHEMA_VERSION, extends_target, shown_path
from dashcad.paths import describe_os_error


def check_target(path: str | os.PathLike, suffixes: tuple[str, ...] = (".yaml", ".yml")) -> Path:
    """Fail early (before any work) if a new file cannot be created at ``path``."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.suffix.lower() not in suffixes:
        raise DashcadError(f"'{path}' must end in {' or '.join(suffixes)}\n  fix:  give a path like v5-cal.yaml")
    if p.exists():
        raise DashcadError(f"{shown_path(p)} already exists: a calibration is written to a new file, never over "
                           "an existing one\n  fix:  pick another name (e.g. add -cal2)")
    if parent.exists() and not parent.is_dir():
        raise DashcadError(f"cannot write '{path}': '{parent}' is a file, not a folder\n"
                           "  fix:  give a path inside a folder")
    if not parent.is_dir():
        raise DashcadError(f"cannot write '{path}': folder '{parent}' does not exist\n  fix:  create it first")
    if not os.access(parent, os.W_OK):
        raise MachineError(f"cannot write '{path}': the folder is not writable"
                           f"{' (a read-only file system)' if _read_only(parent) else ''}\n"
                           "  fix:  choose a folder you can write to")
    return p


def _umask() -> int:
    """The process's umask, read without changing it where Linux says it (setting it to
    read it would affect files other threads create meanwhile)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _read_only(folder: Path) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def create_exclusive(path: Path, data: bytes) -> None:
    """Write ``data`` to a new file ``path``, atomically, with the permissions the user's
    umask gives new files; DashcadError if it exists, MachineError (naming ``path``) if
    it cannot be written."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    except OSError as e:
        e.filename = None
        raise MachineError(describe_os_error(e, f"cannot write {shown_path(path)}")) from e
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600: a data file is as readable as any other
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        try:
            os.link(tmp, path)  # fails if path exists: never overwrite
        except FileExistsError:
            raise DashcadError(f"{shown_path(path)} already exists\n  fix:  pick another name") from None
    except OSError as e:
        e.filename = None
        raise MachineError(describe_os_error(e, f"cannot write {shown_path(path)}")) from e
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def extends_name(parent: Path, child: Path) -> str:
    """How ``child`` names ``parent`` in its ``extends``: the bare name when that finds it
    (beside it, or a shipped design), else a relative path."""
    found = extends_target(parent.stem, child, child.resolve().parent)  # beside it, or a shipped design
    if parent.resolve().parent == child.resolve().parent or (found and found.resolve() == parent.resolve()):
        return parent.stem
    return os.path.relpath(parent.resolve(), child.resolve().parent)


def design_text(parent, child: Path, blocks: dict[str, Any], comments: list[str], description: str) -> str:
    head = "".join(f"# {c}\n" for c in comments)
    top = yaml.safe_dump({"schema_version": SCHEMA_VERSION, "extends": extends_name(parent.path, child),
                          "description": description}, sort_keys=False, width=100)
    body = yaml.safe_dump(blocks, sort_keys=False, width=100, default_flow_style=None)
    return head + top + "\n" + body


def write_design(parent, path: Path, blocks: dict[str, Any], comments: list[str], description: str,
                 load: Callable[[Path], Any], extra: dict[Path, bytes] | None = None) -> Any:
    """Create ``path`` extending design ``parent`` with ``blocks``, plus ``extra`` files
    (e.g. a learned correction beside it), and return the new design as loaded. Nothing
    is left behind if any file exists already or the new design does not validate."""
    made: list[Path] = []
    try:
        for p, data in (extra or {}).items():
            create_exclusive(p, data)
            made.append(p)
        create_exclusive(path, design_text(parent, path, blocks, comments, description).encode())
        made.append(path)
        return load(path)
    except BaseException:  # an invalid design, an existing file, an interrupt: leave nothing
        for p in made:
            p.unlink(missing_ok=True)
        raise
