"""Fault injection: builds killed at every stage, interrupted, refused by the disk, run
twice at once; cache entries damaged in every way; the same outputs whatever ``-j`` or
cache state. What RELIABILITY.md promises, each proven here."""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import json
import os
import shutil
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, TEMPLATES, design
from manifold3d import Manifold
from test_hostile import run_jobs

from dashcad.build import STAGES, is_complete, read_manifest
from dashcad.cli import cli
from dashcad.export import cachefile
from dashcad.export import collision as col
from dashcad.export import preview as pv
from dashcad.export.preview import write_preview
from dashcad.geometry.solid import arrays
from dashcad.outdir import design_lock
from dashcad.paths import replace_atomically

BUILD = ["build", "v7", "--out", "out", "--collision", "hull", "--no-preview", "--no-report", "-q"]


def _sandbox(root: Path) -> Path:
    shutil.copytree(PARAMS, root / "params")
    shutil.copytree(TEMPLATES, root / "templates")
    (root / "out").mkdir()
    return root


def _leftovers(out: Path, name: str = "v7") -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith(f".{name}."))


def _workers_of(pid: int) -> list[int]:
    """Live CoACD workers started by build process ``pid``."""
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmd = (proc / "cmdline").read_bytes().decode(errors="replace")
            state = (proc / "stat").read_text().split()[2]
        except OSError:
            continue
        if "coacd_worker" in cmd and f"{col.TEMP_PREFIX}{pid}-" in cmd and state != "Z":
            found.append(int(proc.name))
    return found


def _temp_of(pid: int) -> list[Path]:
    import tempfile
    return list(Path(tempfile.gettempdir()).glob(f"{col.TEMP_PREFIX}{pid}-*"))


@pytest.fixture(scope="module")
def previous_build(tmp_path_factory):
    """A complete v7 build (print + hull sim) to be replaced by killed builds."""
    root = _sandbox(tmp_path_factory.mktemp("prev"))
    r = CliRunner().invoke(cli, ["--params", str(root / "params"), *BUILD[:3], str(root / "out"), *BUILD[4:]])
    assert r.exit_code == 0, r.output
    return root / "out" / "v7"


ONE_COUPON = ("schema_version: 1\nextends: parallelogram-coupons\n"
              "sweep: {beam_thickness_mm: [2.5], hinge_thickness_mm: [%s], material: [pp]}\n")
# (stage, two-rename swap instead of the atomic exchange, design): a one-coupon study is the
# cheapest build; the sim stage needs a design with a simulation model
KILLS = [(s, False, "coupon") for s in STAGES if s not in ("swap-half", "coacd-running", "sim-written")] + [
    ("swap-half", True, "coupon"), ("swapped", True, "coupon"), ("sim-written", False, "v7")]


COUPON = ["build", "coupon", "--out", "out", "--no-preview", "-q"]


@pytest.fixture(scope="module")
def previous_coupon(tmp_path_factory):
    root = _sandbox(tmp_path_factory.mktemp("coupon"))
    (root / "params" / "coupon.yaml").write_text(ONE_COUPON % "0.5")
    r = CliRunner().invoke(cli, ["--params", str(root / "params"), *COUPON[:3], str(root / "out"), *COUPON[4:]])
    assert r.exit_code == 0, r.output
    return root / "out" / "coupon"


def _kill_box(root: Path, design_: str, previous: dict) -> tuple[Path, list[str]]:
    box = _sandbox(root)
    shutil.copytree(previous[design_], box / "out" / design_)
    if design_ == "v7":
        with open(box / "params" / "v7.yaml", "a") as f:  # the new build differs from the old
            f.write("print: {infill: 0.3}\n")
        return box, ["build", "v7", "--out", "out", "--only", "sim", "--collision", "hull", "--no-report", "-q"]
    (box / "params" / "coupon.yaml").write_text(ONE_COUPON % "0.75")
    return box, COUPON


