"""The build pipeline: design -> print files (and simulation model) in ``out/<design>/``.

Output is written to a temporary folder beside the final one and swapped into place only
when everything succeeded (crash-safe, see :mod:`dashcad.outdir`), so a failed or killed
build leaves the previous outputs untouched. A build whose inputs (dashcad version,
resolved parameters, targets, options) match the manifest already in place, with every
file's hash intact, is skipped: same parameters, same bytes, near-instant. A build that
fell back to a convex hull where CoACD failed is never taken as up to date.

Errors of the machine (a folder that cannot be written, a full disk, no OpenGL for the
preview) are :class:`~dashcad.errors.MachineError` messages. ``DASHCAD_KILL_AT=<stage>``
(one of :data:`STAGES`) kills the build at that stage, for the fault-injection tests.
"""

from __future__ import annotations

import dataclasses
import errno
import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from dashcad import __version__
from dashcad.errors import DashcadError, ExportError, MachineError
from dashcad.export import collision as col
from dashcad.export import painter
from dashcad.export.preview import draw_preview
from dashcad.export.printfiles import write_print
from dashcad.export.simfiles import write_sim
from dashcad.faults import checkpoint
from dashcad.fingerprint import code_fingerprint
from dashcad.outdir import design_lock, recover, scratch_folder, swap_in, temp_folder
from dashcad.params import Design
from dashcad.params.resolve import shown_path, source_name
from dashcad.paths import describe_os_error, is_safe_name, safe_join
from dashcad.report import REPORT, draft_report, finish_report

TARGETS = ("print", "sim")
# where DASHCAD_KILL_AT can stop a build, in order ("coacd-running": while a CoACD worker
# runs; "swap-half": between the two renames of the fallback swap)
STAGES = ("locked", "recovered", "temp-created", "coacd-running", "print-written", "sim-written", "preview-drawn",
          "report-written", "manifest-written", "swap-half", "swapped", "done")
Progress = Callable[[str, int, int], None]


def _quiet(stage: str, done: int, total: int) -> None:
    pass


@dataclass
class BuildOptions:
    out_dir: Path = Path("out")
    only: str | None = None  # "print" or "sim"; None builds both
    collision: str = "construct"  # "construct" (covers from the CSG, CoACD where they fail), "coacd" or "hull"
    jobs: int | None = None  # CoACD processes; None = all cores
    cache_dir: Path | None = None  # CoACD cache; None = the user's cache folder
    force: bool = False
    preview: bool = True
    report: bool = True  # out/<design>/report.html (dashcad.report)
    lock_wait_s: float = 3600.0  # how long to wait for another build of the same design

    @property
    def targets(self) -> tuple[str, ...]:
        return TARGETS if self.only is None else (self.only,)

    def targets_for(self, design) -> tuple[str, ...]:
        """The targets to build: families without a simulation model (coupon studies)
        build only print files unless sim is asked for explicitly (an error then)."""
        if self.only is None and not design.family.has_sim:
            return ("print",)
        if "sim" in self.targets and not design.family.has_sim:
            raise DashcadError(f"{design.name} is a {design.family.name} design: it has no simulation model\n"
                               f"  fix:  build it with 'dashcad build {design.name} --only print'")
        return self.targets


@dataclass
class BuildResult:
    out: Path
    manifest: dict
    up_to_date: bool
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    collision_stats: dict = field(default_factory=dict)
    notices: list[str] = field(default_factory=list)  # the cache and the output folder; not in the manifest


