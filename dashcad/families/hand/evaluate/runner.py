"""Running segments in parallel on the CPU cores, two ways with the same results:

* ``rollout``: MuJoCo's rollout module, a thread pool in C (the GIL released) stepping
  a batch of segments that share a scene; the controls (motor commands, the flange's
  mocap pose, the force as ``xfrc_applied``) are arrays prepared up front.
* ``pool``: a process pool, each worker stepping its segments with ``mj_step`` exactly as
  rollout does (state set, warm start, the control row applied before every step).

Both step the same states with the same inputs in the same order, so they give identical
trajectories (tests check it); which is faster is measured (``--backend`` and the README).
A job is small (which object, which candidate, the force): every process builds its
scenes and plans once from the shared :class:`Context`.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from dashcad.families.hand.evaluate.command import ControlMap
from dashcad.families.hand.evaluate.config import Benchmark
from dashcad.families.hand.evaluate.controller import Plan, candidates, scripted_plan
from dashcad.families.hand.evaluate.episodes import (
    Outcome,
    Segment,
    control_layout,
    grasp_links,
    grasp_segment,
    hold_segment,
    judge,
    qpos_of,
    state_size,
)
from dashcad.families.hand.evaluate.scene import Scene, SceneOptions, SceneRecipe
from dashcad.mujoco_env import load_mujoco
from dashcad.params.schema import to_plain

BACKENDS = ("rollout", "pool")
BATCH = 32  # segments per rollout call (bounds the control and state arrays)


@dataclass(frozen=True)
class Context:
    """What every job of one design's evaluation shares."""

    mjcf: str
    bench: Benchmark
    options: SceneOptions
    cmap: ControlMap

    @property
    def key(self) -> str:
        """What its episodes depend on besides the model's file (which one, for workers)."""
        return hashlib.sha256(f"{self.mjcf}|{self.episode_key}".encode()).hexdigest()

    @property
    def episode_key(self) -> str:
        """The benchmark, the scene options and the command map (not where the model is)."""
        blob = json.dumps({"bench": self.bench.grasp_key, "options": to_plain(self.options),
                           "A": self.cmap.A.round(12).tolist(), "b": self.cmap.b.round(12).tolist(),
                           "lo": self.cmap.lo.round(12).tolist(), "hi": self.cmap.hi.round(12).tolist()},
                          sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()


@dataclass(frozen=True)
class GraspJob:
    obj: str
    scale: float
    cand: int


@dataclass(frozen=True)
class HoldJob:
    obj: str
    scale: float
    cand: int
    lift_state: tuple[float, ...]
    links: int
    force_n: tuple[float, float, float]


UNSTABLE = -1  # GraspResult.links of a grasp whose simulation raised a MuJoCo warning


@dataclass(frozen=True)
class GraspResult:
    """The state where the lift begins, and how many hand links then touch the object
    (:data:`UNSTABLE` if the simulation warned)."""

    lift_state: tuple[float, ...]
    links: int


class Library:
    """Scenes and plans of one context, each built once per process."""

    def __init__(self, ctx: Context):
        self.ctx = ctx
        self._scenes: dict = {}
        self._plans: dict = {}

    def scene(self, obj: str, scale: float) -> Scene:
        k = (obj, scale)
        if k not in self._scenes:
            self._scenes[k] = Scene(SceneRecipe(self.ctx.mjcf, obj, scale, self.ctx.bench, self.ctx.options))
        return self._scenes[k]

    def plan(self, obj: str, scale: float, cand: int) -> Plan:
        k = (obj, scale, cand)
        if k not in self._plans:
            sc = self.scene(obj, scale)
            c = candidates(self.ctx.bench, sc.obj)[cand]
            self._plans[k] = scripted_plan(sc, self.ctx.cmap, self.ctx.bench, c, sc.obj)
        return self._plans[k]

    def segment(self, job) -> Segment:
        sc, plan = self.scene(job.obj, job.scale), self.plan(job.obj, job.scale, job.cand)
        if isinstance(job, GraspJob):
            return grasp_segment(sc, plan)
        return hold_segment(sc, plan, np.asarray(job.lift_state), np.asarray(job.force_n))

    def finish(self, job, states: np.ndarray):
        """A job's result from its segment's states (one row per step)."""
        sc = self.scene(job.obj, job.scale)
        stable = bool(np.all(np.diff(states[:, 0]) > 0))  # time stops where MuJoCo warned (rollout's rule)
        if isinstance(job, GraspJob):
            last = states[-1]
            return GraspResult(tuple(float(x) for x in last), grasp_links(sc, last) if stable else UNSTABLE)
        if not stable:
            return Outcome("unstable", 0.0, 0.0, 0.0)
        return judge(sc, self.ctx.bench, np.asarray(job.lift_state), job.links, qpos_of(states, sc.model.nq))


def step_segments(m, d, segments: Sequence[Segment]) -> list[np.ndarray]:
    """Step each segment as MuJoCo's rollout does: set the state and warm start, then
    before every step apply the control row; record the state after every step."""
    mujoco = load_mujoco()
    spec = control_layout(m).spec
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS.value
    out = []
    for seg in segments:
        mujoco.mj_setState(m, d, seg.state0, full)
        d.qacc_warmstart[:] = seg.warmstart0
        for i in range(len(d.warning)):
            d.warning[i].number = 0
        states = np.empty((len(seg.controls), state_size(m)))
        for t, row in enumerate(seg.controls):
            if any(w.number for w in d.warning):  # as rollout: a warning freezes the rest
                states[t:] = states[t - 1] if t else seg.state0
                break
            mujoco.mj_setState(m, d, row, spec)
            mujoco.mj_step(m, d)
            mujoco.mj_getState(m, d, states[t], full)
        out.append(states)
    return out


def _by_scene(jobs: Sequence) -> dict[tuple, list[int]]:
    groups: dict[tuple, list[int]] = {}
    for i, j in enumerate(jobs):
        groups.setdefault((j.obj, j.scale), []).append(i)
    return groups


class RolloutRunner:
    """MuJoCo's rollout thread pool, one batch per scene."""

    name = "rollout"

    def __init__(self, ctx: Context, jobs: int):
        from mujoco import rollout
        self.lib = Library(ctx)
        self.nthread = max(1, jobs)
        self._pool = rollout.Rollout(nthread=self.nthread if self.nthread > 1 else 0)
        self._datas: dict = {}

    def run(self, jobs: Sequence, done: Callable[[int], None] | None = None) -> list:
        mujoco = load_mujoco()
        out: list = [None] * len(jobs)
        for key, idx in _by_scene(jobs).items():
            sc = self.lib.scene(*key)
            if key not in self._datas:
                self._datas[key] = [mujoco.MjData(sc.model) for _ in range(self.nthread)]
            for lo in range(0, len(idx), BATCH):
                part = idx[lo:lo + BATCH]
                segs = [self.lib.segment(jobs[i]) for i in part]
                states = self._roll(sc, self._datas[key], segs)
                for i, st in zip(part, states, strict=True):
                    out[i] = self.lib.finish(jobs[i], st)
                if done:
                    done(len(part))
        return out

    def _roll(self, sc: Scene, datas, segs: list[Segment]) -> list[np.ndarray]:
        lengths = {len(s.controls) for s in segs}
        assert len(lengths) == 1, "a batch shares one segment length"
        state, _ = self._pool.rollout(sc.model, datas, np.stack([s.state0 for s in segs]),
                                      np.stack([s.controls for s in segs]),
                                      control_spec=control_layout(sc.model).spec,
                                      initial_warmstart=np.stack([s.warmstart0 for s in segs]))
        return list(state)

    def close(self) -> None:
        self._pool.close()


_WORKER: dict = {}


def _pool_work(ctx: Context, jobs: list) -> list:
    """A worker's share: build (once) the scenes, step its segments, judge them."""
    mujoco = load_mujoco()
    lib = _WORKER.get(ctx.key)
    if lib is None:
        _WORKER.clear()
        lib = _WORKER[ctx.key] = Library(ctx)
    out = []
    for key, idx in _by_scene(jobs).items():
        sc = lib.scene(*key)
        d = mujoco.MjData(sc.model)
        segs = [lib.segment(jobs[i]) for i in idx]
        for i, st in zip(idx, step_segments(sc.model, d, segs), strict=True):
            out.append((i, lib.finish(jobs[i], st)))
    return [r for _, r in sorted(out, key=lambda x: x[0])]


class PoolRunner:
    """A process pool; jobs go out in chunks that share a scene."""

    name = "pool"

    def __init__(self, ctx: Context, jobs: int):
        import multiprocessing as mp
        self.ctx = ctx
        self.workers = max(1, jobs)
        self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"),
                                         initializer=_quiet_worker)

    def run(self, jobs: Sequence, done: Callable[[int], None] | None = None) -> list:
        chunks = []
        for idx in _by_scene(jobs).values():
            size = max(1, min(16, -(-len(idx) // self.workers)))
            chunks += [idx[lo:lo + size] for lo in range(0, len(idx), size)]
        futures = [(c, self._pool.submit(_pool_work, self.ctx, [jobs[i] for i in c])) for c in chunks]
        out: list = [None] * len(jobs)
        for c, f in futures:
            for i, r in zip(c, f.result(), strict=True):
                out[i] = r
            if done:
                done(len(c))
        return out

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


def _quiet_worker() -> None:
    load_mujoco()  # the headless backend before anything in the worker imports MuJoCo


def make_runner(backend: str, ctx: Context, jobs: int | None):
    n = jobs or os.cpu_count() or 1
    return RolloutRunner(ctx, n) if backend == "rollout" else PoolRunner(ctx, n)
