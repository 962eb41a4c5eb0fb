"""What the outputs depend on besides the parameters: this copy of dashcad's code and the
versions of the libraries that shape the bytes. A build is up to date only if both are
the same as when it was written, so editing the code (a new fingertip shape, a fix) or
upgrading the geometry kernel rebuilds, and a sweep's workers must agree on it."""

from __future__ import annotations

import functools
import hashlib
from importlib import metadata
from pathlib import Path

LIBRARIES = ("manifold3d", "numpy", "mujoco", "trimesh", "scipy")  # geometry, numbers, checks, covers' fits
CODE = {".py", ".js", ".css", ".json", ".yaml"}  # what shapes outputs (not READMEs, editor backups)


@functools.cache
def code_fingerprint() -> str:
    """This package's :func:`package_fingerprint`, computed once per process (a running
    process runs the code it loaded)."""
    return package_fingerprint(Path(__file__).resolve().parent)


def package_fingerprint(root: Path) -> str:
    """A hash of the code and data files under ``root`` (by path and content; not byte-code
    caches, hidden files or docs) and of the libraries' versions."""
    h = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in CODE and p.is_file()
                       and not any(part.startswith((".", "__pycache__")) for part in p.relative_to(root).parts)):
        try:
            data = path.read_bytes()
        except OSError as e:  # an unreadable file counts as changed, not as a crash
            data = f"<unreadable: {e.strerror}>".encode()
        h.update(path.relative_to(root).as_posix().encode() + b"\0" + data + b"\0")
    for lib in LIBRARIES:
        try:
            h.update(f"{lib}={metadata.version(lib)}\0".encode())
        except metadata.PackageNotFoundError:
            h.update(f"{lib}=none\0".encode())
    return h.hexdigest()[:16]
