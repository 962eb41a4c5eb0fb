"""Build many designs: each on a worker of an executor, one record per design, a journal
that survives a killed sweep, and an index of the results.

The sweep folder holds ``builds/<design>/`` (each an ordinary build), ``journal.jsonl``
(one line per finished design, appended as it finishes), ``index.csv`` and ``index.json``
(rewritten atomically as the sweep goes and at its end). Re-running a sweep rebuilds
nothing whose inputs and outputs are unchanged (the build checks its manifest and every
file's hash) and reuses the journal's validation and score for it. A killed sweep leaves
finished designs complete and unfinished ones absent: every build is written to a
temporary folder and swapped in whole.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import shutil
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from dashcad.errors import DashcadError, MachineError
from dashcad.search import index
from dashcad.search.worker import OK, Item, SweepConfig, run_item

Progress = Callable[[int, int, dict], None]  # (finished, total, the record just finished)
INDEX_EVERY_S = 5.0


@dataclass
class SweepResult:
    records: list[dict]  # in the order of the items
    seconds: float

    def count(self, *status: str) -> int:
        return sum(r["status"] in status for r in self.records)


class Journal:
    """Append-only JSON lines, one record per finished design; the last line of a killed
    sweep may be cut short and is ignored."""

    def __init__(self, path: Path):
        self.path = path

    def load(self) -> dict[str, dict]:
        out: dict[str, dict] = {}
        try:
            lines = self.path.read_text(encoding="utf-8").splitlines()
        except OSError:
            return out
        for line in lines:
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            if isinstance(rec, dict) and "name" in rec:
                out[rec["name"]] = rec
        return out

    def append(self, rec: dict) -> None:
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(json.dumps(rec, sort_keys=True) + "\n")
            f.flush()


def no_links(folder: Path) -> None:
    """Refuse a sweep folder holding a symbolic link: the journal, the index, the design
    files and the builds are written only inside the folder."""
    try:
        links = sorted(p.name for p in Path(folder).iterdir() if p.is_symlink())
    except OSError:
        return  # not there yet (or unreadable: writing it says so)
    if links:
        raise MachineError(f"{Path(folder) / links[0]} is a symbolic link: a sweep writes only inside its folder "
                           f"{folder}\n  fix:  remove the link{'s' if len(links) > 1 else ''} "
                           f"({', '.join(links)}), or give the sweep another --out")


@contextlib.contextmanager
def exclusive(folder: Path) -> Iterator[None]:
    """One sweep at a time in a folder (released even when the process is killed)."""
    import fcntl
    no_links(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise DashcadError(f"another sweep is running in {folder}\n"
                               "  fix:  wait for it, or give this one another --out") from None
        yield


def clear_leftovers(builds: Path, names: list[str]) -> int:
    """Remove the temporary folders a killed build left beside its outputs."""
    n = 0
    for name in names:
        for p in builds.glob(f".{name}.*-*"):
            if p.is_dir() and (".tmp-" in p.name or ".old-" in p.name):
                shutil.rmtree(p, ignore_errors=True)
                n += 1
    return n


def items_for(designs: list[tuple[str, str]], prior: dict[str, dict]) -> list[Item]:
    """Sweep items from (name, design file) pairs; names must be unique."""
    seen: dict[str, str] = {}
    for name, path in designs:
        if name in seen and seen[name] != path:
            raise DashcadError(f"two designs are named {name} ({seen[name]} and {path})\n"
                               "  fix:  rename one: builds are stored by design name")
        seen[name] = path
    return [Item(name, path, prior.get(name)) for name, path in dict(designs).items()]


class Runner:
    """Builds batches of designs through an executor into one sweep folder, journalling
    every record as it arrives (a sweep is one batch; a search runs many)."""

    def __init__(self, cfg: SweepConfig, executor, load: Callable):
        self.cfg, self.executor, self.load = cfg, executor, load
        Path(cfg.out).mkdir(parents=True, exist_ok=True)
        self.journal = Journal(Path(cfg.out) / "journal.jsonl")
        self.prior = self.journal.load()
        self.records: dict[str, dict] = {}

    def run(self, designs: list[tuple[str, str]], progress: Progress | None = None,
            on_record: Callable[[list[dict]], None] | None = None) -> list[dict]:
        """Records of ``designs``, in their order."""
        items = items_for(designs, {**self.prior, **self.records})
        clear_leftovers(self.cfg.builds, [it.name for it in items])
        out: list[dict | None] = [None] * len(items)
        fn = functools.partial(run_item, self.load, self.cfg)
        last = time.perf_counter()
        for n, (i, rec) in enumerate(self.executor.map(fn, items), start=1):
            if isinstance(rec, BaseException):
                rec = {"name": items[i].name, "design": items[i].design, "status": "failed",
                       "message": f"{type(rec).__name__}: {rec}"}
            out[i] = self.records[rec["name"]] = rec
            self.journal.append(rec)
            if progress:
                progress(n, len(items), rec)
            if on_record and time.perf_counter() - last > INDEX_EVERY_S:
                on_record([r for r in out if r is not None])
                last = time.perf_counter()
        return [r for r in out if r is not None]


def run_sweep(designs: list[tuple[str, str]], cfg: SweepConfig, executor, load: Callable,
              progress: Progress | None = None, meta: dict | None = None) -> SweepResult:
    """Build every design through ``executor``; write the journal and the index."""
    out = Path(cfg.out)
    t0 = time.perf_counter()
    with exclusive(out):
        runner = Runner(cfg, executor, load)
        records = runner.run(designs, progress, lambda done: index.write(out, done, cfg, meta))
        index.write(out, records, cfg, meta)
        _sync(out / "journal.jsonl")
    return SweepResult(records, time.perf_counter() - t0)


def _sync(path: Path) -> None:
    with contextlib.suppress(OSError), open(path, "rb") as f:
        os.fsync(f.fileno())


def ok(rec: dict) -> bool:
    return rec.get("status") in OK