def test_kills_at_every_stage_leave_a_complete_build_and_the_next_run_tidies_up(tmp_path, previous_build,
                                                                               previous_coupon):
    """SIGKILL at each stage (both swap methods): out/<design> is always a complete build
    (the old one before the swap, the new one after), except between the two renames of
    the fallback swap, where the next build restores the new one before anything else;
    the next build leaves no temporary folder and no lock."""
    jobs, boxes, old = [], [], []
    for i, (stage, rename, name) in enumerate(KILLS):
        box, argv = _kill_box(tmp_path / f"k{i}", name, {"v7": previous_build, "coupon": previous_coupon})
        old.append(read_manifest(box / "out" / name)["params_hash"])
        env = {"DASHCAD_KILL_AT": stage, "DASHCAD_CACHE": str(box / "cache")}
        if rename:
            env["DASHCAD_NO_EXCHANGE"] = "1"
        jobs.append({"id": f"{stage}-{rename}", "cwd": str(box), "argv": ["--params", "params", *argv, "--force"],
                     "log": str(tmp_path / f"k{i}.log"), "env": env})
        boxes.append(box)
    killed = run_jobs(jobs, tmp_path, "kills")
    for (stage, rename, name), box, r, h in zip(KILLS, boxes, killed, old, strict=True):
        assert r["code"] == -9, (stage, rename, r["stderr"])  # it really was killed there
        final = box / "out" / name
        if stage == "swap-half":  # the one window of the two-rename swap: both builds aside, complete
            assert not final.exists() and sum(is_complete(p) for p in (box / "out").glob(f".{name}.*-*")) == 2
            continue
        assert is_complete(final), (stage, rename)
        assert (read_manifest(final)["params_hash"] != h) == (stage in ("swapped", "done")), (stage, rename)
    again = [dict(j, env={"DASHCAD_CACHE": j["env"]["DASHCAD_CACHE"]}, argv=j["argv"][:-1]) for j in jobs]
    for r, box, (stage, _, name), h in zip(run_jobs(again, tmp_path, "again"), boxes, KILLS, old, strict=True):
        assert r["code"] == 0, (stage, r["stderr"])
        out = box / "out"
        assert _leftovers(out, name) == [], (stage, _leftovers(out, name))
        assert is_complete(out / name) and read_manifest(out / name)["params_hash"] != h
    print(f"\n{len(KILLS) + 1} kills injected at {len(STAGES)} stages")


def test_a_build_stopped_while_coacd_runs_leaves_no_worker_and_no_temp(tmp_path, previous_build):
    """SIGKILL, Ctrl-C (SIGINT) and SIGTERM while CoACD workers run: no worker outlives
    the build, the previous build is untouched; Ctrl-C exits 130 and SIGTERM 143, each
    with one word and no traceback, having removed their temporary folders; after the
    SIGKILL the next build removes what the killed one left (its CoACD temp folder too)."""
    jobs, boxes = [], []
    for sig in ("KILL", "INT", "TERM"):
        box = _sandbox(tmp_path / sig)
        shutil.copytree(previous_build, box / "out" / "v7")
        boxes.append(box)
        jobs.append({"id": sig, "cwd": str(box), "log": str(tmp_path / f"{sig}.log"),
                     "argv": ["--params", "params", "build", "v7", "--out", "out", "--only", "sim",
                              "--collision", "coacd", "-q", "--no-preview", "--no-report", "--force"],
                     "env": {"DASHCAD_KILL_AT": f"coacd-running:{sig}", "DASHCAD_CACHE": str(box / "c")}})
    before = {p.name: p.read_bytes() for p in (previous_build / "sim").iterdir() if p.is_file()}
    results = run_jobs(jobs, tmp_path, "stops")
    for r, box, (code, word) in zip(results, boxes, [(-9, ""), (130, "interrupted"), (143, "terminated")],
                                    strict=True):
        assert r["code"] == code and word in r["stderr"] and "Traceback" not in r["stderr"], r
        deadline = time.monotonic() + 5
        while _workers_of(r["pid"]) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _workers_of(r["pid"]), f"a CoACD worker outlived its build ({r['id']})"
        assert is_complete(box / "out/v7")
        assert {p.name: p.read_bytes() for p in (box / "out/v7/sim").iterdir() if p.is_file()} == before
        if code != -9:
            assert not _leftovers(box / "out") and not _temp_of(r["pid"]), r["id"]
    killed = results[0]
    again = dict(jobs[0], env={"DASHCAD_CACHE": str(boxes[0] / "c")}, argv=["--params", "params", *BUILD])
    [r2] = run_jobs([again], tmp_path, "after-kill")
    assert r2["code"] == 0 and not _leftovers(boxes[0] / "out") and not _temp_of(killed["pid"])


# --------------------------------------------------------------------------- the lock

