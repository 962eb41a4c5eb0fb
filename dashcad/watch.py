"""Rebuild a design whenever one of its files changes, in one long-lived process.

The iterate loop of the thesis (change a few parameters, look, print) without paying for
an interpreter start, imports and every unchanged solid on each change: the process keeps
its memoised solids (:mod:`dashcad.geometry.memo`), the report's measured values and the
collision caches warm, so a rebuild costs what the change touches.

Files are compared by modification time, size and content hash (an editor that rewrites a
file with the same bytes triggers nothing); a change is built once the files have stood
still for one interval (an editor writing in bursts triggers one build). The watched set is the design's extends chain
(design file last) as of its last successful load; a file that cannot be read or parsed is
reported and watched until it is fixed. Nothing here prints: :func:`watch` yields events
and the caller shows them.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from dashcad.errors import DashcadError

Stamp = tuple[int, int, str] | None  # (mtime ns, size, sha256) or None: missing/unreadable


@dataclass(frozen=True)
class Event:
    """One pass of the loop: ``built`` (``result``: the build's), ``failed`` (``error``:
    what is wrong and how to fix it); ``changed``: the files that started it (none for the
    first build); ``seconds``:
    from noticing the change to the end of the rebuild."""

    kind: str
    changed: tuple[Path, ...]
    seconds: float
    result: object = None
    error: str = ""


def stamp(path: Path, old: Stamp = None) -> Stamp:
    """The file's stamp; its content is hashed again only when time or size moved."""
    try:
        st = path.stat()
        if old is not None and old[:2] == (st.st_mtime_ns, st.st_size):
            return old
        return st.st_mtime_ns, st.st_size, hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def changed_files(stamps: dict[Path, Stamp]) -> tuple[dict[Path, Stamp], tuple[Path, ...]]:
    """New stamps, and the files whose content (or presence) differs from ``stamps``."""
    new = {p: stamp(p, s) for p, s in stamps.items()}
    return new, tuple(p for p in stamps if _content(new[p]) != _content(stamps[p]))


def _content(s: Stamp):
    return None if s is None else s[2]


def watch(design_file: Path, load: Callable[[], object], build: Callable[[object], object],
          sources: Callable[[object], list[Path]], interval_s: float = 0.3,
          keep_going: Callable[[], bool] = lambda: True, sleep: Callable[[float], None] = time.sleep,
          first: bool = True) -> Iterator[Event]:
    """Build (when ``first``), then rebuild after every change of the watched files, until
    ``keep_going()`` is false. ``load()`` gives a validated design, ``build(design)`` builds
    it, ``sources(design)`` lists the files it was resolved from; a DashcadError from either
    is a ``failed`` event, never the end of the loop."""
    watched = [design_file]
    stamps = {p: stamp(p) for p in watched}
    pending: tuple[Path, ...] = (design_file,) if first else ()
    initial = first  # the first build is no file's change: its event names none
    while keep_going():
        if pending:
            t0 = time.perf_counter()
            changed, pending, initial = (() if initial else pending), pending, False
            stamps = {p: stamp(p, stamps.get(p)) for p in watched}  # what load() is about to read
            try:
                design = load()
                watched = list(dict.fromkeys([*sources(design), design_file]))
                stamps = {p: stamps[p] if p in stamps else stamp(p) for p in watched}
                result = build(design)
                yield Event("built", changed, time.perf_counter() - t0, result=result)
            except DashcadError as e:
                yield Event("failed", changed, time.perf_counter() - t0, error=e.render())
            pending = ()
            continue
        sleep(interval_s)
        stamps, pending = changed_files(stamps)
        while pending and keep_going():  # settle: an editor may still be writing
            sleep(interval_s)
            stamps, more = changed_files(stamps)
            if not more:
                break
            pending = tuple(dict.fromkeys(pending + more))
