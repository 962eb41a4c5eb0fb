"""One design through the benchmark: build (or reuse) its simulation model, search a grasp
per object instance, score every instance against the force, report.

Stages, per object instance:
  search    every candidate's grasp segment, then (if the object is touched by two or
            more links) holds under the probe forces along +-x, +-y, +-z; the candidate
            with most probe successes is chosen (ties: the lower index). The search does
            not depend on ``--seed``: it is the design's grasp, found once.
  evaluate  holds from the chosen grasp at every force level, ``trials`` directions each
            (stratified on the sphere, drawn from the seed); at zero force the direction
            does not matter, so one hold stands for all of them.
Every stage's results are stored under a key of everything that determines them (the
sim model's files, the command map, the benchmark, the scene options, the versions), so
a run that is interrupted and restarted recomputes nothing it had finished and gives the
same numbers; so does a second run with more seeds.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dashcad import __version__
from dashcad.errors import DashcadError
from dashcad.families.hand.evaluate.command import control_map
from dashcad.families.hand.evaluate.config import OBJECT_NAMES, Benchmark, load_benchmark
from dashcad.families.hand.evaluate.controller import candidates
from dashcad.families.hand.evaluate.episodes import AXES, MIN_GRASP_LINKS, Outcome, directions
from dashcad.families.hand.evaluate.objects import object_instance
from dashcad.families.hand.evaluate.runner import (
    BACKENDS,
    UNSTABLE,
    Context,
    GraspJob,
    GraspResult,
    HoldJob,
    make_runner,
)
from dashcad.families.hand.evaluate.scene import SceneOptions
from dashcad.families.hand.evaluate.score import instance_score
from dashcad.family import EvalOptions, Progress
from dashcad.mujoco_env import load_mujoco
from dashcad.paths import replace_atomically

BENCH_VERSION = 2  # bump when what an episode simulates, how it is judged or how it is stored changes
DEFAULT_BACKEND = "rollout"  # measured faster on 2 cores (README "Evaluate: speed")


@dataclass
class Timing:
    """Work actually simulated in this run (cached results cost nothing)."""

    grasps: int = 0
    holds: int = 0
    cached_holds: int = 0
    sim_s: float = 0.0
    started: float = field(default_factory=time.perf_counter)
    cpu0: float = field(default_factory=lambda: cpu_seconds())
    machine0: tuple | None = field(default_factory=lambda: machine_times())

    def plain(self, backend: str, jobs: int) -> dict:
        wall = time.perf_counter() - self.started
        cpu = cpu_seconds() - self.cpu0
        return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "load_avg_1min": round(os.getloadavg()[0], 2),
                "machine_busy_pct": busy_pct(self.machine0, machine_times()),
                "grasp_segments": self.grasps, "episodes": self.holds,
                "cached_episodes": self.cached_holds, "episodes_per_s": round(self.holds / wall, 2) if wall else 0.0,
                "simulated_s": round(self.sim_s, 1), "sim_to_wall": round(self.sim_s / wall, 1) if wall else 0.0,
                "backend": backend, "jobs": jobs}


def cpu_seconds() -> float:
    """CPU time of this process, its threads and its finished children (user + system):
    on a busy machine, what the run would take on idle cores is about cpu / cores."""
    import resource
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def machine_times() -> tuple[int, int, int] | None:
    """(total, idle, steal) jiffies of the whole machine (Linux), to say how loaded it was."""
    try:
        with open("/proc/stat") as stat:
            f = [int(x) for x in stat.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    return sum(f), f[3] + (f[4] if len(f) > 4 else 0), f[7] if len(f) > 7 else 0


def busy_pct(a, b) -> dict | None:
    """Share of the machine's CPU time that was busy (anyone) and stolen by the host."""
    if a is None or b is None or b[0] <= a[0]:
        return None
    total = b[0] - a[0]
    return {"busy": round(100 * (1 - (b[1] - a[1]) / total), 1), "steal": round(100 * (b[2] - a[2]) / total, 1)}