def test_two_builds_of_one_design_wait_or_fail_clearly(tmp_path, previous_build):
    out = tmp_path / "out"
    shutil.copytree(previous_build, out / "v7")
    base = ["--params", str(previous_build.parents[1] / "params"), "build", "v7", "--out", str(out), "--collision",
            "hull", "--no-preview", "--no-report", "-q"]
    with design_lock(out, "v7", 0, lambda msg: None):
        r = CliRunner().invoke(cli, [*base, "--no-wait"])
        assert r.exit_code == 1 and "another dashcad build of v7" in r.stderr and "fix:" in r.stderr
        assert is_complete(out / "v7")
        result = {}
        t = threading.Thread(target=lambda: result.update(r=CliRunner().invoke(cli, base)))
        t.start()
        time.sleep(1.0)
        assert t.is_alive()  # waiting for the lock
    t.join(60)
    assert result["r"].exit_code == 0 and "up to date" in result["r"].output
    assert not _leftovers(out)


# --------------------------------------------------------------------------- machine errors

def _mount_tmpfs(path: Path, size_kb: int, ro: bool = False) -> bool:
    path.mkdir(parents=True, exist_ok=True)
    opts = f"size={size_kb}k" + (",ro" if ro else "")
    return subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(path)],
                          capture_output=True).returncode == 0


def _umount(path: Path) -> None:
    subprocess.run(["umount", "-l", str(path)], capture_output=True)


def test_a_full_disk_is_a_one_line_message_and_the_previous_build_survives(tmp_path, previous_build, monkeypatch):
    out = tmp_path / "small"
    size = sum(p.stat().st_size for p in previous_build.rglob("*") if p.is_file()) // 1024
    if _mount_tmpfs(out, size + 600):  # room for the old build and part of a new one
        try:
            shutil.copytree(previous_build, out / "v7")
            before = {str(p): p.read_bytes() for p in (out / "v7").rglob("*") if p.is_file()}
            r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(out), "--collision",
                                         "hull", "--no-preview", "--no-report", "-q", "--force", "--cache",
                                         str(tmp_path / "c")])
            assert r.exit_code == 1, r.output
            assert "No space left on device" in r.stderr and "free some disk space" in r.stderr
            assert "Traceback" not in r.output and len(r.stderr.strip().splitlines()) == 2
            assert {str(p): p.read_bytes() for p in (out / "v7").rglob("*") if p.is_file()} == before
            assert not _leftovers(out)
        finally:
            _umount(out)
        return
    # no tmpfs here (not root): the same path, with the disk's refusal simulated
    import dashcad.export.printfiles as pf

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", str(a[0]))
    monkeypatch.setattr(pf, "write_stl", full)
    shutil.copytree(previous_build, tmp_path / "o" / "v7")
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(tmp_path / "o"), "--only",
                                 "print", "--no-preview", "--no-report", "-q", "--force"])
    assert r.exit_code == 1 and "No space left on device" in r.stderr and is_complete(tmp_path / "o" / "v7")


@pytest.mark.parametrize("how", ["read-only", "full"])
def test_an_output_folder_that_takes_no_writes(tmp_path, previous_build, how):
    """Read-only or full: an up-to-date build is up to date; a forced one fails in one
    clear line and the build in place survives."""
    out = tmp_path / how
    if not _mount_tmpfs(out, 16384):
        pytest.skip("mounting a tmpfs needs root")
    try:
        shutil.copytree(previous_build, out / "v7")
        if how == "read-only":
            subprocess.run(["mount", "-o", "remount,ro", str(out)], check=True)
        else:  # every block taken (the lock file cannot be written)
            with open(out / "filler", "wb") as f, contextlib.suppress(OSError):
                while True:
                    f.write(b"\0" * 65536)
                    f.flush()
        base = ["--params", str(previous_build.parents[1] / "params"), "build", "v7", "--out", str(out),
                "--collision", "hull", "--no-preview", "--no-report", "-q", "--cache", str(tmp_path / "c")]
        r = CliRunner().invoke(cli, base)
        assert r.exit_code == 0 and "up to date" in r.output, r.output  # nothing to write: fine
        r = CliRunner().invoke(cli, [*base, "--force"])
        said = "Read-only file system" if how == "read-only" else "No space left on device"
        assert r.exit_code == 1 and said in r.stderr and "fix:" in r.stderr, r.stderr
        assert is_complete(out / "v7")
    finally:
        _umount(out)


