"""Names from files are names, not paths.

Every name that becomes part of a file or folder name (designs, materials, printers,
parts) must match :data:`SAFE_NAME`: one path component, no separators, no leading dot,
nothing a shell or a file system treats specially. :func:`safe_join` is the only way a
writer should turn such a name into a path: it joins under a root and proves the result
stays there (after resolving symbolic links), so no value in a parameter file can make
dashcad write outside its output folder.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from pathlib import Path

from dashcad.errors import DashcadError, MachineError

SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
NAME_RULE = ("a name must be 1 to 64 letters, digits, '-', '_' or '.', starting with a letter or a digit "
             "(it becomes part of a file name)")


def is_safe_name(name: object) -> bool:
    return isinstance(name, str) and SAFE_NAME.fullmatch(name) is not None


def safe_name_like(name: object) -> str:
    """A safe name close to ``name``: every unusable character replaced."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("._-")[:64] or "design1"


def safe_name_fix(name: object) -> str:
    """A fix for an unsafe name."""
    return f"rename it, e.g. '{safe_name_like(name)}'"


class UnsafePath(DashcadError):
    """A name that would lead outside the folder it is meant for."""


def safe_join(root: str | os.PathLike, *names: str) -> Path:
    """``root / name / ...`` for names that are each one safe path component (or a
    relative path of them, like ``print/palm.stl``), proven to lie under ``root``."""
    base = Path(root)
    parts: list[str] = []
    for name in names:
        for piece in str(name).replace("\\", "/").split("/"):
            if not is_safe_name(piece):
                raise UnsafePath(f"'{name}' cannot be used as a file name under {base}\n  rule: {NAME_RULE}\n"
                                 f"  fix:  {safe_name_fix(piece)}")
            parts.append(piece)
    out = base.joinpath(*parts)
    real_root = os.path.realpath(base)
    real = os.path.realpath(out)
    if os.path.commonpath([real_root, real]) != real_root:
        raise UnsafePath(f"{out} resolves to {real}, outside {base}\n"
                         "  fix:  remove the symbolic link that leads out of the output folder")
    return out


def check_new_file(path: str | os.PathLike, suffix: str | None = None) -> Path:
    """Fail early (before any work) if a file cannot be written at ``path``: the suffix,
    the parent folder (exists, is a folder, is writable: proven by creating and deleting
    a probe file), and the path itself (not a folder)."""
    p = Path(path)
    if suffix is not None and p.suffix.lower() != suffix:
        raise DashcadError(f"'{path}' must be a {suffix} file\n  fix:  give a path ending in {suffix}")
    if p.is_dir():
        example = p / ("picture" + (suffix or ""))
        raise DashcadError(f"cannot write '{path}': it is a folder\n  fix:  give a file name, e.g. {example}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        what = "is a file, not a folder" if parent.exists() else "does not exist"
        raise DashcadError(f"cannot write '{path}': '{parent}' {what}\n  fix:  create the folder first or "
                           "choose another path")
    try:
        fd, probe = tempfile.mkstemp(prefix=".dashcad-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise MachineError(f"cannot write in '{parent}': {e.strerror or e}\n  fix:  choose a writable location") from e
    if p.exists() and not os.access(p, os.W_OK):
        raise MachineError(f"cannot write '{path}': permission denied\n  fix:  choose a writable location")
    return p


def check_folder(path: str | os.PathLike, option: str = "--out") -> Path:
    """Fail early (before any work) if a folder cannot be made or written at ``path``: its
    nearest existing ancestor must be a folder dashcad can write in (proven with a probe)."""
    p = Path(path)
    base = p
    while not base.exists() and base != base.parent:
        base = base.parent
    if not base.is_dir():
        raise MachineError(f"cannot make folder '{path}': '{base}' is a file, not a folder\n"
                           f"  fix:  choose another folder ({option} DIR)")
    try:
        fd, probe = tempfile.mkstemp(prefix=".dashcad-probe-", dir=base)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise MachineError(f"cannot write in '{base}' (for '{path}'): {e.strerror or e}\n"
                           f"  fix:  choose a folder you can write to ({option} DIR)") from e
    return p


def describe_os_error(e: OSError, doing: str, option: str | None = None) -> str:
    """One line for an operating-system error, with what to do about it. ``option`` is the
    command's output option the fix may suggest (None: the command has none)."""
    import errno
    name = getattr(e, "filename", None)
    where = f" ({name})" if name and str(name) not in doing else ""
    other = f"choose another folder ({option})" if option else "choose another folder"
    fixes = {
        errno.ENOSPC: f"free some disk space, or {other}, and run again",
        errno.EDQUOT: "free some space in your quota and run again",
        errno.EACCES: f"{other} that you can write to, or fix its permissions",
        errno.EPERM: f"{other} that you can write to, or fix its permissions",
        errno.EROFS: f"the file system is read-only: {other}",
        errno.ENOTDIR: f"a part of the path is a file, not a folder: {other}",
        errno.EEXIST: "a file of that name is in the way: remove it or choose another folder",
        errno.EISDIR: "a folder of that name is in the way: remove it or choose another folder",
        errno.ENOENT: f"check the path: create its parent folder, or {other}",
        errno.ENAMETOOLONG: "use a shorter path",
        errno.EMFILE: "too many open files: raise the limit (ulimit -n) and run again",
        errno.ENOMEM: "the machine is out of memory: close other programs and run again",
    }
    fix = fixes.get(e.errno, "check the folder and run again")
    return f"{doing}{where}: {e.strerror or e}\n  fix:  {fix}"


def replace_atomically(path: Path, data: bytes) -> None:
    """Put ``data`` at ``path`` whole or not at all: a temporary file beside it, then a
    rename over it. On any failure the temporary file is removed and the error raised
    (OSError), with no file name, so the caller names the file meant."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{os.urandom(4).hex()}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException as e:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        if isinstance(e, OSError):
            e.filename = None
        raise


def pid_alive(pid: int) -> bool:
    """A process of that id exists (one we may not signal counts; an impossible id does not)."""
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):
        return False
    except PermissionError:
        return True
    return True
