"""The output folder's life cycle: a lock per design, the crash-safe swap, and recovery.

``out/<design>`` is only ever replaced whole. A build writes ``out/.<design>.tmp-<pid>``
and, when it is complete (its manifest written last), swaps it in:

* with ``renameat2(RENAME_EXCHANGE)`` (Linux 3.15+, most file systems) the two folders
  trade places in one atomic step, so at every instant ``out/<design>`` is the old or the
  new build; the old one, now under the temporary name, is then deleted;
* where that is not available, by two renames (old aside to ``.<design>.old-<pid>``, new
  into place). A kill between them leaves no ``out/<design>``; the next build of that
  design restores the newest complete build before anything else.

Every build of a design holds ``out/.<design>.lock`` (``flock``) from before it looks at
the outputs until the swap is done: a second build waits for the first (saying so), then
usually finds the outputs up to date. Under the lock, leftovers of killed builds
(temporary, set-aside and rehearsal folders) are removed.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import os
import re
import shutil
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from dashcad.errors import DashcadError
from dashcad.faults import checkpoint
from dashcad.paths import pid_alive


class Busy(DashcadError):
    """Another build of the same design holds its lock."""

    exit_code = 1


def temp_folder(out_dir: Path, name: str) -> Path:
    return out_dir / f".{name}.tmp-{os.getpid()}"


def scratch_folder(out_dir: Path, name: str) -> Path:
    """Where a running process rehearses a build of ``name`` (see build.warm)."""
    return out_dir / f".{name}.warm-{os.getpid()}"


def leftovers(out_dir: Path, name: str) -> list[Path]:
    """Temporary and set-aside folders of earlier builds of ``name`` (newest first); a
    rehearsal folder only once its process is gone (a running watcher builds in it
    without the design's lock)."""
    pattern = re.compile(rf"^\.{re.escape(name)}\.(tmp|old|warm)-(\d+)$")
    try:
        found = [p for p in out_dir.iterdir()
                 if (m := pattern.match(p.name)) and not (m.group(1) == "warm" and pid_alive(int(m.group(2))))]
    except OSError:
        return []
    return sorted(found, key=lambda p: (p.name.split(".")[-1].startswith("tmp"), _mtime(p)), reverse=True)


def _mtime(p: Path) -> float:
    try:
        return p.stat().st_mtime
    except OSError:
        return 0.0


@contextmanager
def design_lock(out_dir: Path, name: str, wait_s: float, waiting: Callable[[str], None]) -> Iterator[None]:
    """Hold ``out/.<name>.lock`` (waiting up to ``wait_s`` for another build of it)."""
    path = out_dir / f".{name}.lock"
    deadline = time.monotonic() + wait_s
    told = False
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            if time.monotonic() >= deadline:
                raise Busy(f"another dashcad build of {name} ({holder}) is writing {out_dir / name}\n"
                           "  fix:  wait for it to finish (or stop it), then build again") from None
            if not told:
                waiting(f"waiting for another build of {name} ({holder}) to finish")
                told = True
            time.sleep(0.2)
            continue
        try:  # the file may have been removed by the holder we waited for: lock the new one
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        with suppress(OSError):
            os.unlink(path)  # while still holding it: a waiter then retries on a fresh file
        os.close(fd)


def _holder(fd: int) -> str:
    try:
        pid = os.pread(fd, 32, 0).decode(errors="replace").strip()
    except OSError:
        pid = ""
    return f"process {pid}" if pid.isdigit() else "another process"


def recover(out_dir: Path, name: str, complete: Callable[[Path], bool]) -> list[str]:
    """Under the lock: finish a swap that was interrupted (restore the newest complete
    build when ``out/<name>`` is missing), then delete every leftover. Returns notes."""
    final = out_dir / name
    notes = []
    found = leftovers(out_dir, name)
    if found and not final.exists():
        for p in found:
            if complete(p):
                p.rename(final)
                notes.append(f"restored {final} from an interrupted build")
                break
    removed = 0
    for p in leftovers(out_dir, name):
        shutil.rmtree(p, ignore_errors=True)
        removed += 1
    if removed:
        notes.append(f"removed {removed} temporary folder{'s' if removed > 1 else ''} of an interrupted build "
                     f"of {name}")
    return notes


def swap_in(tmp: Path, final: Path) -> None:
    """Put the complete build ``tmp`` at ``final``; the previous build is deleted."""
    if not final.exists() and not final.is_symlink():
        os.rename(tmp, final)
        checkpoint("swapped")
        return
    if exchange(tmp, final):
        checkpoint("swapped")
        shutil.rmtree(tmp, ignore_errors=True)  # now the previous build
        return
    old = final.with_name(f".{final.name}.old-{os.getpid()}")
    os.rename(final, old)
    checkpoint("swap-half")
    try:
        os.rename(tmp, final)
    except OSError:
        os.rename(old, final)
        raise
    checkpoint("swapped")
    shutil.rmtree(old, ignore_errors=True)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where that is not supported.
    ``DASHCAD_NO_EXCHANGE=1`` forces the two-rename path (for its tests)."""
    if os.environ.get("DASHCAD_NO_EXCHANGE"):
        return False
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
        return False
    raise OSError(err, os.strerror(err), str(b))