def test_no_opengl_says_so_and_suggests_no_preview(tmp_path, previous_coupon, monkeypatch):
    import dashcad.export.preview as pv

    def no_gl(*a, **k):
        raise RuntimeError("invalid value for environment variable MUJOCO_GL: none")
    out = tmp_path / "out"
    shutil.copytree(previous_coupon, out / "coupon")
    before = {p.name: p.read_bytes() for p in (out / "coupon").rglob("*") if p.is_file()}
    monkeypatch.setattr(pv, "render_views", no_gl)
    params = previous_coupon.parents[1] / "params"
    r = CliRunner().invoke(cli, ["--params", str(params), "build", "coupon", "--out", str(out), "-q", "--force",
                                 "--cache", str(tmp_path / "c")])
    assert r.exit_code == 1 and "no usable OpenGL" in r.stderr and "--no-preview" in r.stderr, r.output
    assert len(r.stderr.strip().splitlines()) == 2 and "Traceback" not in r.output
    assert {p.name: p.read_bytes() for p in (out / "coupon").rglob("*") if p.is_file()} == before
    assert not _leftovers(out, "coupon")


def test_wrong_shape_manifest_and_manifest_paths_out_of_the_folder(tmp_path, previous_coupon):
    out = tmp_path / "out"
    shutil.copytree(previous_coupon, out / "coupon")
    params = previous_coupon.parents[1] / "params"
    base = ["--params", str(params), *COUPON[:3], str(out), *COUPON[4:], "--cache", str(tmp_path / "c")]
    good = read_manifest(out / "coupon")
    for text in ("[1, 2]", '{"targets": 3}', "nul\x00l", json.dumps({**good, "files": {**good["files"],
                                                                      "../../../etc/passwd": "0" * 64}})):
        (out / "coupon" / "manifest.json").write_text(text)
        r = CliRunner().invoke(cli, base)
        assert r.exit_code == 0 and "up to date" not in r.output and is_complete(out / "coupon"), (text, r.output)


# --------------------------------------------------------------------------- the caches

def _l_shape(i: int = 0) -> col.Job:
    """A small concave part (CoACD splits it in two); ``i`` makes each one different."""
    solid = Manifold.cube([20 + i, 6, 6]) + Manifold.cube([6, 20 + 2 * i, 6])
    return col.Job(f"l_shape{i}", *arrays(solid))


def _damage(path: Path, kind: str, key: str, store) -> None:
    data = path.read_bytes()
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    if kind == "zero-bytes":
        path.write_bytes(b"")
    elif kind == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif kind == "flipped-byte":
        i = len(data) // 2
        path.write_bytes(data[:i] + bytes([data[i] ^ 0x5A]) + data[i + 1:])
    elif kind == "garbage":
        path.write_bytes(b"this is not an archive\n" * 40)
    elif kind == "old-format":
        with open(path, "wb") as fh:
            np.savez(fh, n=np.array(1), v0=v, f0=f)
    elif kind == "other-key":
        store(path, "0" * 64, v, f)
    else:  # valid archives with a good checksum whose contents are wrong
        bad = {"bad-indices": (v, f + 7), "nan-vertices": (np.full_like(v, np.nan), f), "empty": (None, None),
               "flat": (v * [1, 1, 0], f)}[kind]
        store(path, key, *bad)


CORRUPTIONS = ["zero-bytes", "truncated", "flipped-byte", "garbage", "old-format", "other-key", "bad-indices",
               "nan-vertices", "empty", "flat"]


def _store_hulls(path, key, v, f):
    hulls = [] if v is None else [(v, f)]
    cachefile.save(path, col.hull_arrays(hulls), col.KIND, col.FORMAT, key)


