"""The build pipeline: design -> print files (and simulation model) in ``out/<design>/``.

Output is written to a temporary folder beside the final one and swapped into place only
when everything succeeded, so a failed build leaves the previous outputs untouched. A
build whose inputs (dashcad version, resolved parameters, targets, options) match the
manifest already in place, with every file's hash intact, is skipped: same parameters,
same bytes, near-instant.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from dashcad import __version__
from dashcad.errors import DashcadError, ExportError
from dashcad.params import Design

TARGETS = ("print", "sim")
Progress = Callable[[str, int, int], None]


def _quiet(stage: str, done: int, total: int) -> None:
    pass


@dataclass
class BuildOptions:
    out_dir: Path = Path("out")
    only: str | None = None  # "print" or "sim"; None builds both
    collision: str = "coacd"  # "coacd" or "hull"
    jobs: int | None = None  # CoACD processes; None = all cores
    cache_dir: Path | None = None  # CoACD cache; None = the user's cache folder
    force: bool = False
    preview: bool = True

    @property
    def targets(self) -> tuple[str, ...]:
        return TARGETS if self.only is None else (self.only,)

    def targets_for(self, design) -> tuple[str, ...]:
        """The targets to build: families without a simulation model (coupon studies)
        build only print files unless sim is asked for explicitly (an error then)."""
        from dashcad import families
        if self.only is None and not getattr(families.get(design.family).SESSION, "has_sim", True):
            return ("print",)
        return self.targets


@dataclass
class BuildResult:
    out: Path
    manifest: dict
    up_to_date: bool
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    collision_stats: dict = field(default_factory=dict)


def build_key(design: Design, opts: BuildOptions, target: str) -> str:
    blob = {"dashcad": __version__, "params": design.params_hash, "target": target,
            "collision": opts.collision if target == "sim" else None, "preview": opts.preview}
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _intact(folder: Path, files: dict[str, str]) -> bool:
    for rel, digest in files.items():
        p = folder / rel
        if not p.is_file() or sha256_file(p) != digest:
            return False
    return True


def read_manifest(folder: Path) -> dict | None:
    try:
        return json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError):
        return None


def _target_files(manifest: dict, target: str) -> dict[str, str]:
    return {k: v for k, v in manifest.get("files", {}).items() if manifest.get("file_targets", {}).get(k) == target}


def build(design: Design, opts: BuildOptions, progress: Progress | None = None) -> BuildResult:
    progress = progress or _quiet
    final = Path(opts.out_dir) / design.name
    keys = {t: build_key(design, opts, t) for t in TARGETS}
    old = read_manifest(final)
    reusable = {}
    if old is not None and not opts.force:
        for t in TARGETS:
            sec = old.get("targets", {}).get(t)
            if sec and sec.get("key") == keys[t] and _intact(final, _target_files(old, t)):
                reusable[t] = sec
        if all(t in reusable for t in opts.targets_for(design)):
            return BuildResult(final, old, up_to_date=True)

    Path(opts.out_dir).mkdir(parents=True, exist_ok=True)
    tmp = Path(opts.out_dir) / f".{design.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    result = BuildResult(final, {}, up_to_date=False)
    try:
        manifest = {
            "dashcad": __version__,
            "design": design.name,
            "family": design.family,
            "params_hash": design.params_hash,
            "sources": [str(p) for p in design.resolved.chain],
            "targets": {},
        }
        file_targets: dict[str, str] = {}
        from dashcad import families
        session = families.session(design, opts, progress)
        targets = opts.targets_for(design)
        if "sim" in targets:
            session.start_sim()  # CoACD runs in the background while the print files are written
        background: list = []
        for t in targets:
            t0 = time.perf_counter()
            section = _build_target(session, t, tmp, opts, progress, result, background)
            section["key"] = keys[t]
            manifest["targets"][t] = section
            result.timings[t] = time.perf_counter() - t0
        for job in background:  # the preview, drawn while the sim target was built
            job.join()
            if job.error is not None:
                raise job.error
        for t in targets:
            for rel in _files_under(tmp, t):
                file_targets[rel] = t
        # keep the other target's outputs when they are still current
        for t, sec in reusable.items():
            if t in targets:
                continue
            for rel in _target_files(old, t):
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(final / rel, tmp / rel)
                file_targets[rel] = t
            manifest["targets"][t] = sec
        manifest["warnings"] = result.warnings
        manifest["files"] = {rel: sha256_file(tmp / rel) for rel in sorted(file_targets)}
        manifest["file_targets"] = {rel: file_targets[rel] for rel in sorted(file_targets)}
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
        _swap(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    result.manifest = manifest
    return result


def _files_under(root: Path, target: str) -> list[str]:
    base = root / target
    out = [str(p.relative_to(root)) for p in sorted(base.rglob("*")) if p.is_file()] if base.is_dir() else []
    if target == "print" and (root / "preview.png").is_file():
        out.append("preview.png")
    return out


def _swap(tmp: Path, final: Path) -> None:
    old = final.with_name(f".{final.name}.old-{os.getpid()}")
    try:
        if final.exists():
            final.rename(old)
        tmp.rename(final)
    except OSError as e:
        if old.exists() and not final.exists():
            old.rename(final)
        raise ExportError(f"cannot move the build into {final}: {e.strerror or e}") from e
    shutil.rmtree(old, ignore_errors=True)


class _Background:
    """A thread that keeps its exception for the caller (pictures render in parallel
    with the simulation export: MuJoCo's renderer runs outside the GIL)."""

    def __init__(self, fn, *args):
        import threading
        self.error = None

        def run():
            try:
                fn(*args)
            except BaseException as e:  # noqa: BLE001 - re-raised by the build
                self.error = e
        self.thread = threading.Thread(target=run, daemon=True)
        self.thread.start()

    def join(self) -> None:
        self.thread.join()


def _build_target(session, target: str, out: Path, opts: BuildOptions, progress: Progress,
                  result: BuildResult, background: list) -> dict:
    design = session.design
    if target == "print":
        progress("geometry", 0, 1)
        parts = session.parts()
        progress("geometry", 1, 1)
        from dashcad.export.printfiles import write_print
        progress("print files", 0, 1)
        section = write_print(parts, design.params, design.name, out)
        progress("print files", 1, 1)
        result.warnings += session.print_warnings()
        if opts.preview:
            from dashcad.export.preview import write_preview
            args = (parts, design.params, out / "preview.png", design.name, opts.cache_dir)
            if "sim" in opts.targets_for(design):
                background.append(_Background(write_preview, *args))
            else:
                progress("preview", 0, 1)
                write_preview(*args)
                progress("preview", 1, 1)
        section["params_hash"] = design.params_hash
        return section
    if target == "sim":
        section = session.write_sim(out, result)
        section["params_hash"] = design.params_hash
        return section
    raise DashcadError(f"unknown build target '{target}' (use print or sim)")
