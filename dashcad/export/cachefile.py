"""Cache entries that heal: each file is a magic word, the SHA-256 of what follows, and
an ``.npz`` holding the arrays and a record of their kind, format version and key.
:func:`load` proves all of them (any flipped byte anywhere fails the checksum; the caller
then checks what the arrays mean); anything that fails is :class:`Damaged`, and the
caller deletes it, warns once and recomputes. Entries are written to a temporary name and
renamed into place, so a reader never sees half an entry.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path

import numpy as np

from dashcad.paths import pid_alive, replace_atomically

META = "__meta__"
MAGIC = b"DASHCAD1"  # then 32 bytes of SHA-256, then the npz
MAX_ENTRY_BYTES = 256 * 1024 * 1024


class Damaged(Exception):
    """A cache entry that cannot be used; the message says why."""


def digest(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name} {a.dtype.str} {a.shape}\n".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def save(path: Path, arrays: dict[str, np.ndarray], kind: str, version: int, key: str) -> None:
    """Write an entry atomically (temporary file, then rename); OSError if it cannot."""
    meta = {"kind": kind, "version": version, "key": key, "sha256": digest(arrays)}
    buf = io.BytesIO()
    np.savez(buf, **{META: np.array(json.dumps(meta, sort_keys=True))}, **arrays)
    body = buf.getvalue()
    replace_atomically(path, MAGIC + hashlib.sha256(body).digest() + body)


def load(path: Path, kind: str, version: int, key: str) -> dict[str, np.ndarray]:
    """The arrays of a proven entry, or :class:`Damaged`."""
    size = path.stat().st_size
    if size == 0:
        raise Damaged("the file is empty")
    if size > MAX_ENTRY_BYTES:
        raise Damaged(f"it is {size} bytes, larger than any entry")
    data = path.read_bytes()
    if not data.startswith(MAGIC) or len(data) < len(MAGIC) + 32:
        raise Damaged("it is not a dashcad cache entry (or one of an older format)")
    stored, body = data[len(MAGIC):len(MAGIC) + 32], data[len(MAGIC) + 32:]
    if hashlib.sha256(body).digest() != stored:
        raise Damaged("its checksum does not match its contents (truncated or altered)")
    try:
        with np.load(io.BytesIO(body), allow_pickle=False) as z:
            arrays = {name: z[name] for name in z.files}
    except Exception as e:  # noqa: BLE001 - truncated or garbled files raise many kinds
        raise Damaged(f"not a readable archive ({type(e).__name__}: {str(e)[:80]})") from e
    if META not in arrays:
        raise Damaged("it carries no format record")
    try:
        meta = json.loads(str(arrays.pop(META)))
    except ValueError as e:
        raise Damaged("its format record is garbled") from e
    if not isinstance(meta, dict) or meta.get("kind") != kind or meta.get("version") != version:
        raise Damaged(f"it is not a {kind} entry of format {version}")
    if meta.get("key") != key:
        raise Damaged("it was stored under another key")
    if meta.get("sha256") != digest(arrays):
        raise Damaged("its checksum does not match its contents")
    return arrays


def remove_stale_temps(folder: Path) -> None:
    """Delete half-written entries (``.<file name>.<pid>-<id>.tmp``, as
    :func:`dashcad.paths.replace_atomically` names them) of processes that are gone."""
    try:
        found = list(folder.glob(".*.tmp"))
    except OSError:
        return
    for p in found:
        pid = p.name.rsplit(".", 2)[-2].split("-")[0] if p.name.count(".") >= 3 else ""
        if pid.isdigit() and int(pid) != os.getpid() and not pid_alive(int(pid)):
            p.unlink(missing_ok=True)


def heal(path: Path, reason: str, what: str) -> str:
    """Delete a damaged entry; the warning to report (once)."""
    try:
        path.unlink(missing_ok=True)
        done = "deleted it and recomputed"
    except OSError as e:
        done = f"could not delete it ({e.strerror or e}); recomputed"
    return f"damaged {what} cache entry {path} ({reason}): {done}"