def test_every_kind_of_damaged_coacd_entry_is_reported_once_deleted_and_recomputed(tmp_path):
    """One entry per kind of damage, all healed in one pass: each reported once (naming
    the entry), deleted, recomputed to the same bytes; the next pass is clean."""
    cfg = dataclasses.replace(design("v7").params.sim.coacd, mcts_iterations=3, mcts_max_depth=1, mcts_nodes=2,
                              preprocess_resolution=20, resolution=300, threshold=0.3)  # light: seconds, not minutes
    jobs = [_l_shape(i) for i in range(len(CORRUPTIONS))]
    cache = tmp_path / "cache"
    settings = col.coacd_settings(cfg)
    entries = {}
    for job, kind in zip(jobs, CORRUPTIONS, strict=True):  # a valid entry (its convex hull), then damaged
        key = col.cache_key(job, settings, cfg.max_hulls)
        entries[kind] = cache / "coacd" / f"{key}.npz"
        col.save_entry(entries[kind], key, [col.convex_hull(job.vertices)])
        assert col.start([job], cfg, cache_dir=cache).results()[job.name].cached
        _damage(entries[kind], kind, key, _store_hulls)
    pending = col.start(jobs, cfg, n_jobs=2, cache_dir=cache)
    healed = pending.results()
    assert len(pending.warnings) == len(CORRUPTIONS)
    for job, kind in zip(jobs, CORRUPTIONS, strict=True):
        [w] = [w for w in pending.warnings if f"({job.name})" in w]
        assert "damaged CoACD" in w and str(entries[kind]) in w and "recomputed" in w, (kind, w)
        assert healed[job.name].method == "coacd" and not healed[job.name].cached and healed[job.name].hulls, kind
    again = col.start(jobs, cfg, cache_dir=cache)  # healed entries: cached, the same hulls, no warning
    assert again.warnings == []
    for job, r in again.results().items():
        assert r.cached and all(np.array_equal(a[0], b[0]) for a, b in zip(r.hulls, healed[job].hulls, strict=True))
    print(f"\n{len(CORRUPTIONS)} kinds of damaged CoACD entries healed")


def test_an_unwritable_cache_is_a_warning(tmp_path):
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "coacd").write_text("a file where the cache folder should be")
    cfg = design("v7").params.sim.coacd
    pending = col.start([_l_shape()], cfg, cache_dir=cache)
    assert pending.results()["l_shape0"].method == "coacd"
    [w] = pending.warnings
    assert "cannot write the CoACD cache" in w and "every build will re-run CoACD" in w and "--cache" in w


class FullDisk:
    """A file that opens but takes no bytes."""

    def __init__(self, f):
        self.f = f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.f.close()

    def write(self, data):
        raise OSError(errno.ENOSPC, "No space left on device", self.f.name)


@pytest.mark.parametrize("fails", ["write", "rename"])
def test_a_failed_atomic_write_leaves_the_old_file_and_no_temporary_one(tmp_path, monkeypatch, fails):
    """Every cache, design and check file goes through one writer: a failure while writing
    or renaming leaves the old contents and no temporary file, and is raised unnamed (the
    caller names the file it meant)."""
    target = tmp_path / "entry.json"
    target.write_bytes(b"old")
    if fails == "write":  # the temporary file is created, then the disk is full
        real_open = open
        monkeypatch.setattr("builtins.open", lambda *a, **k: FullDisk(real_open(*a, **k)))
    else:
        monkeypatch.setattr(os, "replace", lambda *a: (_ for _ in ()).throw(OSError(errno.EIO, "I/O error", "x")))
    with pytest.raises(OSError) as e:
        replace_atomically(target, b"new")
    monkeypatch.undo()
    assert e.value.filename is None
    assert target.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["entry.json"]
    replace_atomically(target, b"new")
    assert target.read_bytes() == b"new" and sorted(p.name for p in tmp_path.iterdir()) == ["entry.json"]


THUMB_CORRUPTIONS = ["zero-bytes", "truncated", "flipped-byte", "garbage", "other-key", "wrong-size", "wrong-type",
                     "no-image"]