def warm(design: Design, opts: BuildOptions) -> None:
    """Rehearse the build of ``design``: build it in full into a scratch folder of the
    output folder (``out/.<design>.warm-<pid>``) and delete that. A process that stays
    running (``build --watch``) then holds everything a rebuild reuses (the memoised
    solids, collision envelopes and covers, the simulator's processed meshes, the
    preview's helper, the writers' modules), so the first change costs only what it
    touches, as every later one does. Nothing stays written; a rehearsal that fails (a
    full disk) only leaves the first change slower, and the real build reports it."""
    scratch = scratch_folder(Path(opts.out_dir), design.name)
    try:
        build(design, dataclasses.replace(opts, out_dir=scratch, force=True))
    except (DashcadError, OSError):
        pass
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def build_key(design: Design, opts: BuildOptions, target: str) -> str:
    blob = {"dashcad": __version__, "code": code_fingerprint(), "params": design.params_hash, "target": target,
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
        try:
            p = safe_join(folder, rel)
            if not p.is_file() or sha256_file(p) != digest:
                return False
        except (OSError, DashcadError):
            return False
    return True


def read_manifest(folder: Path) -> dict | None:
    """The manifest of a build folder, or None if it is missing or not a manifest."""
    try:
        m = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = (isinstance(m, dict) and isinstance(m.get("targets"), dict) and isinstance(m.get("files"), dict)
          and isinstance(m.get("file_targets"), dict)
          and all(isinstance(k, str) and isinstance(v, str) and all(is_safe_name(c) for c in k.split("/"))
                  for k, v in m["files"].items())
          and all(isinstance(v, dict) for v in m["targets"].values()))
    return m if ok else None


def is_complete(folder: Path) -> bool:
    """A build folder whose manifest is whole and whose every file matches it."""
    m = read_manifest(folder)
    return m is not None and _intact(folder, m["files"])


def _target_files(manifest: dict, target: str) -> dict[str, str]:
    return {k: v for k, v in manifest.get("files", {}).items() if manifest.get("file_targets", {}).get(k) == target}


def cannot_write(e: OSError, design: Design, out_dir: Path) -> str:
    return describe_os_error(e, f"cannot write the build of {design.name} in {out_dir}", "--out DIR")


def build(design: Design, opts: BuildOptions, progress: Progress | None = None) -> BuildResult:
    """Build ``design`` into ``opts.out_dir/<design>`` (or find it up to date)."""
    progress = progress or _quiet
    out_dir = Path(opts.out_dir)
    final = safe_join(out_dir, design.name)
    targets = opts.targets_for(design)
    keys = {t: build_key(design, opts, t) for t in TARGETS}
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        lock = design_lock(out_dir, design.name, opts.lock_wait_s, lambda msg: progress(msg, 0, 1))
        lock.__enter__()
    except OSError as e:
        if e.errno in (errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EDQUOT):  # fine if up to date
            old = read_manifest(final)
            if old is not None and not opts.force and all(t in _reusable(old, final, keys) for t in targets) \
                    and (not opts.report or _report_intact(old, final)):
                return BuildResult(final, old, up_to_date=True)
        raise MachineError(cannot_write(e, design, out_dir)) from e
    try:
        checkpoint("locked")
        notes = recover(out_dir, design.name, is_complete)
        col.remove_stale_temp()
        checkpoint("recovered")
        return _locked_build(design, opts, progress, final, keys, notes)
    except OSError as e:
        raise MachineError(cannot_write(e, design, out_dir)) from e
    finally:
        lock.__exit__(None, None, None)


def _locked_build(design: Design, opts: BuildOptions, progress: Progress, final: Path, keys: dict[str, str],
                  notes: list[str]) -> BuildResult:
    old = read_manifest(final)
    if old is None and (final.exists() or final.is_symlink()) and not _replaceable(final):
        raise MachineError(f"{final} is in the way: it is not a dashcad build (it holds no manifest.json)\n"
                           "  fix:  move it away, or build into another folder (--out DIR)")
    sources = [source_name(p, design.root, final.parent) for p in design.resolved.chain]
    replaced = _other_source(old, sources, final)
    reusable = _reusable(old, final, keys) if old is not None and not opts.force and not replaced else {}
    targets = opts.targets_for(design)
    if all(t in reusable for t in targets) and (not opts.report or _report_intact(old, final)):
        return BuildResult(final, old, up_to_date=True, notices=notes)
    tmp = temp_folder(final.parent, design.name)
    tmp.mkdir()
    checkpoint("temp-created")
    result = BuildResult(final, {}, up_to_date=False, notices=notes)
    background: list[painter.Drawing] = []  # the preview, drawn while the sim target is built
    try:
        manifest = {"dashcad": __version__, "dashcad_code": code_fingerprint(), "design": design.name,
                    "family": design.family.name,
                    "params_hash": design.params_hash, "sources": sources,
                    "targets": {}}
        session = design.family.session(design, opts, progress)
        parallel_preview = opts.preview and "sim" in targets and "print" in targets
        if parallel_preview:
            painter.start()  # the helper starts up while the solids are built

        def draw() -> None:  # once the first collision batch runs: the helper draws while the rest is built
            if parallel_preview:
                background.append(painter.Drawing(session.parts(), design.params, tmp / "preview.png", design.name,
                                                  opts.cache_dir))
        # CoACD runs in the background while the print files are written
        collision = start_collision(session, opts, progress, draw) if "sim" in targets else None
        for t in targets:
            t0 = time.perf_counter()
            section, warnings = _build_target(session, t, tmp, opts, progress, collision, background, result)
            result.warnings += warnings
            section["key"] = keys[t]
            manifest["targets"][t] = section
            result.timings[t] = time.perf_counter() - t0
            checkpoint(f"{t}-written")
        carried = {t: sec for t, sec in reusable.items() if t not in targets}  # the other target, still current
        manifest["targets"].update(carried)
        draft = None
        if opts.report:  # the report's slow part while the helper may still be drawing
            progress("report", 0, 1)
            draft = draft_report(design, session, {**manifest, "warnings": result.warnings})
        for job in background:  # the preview, drawn while the rest was built
            result.notices += job.join()
        checkpoint("preview-drawn")
        file_targets = {rel: t for t in targets for rel in _files_under(tmp, t)}
        for t in carried:
            file_targets.update(_carry_over(old, t, final, tmp))
        if draft is not None:  # the page lists the files, the preview among them
            file_targets[finish_report(draft, tmp)] = "report"
            progress("report", 1, 1)
        checkpoint("report-written")
        _write_manifest(manifest, result.warnings, file_targets, tmp)
        checkpoint("manifest-written")
        swap_in(tmp, final)
        checkpoint("done")
    except BaseException:
        col.cancel_all()  # wherever it stopped: even before start_collision returned
        for job in background:
            job.abandon()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    result.manifest = manifest
    if replaced:  # said to the user, not recorded: the manifest depends on the inputs only
        result.warnings.insert(0, replaced)
    return result


def _report_intact(old: dict, final: Path) -> bool:
    digest = old.get("files", {}).get(REPORT)
    return digest is not None and _intact(final, {REPORT: digest})


def _other_source(old: dict | None, sources: list[str], final: Path) -> str | None:
    """A warning when the build folder holds a design of the same name from another file
    (a user's v7 and the shipped v7): it is about to be replaced."""
    def path(name: str | None) -> str | None:  # a file named from the output folder, as a path again
        if name and name.startswith("<out>/"):
            return (final.parent / name.removeprefix("<out>/")).resolve().as_posix()
        return name
    was = path(((old or {}).get("sources") or [None])[-1])
    if old is None or was == path(sources[-1]):  # (a build from before <out> names gave the absolute path)
        return None
    return (f"{final} held {old.get('design')} built from {was}; it now holds the build of "
            f"{shown_path(Path(path(sources[-1])))} (use --out to keep both)")


def _replaceable(folder: Path) -> bool:
    """A folder a build may replace: one of ours (it has a manifest.json) or empty."""
    try:
        return folder.is_dir() and not folder.is_symlink() and ((folder / "manifest.json").is_file()
                                                                 or not any(folder.iterdir()))
    except OSError:
        return False


def _reusable(old: dict, final: Path, keys: dict[str, str]) -> dict[str, dict]:
    """The targets of the build in place whose inputs match and whose files are intact
    (never a sim target where a decomposition fell back to a hull: CoACD runs again)."""
    out = {}
    for t in TARGETS:
        sec = old.get("targets", {}).get(t)
        if not (isinstance(sec, dict) and sec.get("key") == keys[t] and _intact(final, _target_files(old, t))):
            continue
        coll = sec.get("collision")
        if isinstance(coll, dict) and any(isinstance(c, dict) and c.get("method") == "fallback"
                                          for c in coll.values()):
            continue
        out[t] = sec
    return out


def _carry_over(old: dict, target: str, final: Path, tmp: Path) -> dict[str, str]:
    out = {}
    for rel in _target_files(old, target):
        (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(final / rel, tmp / rel)
        out[rel] = target
    return out


def _write_manifest(manifest: dict, warnings: list[str], file_targets: dict[str, str], tmp: Path) -> None:
    manifest["warnings"] = warnings
    manifest["files"] = {rel: sha256_file(tmp / rel) for rel in sorted(file_targets)}
    manifest["file_targets"] = {rel: file_targets[rel] for rel in sorted(file_targets)}
    try:
        text = json.dumps(manifest, indent=1, sort_keys=True, allow_nan=False)
    except ValueError as e:  # NaN or infinity: a bug upstream, never a file that is not JSON
        raise ExportError(f"the manifest would hold a number that is not finite ({e})") from e
    (tmp / "manifest.json").write_text(text + "\n", encoding="utf-8")


def _files_under(root: Path, target: str) -> list[str]:
    base = root / target
    out = [str(p.relative_to(root)) for p in sorted(base.rglob("*")) if p.is_file()] if base.is_dir() else []
    if target == "print" and (root / "preview.png").is_file():
        out.append("preview.png")
    return out


def start_collision(session, opts: BuildOptions, progress: Progress,
                    started: Callable[[], None] = lambda: None) -> col.Combined:
    """Start the session's collision batches as they come: with two or more processes the
    first (cheap, early) batch gets all but one, every later one a process of its own, so
    a slow late decomposition (the palm, once it is built) does not queue behind them;
    with one process everything runs one at a time. ``started`` is called once the first
    batch runs."""
    n = opts.jobs or os.cpu_count() or 1
    cache = opts.cache_dir
    method = opts.collision
    if n == 1:  # one start per set of settings (batches without CoACD settings never run it)
        groups: dict[tuple[int, int], list] = {}
        for b in session.collision_batches():
            groups.setdefault((id(b.coacd), id(b.covers)), []).append(b)
        pending = [col.start([j for b in bs for j in b.jobs], bs[0].coacd, method, 1, cache, covers_cfg=bs[0].covers)
                   for bs in groups.values()]
        coacd = next((bs[0].coacd for bs in groups.values() if bs[0].coacd is not None), None)
        started()
        return col.Combined(pending, progress, coacd if method != "hull" else None)
    pending, coacd = [], None
    for i, b in enumerate(session.collision_batches()):
        workers = max(1, n - 1) if i == 0 else 1
        pending.append(col.start(list(b.jobs), b.coacd, method, workers, cache, covers_cfg=b.covers))
        coacd = coacd or b.coacd
        if i == 0:
            started()
    if not pending:  # a family with nothing to collide
        started()
    return col.Combined(pending, progress, coacd if method != "hull" else None)


def _build_target(session, target: str, out: Path, opts: BuildOptions, progress: Progress,
                  collision: col.Combined | None, background: list, result: BuildResult) -> tuple[dict, list[str]]:
    design = session.design
    if target == "print":
        progress("geometry", 0, 1)
        parts = session.parts()
        progress("geometry", 1, 1)
        for name, part in parts.items():  # every print file's path proven under the output folder first
            safe_join(out, "print", f"{name}.stl")
            safe_join(out, "print", f"{part.material}-1.3mf")  # the beds: <material>-<n>.3mf
        progress("print files", 0, 1)
        section = write_print(parts, design.params, design.name, out,
                              design.resolved.origins.get(("print", "printer"), ("", None)))
        progress("print files", 1, 1)
        if opts.preview and "sim" not in opts.targets_for(design):  # else the helper draws it (start_collision)
            progress("preview", 0, 1)
            result.notices += draw_preview(parts, design.params, out / "preview.png", design.name, opts.cache_dir)
            progress("preview", 1, 1)
        section["params_hash"] = design.params_hash
        return section, session.print_warnings()
    if target == "sim":
        progress("sim model", 0, 1)
        outputs = session.sim_outputs()
        progress("sim model", 1, 1)
        results = dict(sorted(collision.results().items()))  # one order, whatever finished first
        result.notices += collision.warnings
        result.collision_stats = {env: {"method": r.method, "hulls": len(r.hulls), "seconds": round(r.seconds, 3),
                                        "cached": r.cached} for env, r in results.items()}
        progress("writing sim", 0, 1)
        section, warnings = write_sim(outputs, results, out / "sim")
        warnings = sorted(warnings)
        progress("writing sim", 1, 1)
        section.update(session.sidecars())
        section["coacd"] = col.describe(collision.coacd) if collision.coacd is not None else None
        section["params_hash"] = design.params_hash
        return section, warnings
    raise DashcadError(f"unknown build target '{target}' (use print or sim)")
