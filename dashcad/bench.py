"""Benchmark: ``python -m dashcad.bench [DESIGN] [--runs N] [--no-naive] [--coacd-study]``.

Times whole ``dashcad build`` processes, the way a user meets them, for each collision
method side by side (``construct``, the default; ``coacd``, the CoACD-only pipeline;
``hull``), in the same run (after one untimed warm-up build), each step the median of ``--runs``
repetitions:

1. cold full build (print + sim, and the report unless ``--no-report``) with an empty cache;
2. warm rebuild with nothing changed;
3. rebuild after changing only the fingertip thickness in the design file;
then how each method's collision fits each link (from the cold builds' manifests: hulls,
excess volume, largest outward and inward deviation), and, once, a naive pipeline: CoACD
on every link mesh of the hand in sequence, with no deduplication, no cache and the
channels left in (what obj2mjcf-style tools do). ``--coacd-study`` measures CoACD's
settings (time, hulls, excess volume) on the link envelopes, the numbers behind the
defaults in templates/dash-hand.yaml.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import select
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from dashcad.export import collision as col
from dashcad.families import load_design
from dashcad.params.resolve import shipped

METHODS = ("construct", "coacd", "hull")
STEPS = (("cold", "cold full build, empty cache"), ("warm", "warm rebuild, nothing changed"),
         ("tip", "rebuild, fingertip thickness changed"), ("watch", "same change, build --watch running"))


def _run(cmd: list[str], env: dict) -> tuple[float, float, int]:
    """(wall seconds, peak RSS MB of the process tree's largest member, exit code)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode:
        sys.stderr.write(proc.stderr.read().decode(errors="replace"))
    return wall, usage.ru_maxrss / 1024.0, proc.returncode


def naive_pipeline(design: str, params_dir: Path, settings: dict) -> tuple[float, int]:
    """CoACD on every link's full mesh (channels included), one after another."""
    import coacd  # only the naive pipeline calls it in this process
    coacd.set_log_level("error")
    d = load_design(design, params_dir)
    model = d.family.session(d).model()
    t0 = time.perf_counter()
    hulls = 0
    for lk in (lk for lk in model.links if lk.visuals):  # the rotors have no geometry
        v, f = model.meshes[lk.visuals[0].mesh]
        parts = coacd.run_coacd(coacd.Mesh(np.asarray(v, dtype=float), np.asarray(f, dtype=np.int32)), **settings)
        hulls += len(parts)
    return time.perf_counter() - t0, hulls


def coacd_study(design: str, params_dir: Path) -> list[dict]:
    d = load_design(design, params_dir)
    p = d.params
    model = d.family.session(d).model()
    base = p.sim.coacd
    variants = {
        "default (0.05, full search)": dataclasses.replace(base, threshold=0.05, mcts_iterations=150, mcts_max_depth=3,
                                                           mcts_nodes=20),
        "0.1, full search": dataclasses.replace(base, mcts_iterations=150, mcts_max_depth=3, mcts_nodes=20),
        "0.1, light search (dashcad)": base,
    }
    rows = []
    for mesh in ("finger_proximal_envelope", "finger_middle_envelope", "finger_distal_envelope", "palm_envelope",
                 "finger_distal"):
        for label, cfg in variants.items():
            with tempfile.TemporaryDirectory() as cache:
                cfg = dataclasses.replace(cfg, max_hulls=64, timeout_s=600)
                r = col.decompose([col.Job(mesh, *model.meshes[mesh])], cfg, cache_dir=Path(cache), n_jobs=1)[mesh]
            rows.append({"mesh": mesh, "faces": int(len(model.meshes[mesh][1])), "settings": label,
                         "seconds": round(r.seconds, 2), "hulls": len(r.hulls), "excess_pct": round(r.excess_pct, 2),
                         "method": r.method})
    return rows


def child_env(pycache: Path) -> dict:
    """The timed processes' environment: bytecode in the bench's own scratch folder
    (``PYTHONPYCACHEPREFIX``), written there even where ``PYTHONDONTWRITEBYTECODE`` is set,
    so that no timed process compiles modules again and nothing is written into the
    installed package."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(pycache)
    return env


def one_run(design: str, work: Path, methods: tuple[str, ...], extra: tuple[str, ...] = (),
            base_env: dict | None = None) -> tuple[dict, dict]:
    """Cold, warm and fingertip-changed builds per method in a scratch copy of params/;
    ({(method, step): (seconds, rss, exit)}, {method: the cold build's collision summary})."""
    times, quality = {}, {}
    for method in methods:
        root = work / method
        shutil.copytree(shipped("designs"), root / "params")
        shutil.copytree(shipped("templates"), root / "templates")
        env = dict(base_env or os.environ, DASHCAD_CACHE=str(root / "cache"))
        exe = [sys.executable, "-m", "dashcad", "--params", str(root / "params"), "build", design,
               "--out", str(root / "out"), "--collision", method, "-q", *extra]
        times[(method, "cold")] = _run(exe, env)
        manifest = json.loads((root / "out" / design / "manifest.json").read_text())
        quality[method] = manifest["targets"]["sim"]["collision"]
        times[(method, "warm")] = _run(exe, env)
        t = load_design(design, root / "params").params.finger.fingertip.thickness_mm
        path = root / "params" / f"{design}.yaml"
        data = yaml.safe_load(path.read_text())
        data.setdefault("finger", {}).setdefault("fingertip", {})["thickness_mm"] = t - 0.5
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        times[(method, "tip")] = _run(exe, env)
        data["finger"]["fingertip"]["thickness_mm"] = t - 1.0
        times[(method, "watch")] = _watched_change(exe, env, path, yaml.safe_dump(data, sort_keys=False))
    return times, quality


def _watched_change(exe: list[str], env: dict, path: Path, new_text: str) -> tuple[float, float, int]:
    """The same fingertip change under ``dashcad build --watch`` (one process that stays
    running): seconds from writing the file to the rebuild's line, as (wall, rss, exit)."""
    proc = subprocess.Popen([*exe, "--watch", "--interval", "0.05"], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        if not _line_with(proc, " in ", ("up to date", "built")):
            return 0.0, 0.0, 1
        time.sleep(0.2)  # the loop is idle, watching
        t0 = time.perf_counter()
        tmp = path.with_suffix(".tmp")
        tmp.write_text(new_text)
        os.replace(tmp, path)  # one change, as an editor's save
        ok = _line_with(proc, " in ", ("built",))
        wall = time.perf_counter() - t0
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
    return wall, 0.0, 0 if ok else 1


def _line_with(proc: subprocess.Popen, needle: str, starts: tuple[str, ...], timeout_s: float = 300.0) -> bool:
    """Read the watcher's stderr until a line ``<design>: <start> ... in ...`` (True), an
    error (shown; False), its end or ``timeout_s`` (False)."""
    deadline = time.monotonic() + timeout_s
    while (left := deadline - time.monotonic()) > 0:
        if not select.select([proc.stderr], [], [], left)[0]:
            break
        line = proc.stderr.readline()
        if not line:
            break
        _, _, rest = line.partition(": ")
        if needle in line and rest.startswith(starts):
            return True
        if line.startswith("error:"):
            sys.stderr.write(line)
            return False
    return False


def warm_up(design: str, root: Path, method: str, extra: tuple[str, ...], base_env: dict) -> None:
    """One untimed cold build first: the method timed first would otherwise also pay what
    only a machine's first run pays (libraries into memory, caches outside dashcad's). The
    package's bytecode is compiled too, into the bench's scratch folder (:func:`child_env`),
    as Python would on a first run."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(Path(__file__).parent)], env=base_env,
                   stdout=subprocess.DEVNULL, check=False)
    shutil.copytree(shipped("designs"), root / "params")
    shutil.copytree(shipped("templates"), root / "templates")
    env = dict(base_env, DASHCAD_CACHE=str(root / "cache"))
    _run([sys.executable, "-m", "dashcad", "--params", str(root / "params"), "build", design, "--out",
          str(root / "out"), "--collision", method, "-q", *extra], env)
    shutil.rmtree(root, ignore_errors=True)


def time_builds(design: str, work: Path, runs: int, methods: tuple[str, ...] = METHODS,
                extra: tuple[str, ...] = ()) -> dict:
    base_env = child_env(work / "pycache")
    warm_up(design, work / "warm-up", methods[0], extra, base_env)
    load0 = os.getloadavg()[0]
    samples: dict = {}
    quality: dict = {}
    for r in range(runs):
        times, quality = one_run(design, work / f"run{r}", methods, extra, base_env)
        for key, value in times.items():
            samples.setdefault(key, []).append(value)
    steps = []
    for method in methods:
        for step, label in STEPS:
            walls = [w for w, _, _ in samples[(method, step)]]
            steps.append({"method": method, "step": step, "label": label, "seconds": round(statistics.median(walls), 3),
                          "all": [round(w, 3) for w in walls],
                          "peak_rss_mb": round(max(m for _, m, _ in samples[(method, step)]), 1),
                          "exit": max(c for _, _, c in samples[(method, step)])})
    secs = {(s["method"], s["step"]): s["seconds"] for s in steps}
    result = {"design": design, "cpus": os.cpu_count(), "runs": runs, "build_options": list(extra),
              "load": [round(load0, 2), round(os.getloadavg()[0], 2)], "steps": steps,
              "tip_vs_cold_pct": {m: round(100 * secs[(m, "tip")] / secs[(m, "cold")], 1) for m in methods},
              "watch_vs_cold_pct": {m: round(100 * secs[(m, "watch")] / secs[(m, "cold")], 1) for m in methods},
              "quality": [{"pipeline": m, "mesh": mesh, **c} for m in methods
                          for mesh, c in sorted(quality[m].items())]}
    if "coacd" in methods:
        result["cold_vs_coacd"] = {m: round(secs[(m, "cold")] / secs[("coacd", "cold")], 3) for m in methods}
    return result


def print_report(result: dict) -> None:
    methods = list(dict.fromkeys(s["method"] for s in result["steps"]))
    secs = {(s["method"], s["step"]): s["seconds"] for s in result["steps"]}
    print(f"dashcad bench: {result['design']} on {result['cpus']} cores, load {result['load'][0]} -> "
          f"{result['load'][1]} (whole processes, wall time, median of {result['runs']} runs"
          + (f", build {' '.join(result['build_options'])}" if result["build_options"] else "") + ")")
    print(f"{'step':<40}" + "".join(f"{m:>11}" for m in methods))
    for step, label in STEPS:
        print(f"{label:<40}" + "".join(f"{secs[(m, step)]:>11.2f}" for m in methods))
    print(f"{'fingertip change / cold':<40}" + "".join(f"{result['tip_vs_cold_pct'][m]:>10.0f}%" for m in methods))
    print(f"{'  the same under --watch / cold':<40}"
          + "".join(f"{result['watch_vs_cold_pct'][m]:>10.0f}%" for m in methods))
    if "cold_vs_coacd" in result:
        print(f"{'cold / coacd cold':<40}" + "".join(f"{result['cold_vs_coacd'][m]:>10.2f}x" for m in methods))
    print(f"\n{'collision mesh':<26} {'pipeline':<10} {'got':<10} {'hulls':>5} {'excess %':>9} {'outward mm':>11} "
          f"{'inward mm':>10}")
    for q in sorted(result["quality"], key=lambda q: (q["mesh"], methods.index(q["pipeline"]))):
        print(f"{q['mesh']:<26} {q['pipeline']:<10} {q['method']:<10} {q['hulls']:>5} {q['excess_volume_pct']:>9.2f} "
              f"{q['outward_deviation_mm']:>11.2f} {q['inward_deviation_mm']:>10.2f}")
    if "naive" in result:
        n = result["naive"]
        print(f"\n{'naive: CoACD on all 17 links in sequence':<40} {n['seconds']:>9.2f} s, {n['hulls']} hulls")
        print(f"dashcad construct cold / naive: {result['cold_vs_naive']:.3f}x")
    if "coacd_study" in result:
        print(f"\n{'mesh':<26} {'faces':>6} {'settings':<30} {'s':>7} {'hulls':>6} {'excess %':>9}")
        for r in result["coacd_study"]:
            print(f"{r['mesh']:<26} {r['faces']:>6} {r['settings']:<30} {r['seconds']:>7.2f} {r['hulls']:>6} "
                  f"{r['excess_pct']:>9.2f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m dashcad.bench", description=__doc__.splitlines()[0])
    ap.add_argument("design", nargs="?", default="v7")
    ap.add_argument("--runs", type=int, default=3, help="repetitions of every step (medians are reported)")
    ap.add_argument("--no-naive", action="store_true", help="skip the naive pipeline")
    ap.add_argument("--no-report", action="store_true", help="time builds without report.html")
    ap.add_argument("--coacd-study", action="store_true", help="measure CoACD settings on the link envelopes")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="dashcad-bench-"))
    try:
        result = time_builds(args.design, work, max(1, args.runs), extra=("--no-report",) if args.no_report else ())
        if not args.no_naive:
            cfg = load_design(args.design, shipped("designs")).params.sim.coacd
            naive, hulls = naive_pipeline(args.design, shipped("designs"), col.coacd_settings(cfg))
            result["naive"] = {"seconds": round(naive, 2), "links": 17, "hulls": hulls}
            cold = next(s["seconds"] for s in result["steps"] if s["method"] == "construct" and s["step"] == "cold")
            result["cold_vs_naive"] = round(cold / naive, 4)
        if args.coacd_study:
            result["coacd_study"] = coacd_study(args.design, shipped("designs"))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    failed = any(s["exit"] for s in result["steps"])
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print_report(result)
        if failed:
            print("a build step failed (see above)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