def test_every_kind_of_damaged_thumbnail_is_reported_once_deleted_and_redrawn(tmp_path):
    from dashcad import families  # the coupon study's parts: small, all different
    d = design("parallelogram-coupons")
    parts = dict(sorted(families.session(d).parts().items())[:len(THUMB_CORRUPTIONS)])
    cache = tmp_path / "cache"
    assert write_preview(parts, d.params, tmp_path / "a.png", "c", cache) == []
    entries = sorted((cache / "thumbs").glob("*.npz"))
    good = {p: p.read_bytes() for p in entries}
    shape = cachefile.load(entries[0], pv.KIND, pv.VERSION, entries[0].stem)["image"].shape
    for entry, kind in zip(entries, THUMB_CORRUPTIONS, strict=True):
        if kind in ("zero-bytes", "truncated", "flipped-byte", "garbage"):
            _damage(entry, kind, entry.stem, None)
            continue
        img = {"other-key": np.zeros(shape, np.uint8), "wrong-size": np.zeros((10, 10, 3), np.uint8),
               "wrong-type": np.full(shape, np.nan)}.get(kind)
        cachefile.save(entry, {"image": img} if img is not None else {"x": np.zeros(3)}, pv.KIND, pv.VERSION,
                       "0" * 64 if kind == "other-key" else entry.stem)
    warnings = write_preview(parts, d.params, tmp_path / "b.png", "c", cache)
    assert len(warnings) == len(THUMB_CORRUPTIONS) and all("damaged thumbnail" in w for w in warnings)
    assert {p: p.read_bytes() for p in entries} == good
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    assert write_preview(parts, d.params, tmp_path / "c.png", "c", cache) == []


def test_a_fallback_is_never_cached_nor_up_to_date(tmp_path, monkeypatch):
    out, cache = tmp_path / "out", tmp_path / "cache"
    base = ["--params", str(PARAMS), "build", "v7", "--out", str(out), "--only", "sim", "--cache", str(cache), "-q",
            "-j", "2", "--no-report", "--collision", "coacd"]
    monkeypatch.setenv("DASHCAD_COACD_FAULT", "all")
    r = CliRunner().invoke(cli, base)
    assert r.exit_code == 0 and "convex hull" in r.stderr
    sim = read_manifest(out / "v7")["targets"]["sim"]
    assert {v["method"] for v in sim["collision"].values()} >= {"fallback"}
    assert not list((cache / "coacd").rglob("*.npz"))  # a fallback is never cached
    r = CliRunner().invoke(cli, base)  # and never taken as up to date: CoACD is tried again
    assert r.exit_code == 0 and "up to date" not in r.output and "convex hull" in r.stderr


# --------------------------------------------------------------------------- determinism

def test_v7_gives_the_same_bytes_with_j1_j2_and_a_half_filled_cache(tmp_path, coacd_cache):
    """v7, print and CoACD sim with its preview: -j 1, -j 2, and a cache with one CoACD
    entry removed and one damaged (and half the thumbnails gone) give byte-identical files."""
    full = tmp_path / "full"
    shutil.copytree(coacd_cache, full)
    outs = []

    def run(j, cache, out):
        r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(tmp_path / out), "-j",
                                     str(j), "--cache", str(cache), "--collision", "coacd", "-q"])
        assert r.exit_code == 0, r.output
        outs.append(tmp_path / out / "v7")
        return r
    run(1, full, "j1")
    run(2, full, "j2")
    half = tmp_path / "half"
    shutil.copytree(full, half)
    entries = sorted((half / "coacd").glob("*.npz"), key=lambda p: p.stat().st_size)
    assert len(entries) >= 3
    entries[0].unlink()
    _damage(entries[1], "flipped-byte", entries[1].stem, None)
    for p in sorted((half / "thumbs").glob("*.npz"))[::2]:
        p.unlink()
    r = run(2, half, "half")
    assert "damaged CoACD" in r.stderr
    files = [{str(p.relative_to(o)): p.read_bytes() for p in sorted(o.rglob("*")) if p.is_file()} for o in outs]
    assert files[0].keys() == files[1].keys() == files[2].keys()
    differ = [(name, [i for i in (1, 2) if files[i][name] != files[0][name]]) for name in files[0]
              if not files[0][name] == files[1][name] == files[2][name]]
    assert differ == []


@pytest.mark.slow
def test_v7_from_empty_caches_gives_the_same_bytes_with_j1_and_j2(tmp_path):
    """The same from empty caches: every CoACD decomposition run once with one process,
    once with two."""
    outs = []
    for j in (1, 2):
        r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(tmp_path / f"j{j}"), "-j",
                                     str(j), "--cache", str(tmp_path / f"cache{j}"), "--collision", "coacd", "-q"])
        assert r.exit_code == 0, r.output
        outs.append({str(p.relative_to(tmp_path / f"j{j}")): p.read_bytes()
                     for p in sorted((tmp_path / f"j{j}").rglob("*")) if p.is_file()})
    assert outs[0].keys() == outs[1].keys()
    assert [n for n in outs[0] if outs[0][n] != outs[1][n]] == []
