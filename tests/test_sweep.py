"""dashcad sweep: many designs on workers, one record each, an index, resumable after a
kill -9, one design's failure recorded without stopping the others, and the same bytes
from this process, a local worker pool and a two-worker Dask cluster."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import PARAMS

from dashcad.build import sha256_file
from dashcad.cli import cli
from dashcad.families import load_design
from dashcad.search import index
from dashcad.search.executors import InlineExecutor
from dashcad.search.sweep import run_sweep
from dashcad.search.worker import SweepConfig


def sweep(*args):
    return CliRunner().invoke(cli, ["--params", str(PARAMS), "sweep", *args], catch_exceptions=False)


def outputs(folder: Path) -> dict[str, str]:
    """sha256 of every build output under a sweep folder, as written (manifests name the
    design files relative to the sweep folder, so two sweep folders compare equal)."""
    return {str(p.relative_to(folder / "builds")): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((folder / "builds").rglob("*"))
            if p.is_file() and "/." not in str(p.relative_to(folder))}


def intact(build: Path) -> bool:
    m = json.loads((build / "manifest.json").read_text())
    return all(sha256_file(build / rel) == h for rel, h in m["files"].items())


def test_a_sampled_sweep_builds_validates_indexes_and_skips_what_is_done(tmp_path):
    r = sweep("--sample", "3", "--seed", "1", "--collision", "hull", "-j", "1", "--out", str(tmp_path), "-q")
    assert r.exit_code == 0, r.output
    doc = index.read(tmp_path)
    recs = doc["designs"]
    assert [x["status"] for x in recs] == ["built"] * 3 and doc["sweep"]["seed"] == 1
    assert all(x["validated"]["urdf"] == 1 and x["validated"]["mjcf"] == 1 for x in recs)
    # 17 links and 12 motor rotors (bodies of the MJCF only)
    assert all(x["metrics"]["links"] == 17 + 12 and x["metrics"]["total_mass_g"] > 500 for x in recs)
    rows = (tmp_path / "index.csv").read_text().splitlines()
    assert len(rows) == 4 and "palm.width_mm" in rows[0] and "fingers.if.orientation_deg" in rows[0]
    stamps = {x["name"]: (Path(x["out"]) / "manifest.json").stat().st_mtime_ns for x in recs}
    r = sweep("--sample", "3", "--seed", "1", "--collision", "hull", "-j", "1", "--out", str(tmp_path), "-q")
    assert r.exit_code == 0 and "3 up to date" in r.output
    again = index.read(tmp_path)["designs"]
    assert {x["name"]: (Path(x["out"]) / "manifest.json").stat().st_mtime_ns for x in again} == stamps
    assert [x["validated"] for x in again] == [x["validated"] for x in recs]


def test_one_designs_failure_is_recorded_and_does_not_stop_the_sweep(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("schema_version: 1\nextends: v7\npalm: {width_mm: 20}\n")

    def load(ref, pdir=None):
        if Path(ref).stem == "v6":
            raise RuntimeError("simulated crash while building v6")
        return load_design(ref, pdir)

    designs = [("v6", str(PARAMS / "v6.yaml")), ("bad", str(bad)), ("v7", str(PARAMS / "v7.yaml"))]
    cfg = SweepConfig(out=tmp_path / "sweep", params_dir=str(PARAMS), collision="hull")
    res = run_sweep(designs, cfg, InlineExecutor(), load)
    by = {x["name"]: x for x in res.records}
    assert by["v6"]["status"] == "failed" and "simulated crash" in by["v6"]["message"]
    assert by["bad"]["status"] == "rejected" and "palm.width_mm" in by["bad"]["message"]
    assert by["v7"]["status"] == "built" and intact(Path(by["v7"]["out"]))
    journal = (tmp_path / "sweep" / "journal.jsonl").read_text().splitlines()
    assert sorted(json.loads(line)["name"] for line in journal) == ["bad", "v6", "v7"]
    csv = (tmp_path / "sweep" / "index.csv").read_text()
    assert "simulated crash" in csv and csv.count("\n") == 4


def test_a_killed_sweep_finishes_the_rest_without_rebuilding(tmp_path):
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "dashcad", "--params", str(PARAMS), "sweep", "--sample", "5", "--seed", "4",
           "--collision", "hull", "-j", "1", "--out", str(out), "-q"]
    env = dict(os.environ, MUJOCO_GL="egl")
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    journal = out / "journal.jsonl"
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        if journal.exists() and len(journal.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    if proc.poll() is not None:
        pytest.skip("the sweep finished before it could be killed")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = [json.loads(line)["name"] for line in journal.read_text().splitlines() if line.endswith("}")]
    builds = out / "builds"
    for b in builds.iterdir():  # finished builds are whole; anything else is a hidden temporary folder
        assert b.name.startswith(".") or intact(b), b
    stamps = {n: (builds / n / "manifest.json").stat().st_mtime_ns for n in done}
    r = sweep("--sample", "5", "--seed", "4", "--collision", "hull", "-j", "1", "--out", str(out), "-q")
    assert r.exit_code == 0, r.output
    recs = {x["name"]: x for x in index.read(out)["designs"]}
    assert len(recs) == 5 and all(x["status"] in ("built", "up to date") for x in recs.values())
    assert all(recs[n]["status"] == "up to date" for n in done)
    assert {n: (builds / n / "manifest.json").stat().st_mtime_ns for n in done} == stamps
    assert not [p for p in builds.iterdir() if p.name.startswith(".")]  # leftovers cleared
    assert all(intact(Path(x["out"])) for x in recs.values())


def _children(pid: int) -> set[int]:
    found = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            found |= {int(c) for c in (task / "children").read_text().split()}
        except OSError:
            continue
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[-1][0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_the_workers_of_a_killed_sweep_die_with_it(tmp_path):
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "dashcad", "--params", str(PARAMS), "sweep", "--sample", "6", "--seed", "3",
           "--collision", "hull", "-j", "2", "--out", str(out), "-q"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None and not (out / "journal.jsonl").exists():
        time.sleep(0.05)
    workers = _children(proc.pid)
    if proc.poll() is not None or not workers:
        pytest.skip("the sweep finished before it could be killed")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 20
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)]


def test_local_workers_and_a_dask_cluster_give_the_same_bytes(tmp_path):
    pytest.importorskip("distributed")
    args = ["--sample", "3", "--seed", "8", "--collision", "hull", "-q"]
    runs = {}
    for name, extra in (("inline", ["-j", "1"]), ("pool", ["-j", "2"]), ("dask", ["--executor", "dask", "-j", "2"])):
        r = sweep(*args, *extra, "--out", str(tmp_path / name))
        assert r.exit_code == 0, r.output
        runs[name] = outputs(tmp_path / name)
        workers = {x["worker"] for x in index.read(tmp_path / name)["designs"]}
        assert name == "inline" or workers != {f"{os.uname().nodename}:{os.getpid()}"}
    assert runs["inline"]
    for name in ("pool", "dask"):
        assert runs[name] == runs["inline"], f"{name} against inline: " + differences(
            tmp_path / "inline", tmp_path / name, runs["inline"], runs[name])


def differences(a: Path, b: Path, ha: dict, hb: dict) -> str:
    """Which files differ and, for meshes, how: the same triangles in another order, or other
    geometry (the largest vertex move). Both copies go to $DASHCAD_ARTEFACTS when it is set."""
    import shutil

    import numpy as np
    import trimesh

    from dashcad.geometry.identity import canonical_hash
    lines = []
    for rel in sorted(k for k in ha.keys() | hb.keys() if ha.get(k) != hb.get(k)):
        fa, fb = a / "builds" / rel, b / "builds" / rel
        what = "differs"
        if rel.endswith(".stl") and fa.is_file() and fb.is_file():
            ma, mb = (trimesh.load(f, process=False) for f in (fa, fb))
            if canonical_hash(ma.vertices, ma.faces) == canonical_hash(mb.vertices, mb.faces):
                what = "the same triangles in another order"
            else:
                d, _ = trimesh.proximity.ProximityQuery(mb).vertex(ma.vertices)
                what = (f"other geometry: {len(ma.faces)} vs {len(mb.faces)} triangles, "
                        f"vertices up to {np.max(d):.2e} apart")
        lines.append(f"{rel}: {what}")
        if os.environ.get("DASHCAD_ARTEFACTS"):
            for f, tag in ((fa, a.name), (fb, b.name)):
                if f.is_file():
                    dest = Path(os.environ["DASHCAD_ARTEFACTS"]) / "sweep-bytes" / tag / rel
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(f, dest)
    return "\n".join(lines)


def test_a_sweep_with_a_rejected_design_builds_the_others_and_exits_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("schema_version: 1\nextends: v7\npalm: {width_mm: 20}\n")
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "sweep", "v7", str(bad), "--collision", "hull", "-j", "1",
                                 "--out", str(tmp_path / "s"), "-q"])
    assert r.exit_code == 2 and "1 built, 1 rejected" in r.output and "rejected bad: " in r.stderr
    assert "Traceback" not in r.output


def test_a_sweep_folder_with_a_link_out_of_it_is_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "s"
    out.mkdir()
    (tmp_path / "elsewhere").mkdir()
    (out / "designs").symlink_to(tmp_path / "elsewhere")
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "sweep", "--sample", "2", "--collision", "hull", "-j", "1",
                                 "--out", str(out), "-q"])
    assert r.exit_code == 1 and "is a symbolic link" in r.stderr and "fix:" in r.stderr
    assert not list((tmp_path / "elsewhere").iterdir()) and sorted(p.name for p in out.iterdir()) == ["designs"]


def test_a_worker_that_dies_costs_only_its_design(tmp_path):
    from plugins import crashing

    from dashcad.search.executors import LocalExecutor
    designs = [(n, str(PARAMS / f"{n}.yaml")) for n in ("v5", "v6", "v7")]
    cfg = SweepConfig(out=tmp_path, params_dir=str(PARAMS), collision="hull")
    ex = LocalExecutor(2)
    try:
        res = run_sweep(designs, cfg, ex, crashing.load)
    finally:
        ex.close()
    by = {x["name"]: x for x in res.records}
    assert by["v6"]["status"] == "failed" and "died" in by["v6"]["message"]
    assert by["v5"]["status"] == by["v7"]["status"] == "built"


def test_progress_rates_read_at_a_glance():
    from dashcad.cli.progress import per_time
    assert per_time(400 / 60) == "400/min"  # a hull sweep
    assert per_time(3.5 / 60, "designs") == "3.5 designs/min"
    assert per_time(1 / 180, "iterations") == "20.0 iterations/h"  # an evolve iteration every 3 minutes
    assert per_time(0.0) == "0/min"