class Store:
    """Results on disk, one JSON file per stage and instance, written atomically. Each
    file holds its name, a format number and the SHA-256 of its value: an entry that
    fails any of them (damaged, edited, from another stage or version) is deleted and
    recomputed, and its name kept in ``healed`` for the report's warnings."""

    FORMAT = 2

    def __init__(self, root: Path):
        self.root = root
        self.healed: list[str] = []

    def get(self, name: str):
        path = self.root / f"{name}.json"
        try:
            raw = path.read_bytes()
        except OSError:
            return None
        try:
            entry = json.loads(raw)
            ok = (isinstance(entry, dict) and entry.get("format") == self.FORMAT and entry.get("name") == name
                  and entry.get("sha256") == _digest(entry.get("value")))
        except (ValueError, RecursionError):
            ok = False
        if ok:
            return entry["value"]
        self.healed.append(name)
        with contextlib.suppress(OSError):
            path.unlink()
        return None

    def put(self, name: str, value) -> None:
        entry = {"format": self.FORMAT, "name": name, "sha256": _digest(value), "value": value}
        with contextlib.suppress(OSError):  # an unwritable cache only costs time
            replace_atomically(self.root / f"{name}.json", json.dumps(entry, sort_keys=True).encode())


def _digest(value) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()


def default_cache_root(opts: EvalOptions) -> Path:
    if opts.cache_dir is not None:
        return Path(opts.cache_dir)
    from dashcad.export.collision import default_cache_dir
    return default_cache_dir()


def sim_model(design, opts: EvalOptions, progress: Progress) -> tuple[str, str]:
    """(the design's MJCF, a hash of what the benchmark reads of it: the MJCF and its
    meshes, not the URDF or other writers' files): built as ``dashcad build --only sim``
    into OUT/evaluate/models/ (the user's own builds are never touched; nothing is rebuilt
    when it is up to date, and CoACD results come from the shared cache)."""
    from dashcad.build import BuildOptions, build
    res = build(design, BuildOptions(out_dir=Path(opts.out_dir) / "evaluate" / "models", only="sim",
                                     collision=opts.collision, jobs=opts.jobs, cache_dir=opts.cache_dir,
                                     preview=False, report=False), progress)
    m = res.manifest
    model = m["targets"]["sim"]["model"]
    files = {k: v for k, v in m["files"].items() if k == model or k.startswith("sim/meshes/")}
    digest = hashlib.sha256(json.dumps(files, sort_keys=True).encode()).hexdigest()
    return str(res.out / model), digest


def selection(bench: Benchmark, opts: EvalOptions) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """The objects and scales to run; a clear error for unknown ones."""
    names = opts.objects or OBJECT_NAMES
    bad = [n for n in names if n not in OBJECT_NAMES]
    if bad:
        raise DashcadError(f"unknown object{'s' if len(bad) > 1 else ''} {', '.join(bad)}\n"
                           f"  fix:  use some of: {', '.join(OBJECT_NAMES)}")
    scales = opts.scales or bench.objects.scales
    if any(not 0.2 <= s <= 3 for s in scales):
        raise DashcadError(f"scales must be between 0.2 and 3 (got {', '.join(map(str, scales))})\n"
                           "  fix:  use e.g. --scales 0.75,1,1.25")
    if opts.backend not in BACKENDS + ("auto",):
        raise DashcadError(f"unknown backend '{opts.backend}'\n  fix:  use auto, {', '.join(BACKENDS)}")
    return tuple(dict.fromkeys(names)), tuple(sorted(set(scales)))


def force_levels(bench: Benchmark) -> np.ndarray:
    return np.linspace(0.0, bench.force.max_n, bench.force.levels)


def evaluate_design(design, opts: EvalOptions, progress: Progress, scene: SceneOptions | None = None,
                    bench: Benchmark | None = None) -> dict:
    """The benchmark report of one design (JSON-able). ``scene`` and ``bench`` replace the
    scene options and the benchmark definition (tests, studies)."""
    scene = scene or SceneOptions()
    bench = (bench or load_benchmark(opts.definition)).with_force(opts.forces, opts.trials)
    names, scales = selection(bench, opts)
    mjcf, sim_hash = sim_model(design, opts, progress)
    cmap = control_map(mjcf, design.family.session(design).model())
    ctx = Context(mjcf, bench, scene, cmap)
    mujoco = load_mujoco()
    versions = [BENCH_VERSION, __version__, mujoco.__version__]
    key = hashlib.sha256(json.dumps(versions + [sim_hash, ctx.episode_key]).encode())
    store = Store(default_cache_root(opts) / "evaluate" / key.hexdigest()[:24])
    backend = DEFAULT_BACKEND if opts.backend == "auto" else opts.backend
    jobs = opts.jobs or os.cpu_count() or 1
    timing = Timing()
    insts = [(n, s) for n in names for s in scales]
    track = Tracker(progress, len(insts) * planned(bench, len(opts.seeds)))
    runner = None
    try:
        def get_runner():
            nonlocal runner
            runner = runner or make_runner(backend, ctx, jobs)
            return runner
        rows = [run_instance(get_runner, store, bench, n, s, opts.seeds, timing, track) for n, s in insts]
    finally:
        if runner is not None:
            runner.close()
    out = report(design, bench, cmap.source, rows, opts.seeds, timing.plain(backend, jobs))
    if store.healed:  # said, and recomputed: the numbers are those of a clean cache
        out["warnings"] = [f"the evaluation cache entry {n} ({store.root}) was damaged: deleted and recomputed"
                           for n in store.healed]
    return out


def planned(bench: Benchmark, seeds: int) -> int:
    """Grasp and hold segments an instance may need (the progress bar's unit: the probes a
    grasp that missed the object skips are counted as done)."""
    s = bench.search
    f = bench.force
    return s.candidates * (1 + len(s.probe_forces_n) * s.probe_directions) + seeds * f.levels * f.trials


class Tracker:
    def __init__(self, progress: Progress, total: int):
        self.progress, self.total, self.done = progress, total, 0

    def __call__(self, n: int) -> None:
        self.done += n
        self.progress("grasps and holds", min(self.done, self.total), self.total)


def run_instance(get_runner, store: Store, bench: Benchmark, name: str, scale: float, seeds, timing: Timing,
                 track: Tracker) -> dict:
    label = f"{name}-{scale:g}"
    found = store.get(f"search-{label}")
    if found is None:
        found = search(get_runner(), bench, name, scale, timing, track)
        store.put(f"search-{label}", found)
    else:
        s = bench.search
        timing.cached_holds += found["probes"] * sum(g["links"] >= MIN_GRASP_LINKS for g in found["grasps"])
        track(s.candidates * (1 + len(s.probe_forces_n) * s.probe_directions))
    best = found["chosen"]
    grasp = GraspResult(tuple(found["grasps"][best]["lift_state"]), found["grasps"][best]["links"])
    per_seed = {}
    f = bench.force
    for seed in seeds:
        name_s = f"eval-{label}-s{seed}-{f.levels}x{f.trials}"
        got = store.get(name_s)
        if got is None:
            got = evaluate_grasp(get_runner(), bench, name, scale, best, grasp, seed, timing, track)
            store.put(name_s, got)
        else:
            timing.cached_holds += scored_holds(bench, grasp)
            track(f.levels * f.trials)
        per_seed[str(seed)] = got
    cand = candidates(bench, object_instance(name, scale, bench.objects))[best]
    return instance_score(name, scale, cand.label, found, force_levels(bench), per_seed, bench.force.max_n)


def hold_time(bench: Benchmark) -> float:
    return bench.task.lift_s + bench.task.hold_s


def grasp_time(bench: Benchmark) -> float:
    t = bench.task
    return t.settle_s + t.approach_s + t.close_s + t.squeeze_s


def search(runner, bench: Benchmark, name: str, scale: float, timing: Timing, track: Tracker) -> dict:
    """Grasp every candidate, probe those that touch the object, choose the best."""
    s = bench.search
    grasps = runner.run([GraspJob(name, scale, c) for c in range(s.candidates)], track)
    timing.grasps += len(grasps)
    timing.sim_s += len(grasps) * grasp_time(bench)
    probes = [(c, f * AXES[k]) for c in range(s.candidates) if grasps[c].links >= MIN_GRASP_LINKS
              for f in s.probe_forces_n for k in range(s.probe_directions)]
    n_probe = len(s.probe_forces_n) * s.probe_directions
    track(s.candidates * (1 + n_probe) - len(probes))
    outcomes = runner.run([HoldJob(name, scale, c, grasps[c].lift_state, grasps[c].links, tuple(map(float, fv)))
                           for c, fv in probes], track)
    timing.holds += len(probes)
    timing.sim_s += len(probes) * hold_time(bench)
    wins = [0] * s.candidates
    for (c, _), o in zip(probes, outcomes, strict=True):
        wins[c] += o.success
    chosen = max(range(s.candidates), key=lambda c: (wins[c], grasps[c].links, -c))
    return {"grasps": [{"lift_state": list(g.lift_state), "links": g.links} for g in grasps],
            "probe_wins": wins, "probes": n_probe, "chosen": chosen}


def scored_holds(bench: Benchmark, grasp: GraspResult) -> int:
    """The hold episodes ``evaluate_grasp`` simulates for a grasp: one at no force (every
    direction is the same episode), ``trials`` per other level; none if nothing holds."""
    if grasp.links < MIN_GRASP_LINKS:
        return 0
    return sum(1 if mag == 0.0 else bench.force.trials for mag in force_levels(bench))


def evaluate_grasp(runner, bench: Benchmark, name: str, scale: float, cand: int, grasp: GraspResult, seed: int,
                   timing: Timing, track: Tracker) -> list[list[dict]]:
    """Outcomes (plain) per force level, ``trials`` each, from the chosen grasp."""
    f = bench.force
    levels = force_levels(bench)
    rng_key = [seed, OBJECT_NAMES.index(name), int(round(scale * 1000))]
    jobs, where = [], []
    for k, mag in enumerate(levels):
        # no force: every direction is the same episode
        dirs = np.zeros((1, 3)) if mag == 0.0 else mag * directions(f.trials, np.random.default_rng(rng_key + [k]))
        for dv in dirs:
            where.append(k)
            jobs.append(HoldJob(name, scale, cand, grasp.lift_state, grasp.links, tuple(map(float, dv))))
    simulated = grasp.links >= MIN_GRASP_LINKS
    if simulated:
        outcomes = runner.run(jobs, track)
        timing.holds += len(jobs)
        timing.sim_s += len(jobs) * hold_time(bench)
    else:  # nothing holds the object (or the grasp diverged): no need to simulate
        outcomes = [Outcome("unstable" if grasp.links == UNSTABLE else "no_grasp", 0.0, 0.0, 0.0)] * len(jobs)
    track(f.levels * f.trials - (len(jobs) if simulated else 0))
    per_level: list[list[dict]] = [[] for _ in levels]
    for k, o in zip(where, outcomes, strict=True):
        per_level[k].append(o.plain())
    return [lv * f.trials if len(lv) == 1 else lv for lv in per_level]


def report(design, bench: Benchmark, source: str, rows: list[dict], seeds, timing: dict) -> dict:
    from dashcad.families.hand.evaluate.score import design_summary
    ref = design.params.reference.sim_auc
    return {"design": design.name, "family": design.family.name, "params_hash": design.params_hash,
            "command_map": source, "seeds": list(seeds),
            "benchmark": {"key": bench.key[:16], "force_max_n": bench.force.max_n, "force_levels": bench.force.levels,
                          "trials": bench.force.trials, "candidates": bench.search.candidates,
                          "timestep_s": bench.task.timestep_s or None},
            "instances": rows, **design_summary(rows, seeds), "thesis_table_7_4": dict(ref) if ref else None,
            "timing": timing}


def measure_backends(design, opts: EvalOptions, progress: Progress, holds: int = 96) -> list[dict]:
    """The same work (the sphere at 1x: every candidate's grasp, then ``holds`` holds
    from the first candidate that touches it) on each backend: wall and CPU time, episodes
    per second, and whether the results are identical."""
    bench = load_benchmark(opts.definition)
    mjcf, _ = sim_model(design, opts, progress)
    ctx = Context(mjcf, bench, SceneOptions(), control_map(mjcf, design.family.session(design).model()))
    jobs = opts.jobs or os.cpu_count() or 1
    rows, results = [], []
    for backend in BACKENDS:
        t0, c0 = time.perf_counter(), cpu_seconds()
        runner = make_runner(backend, ctx, jobs)
        try:
            grasps = runner.run([GraspJob("sphere", 1.0, c) for c in range(bench.search.candidates)])
            g = next((k for k, r in enumerate(grasps) if r.links >= MIN_GRASP_LINKS), 0)
            dirs = directions(holds, np.random.default_rng(0))
            t1 = time.perf_counter()
            out = runner.run([HoldJob("sphere", 1.0, g, grasps[g].lift_state, grasps[g].links,
                                      tuple(map(float, 0.8 * d))) for d in dirs])
            t2 = time.perf_counter()
        finally:
            runner.close()
        cpu = cpu_seconds() - c0
        results.append((grasps, out))
        rows.append({"backend": backend, "jobs": jobs, "wall_s": round(t2 - t0, 2), "holds_wall_s": round(t2 - t1, 2),
                     "cpu_s": round(cpu, 2), "episodes_per_s": round(holds / (t2 - t1), 1),
                     "sim_to_wall": round(holds * hold_time(bench) / (t2 - t1), 1),
                     "load_avg_1min": round(os.getloadavg()[0], 2)})
    for r in rows:
        r["identical"] = all(res == results[0] for res in results)
    return rows
