"""Episodes: what is simulated, and how its outcome is judged.

A scripted episode is two segments. The *grasp* segment (settle, approach, close,
squeeze) does not depend on the force, so it is simulated once per grasp candidate and its
final state saved; every *hold* segment (lift and hold, the unknown force on from the
lift's first step) branches from that state. A closed-loop policy (:func:`run_policy`)
plays the same task step by step, with the force switched on at the same time.

Outcome of a hold (every step of it is checked, in the palm frame):
  success   the object was lifted and stayed within ``tolerance_mm`` / ``tolerance_deg``
            of its pose relative to the palm when the lift began, until the end;
  no_grasp  at the lift the object touched fewer than two of the hand's links, or it
            never rose with the hand;
  dropped   it left the hand (farther than ``drop_mm`` from its grasped pose, or back
            near the table at the end);
  slipped   it stayed in the hand but moved or turned beyond the tolerance;
  unstable  MuJoCo warned (the simulation diverged): a failure, counted apart so that
            a model or timestep that does not simulate cleanly shows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dashcad.families.hand.evaluate.config import Benchmark
from dashcad.families.hand.evaluate.controller import Observation, Plan, Policy, TaskInfo
from dashcad.families.hand.evaluate.scene import Scene
from dashcad.mujoco_env import load_mujoco

OUTCOMES = ("success", "no_grasp", "slipped", "dropped", "unstable")
MIN_GRASP_LINKS = 2


@dataclass(frozen=True)
class ControlLayout:
    """Where each user input sits in a control vector of ``spec`` (mj_getState order)."""

    spec: int
    ctrl: slice
    xfrc: slice
    mocap_pos: slice
    mocap_quat: slice
    size: int


def control_layout(m) -> ControlLayout:
    mujoco = load_mujoco()
    S = mujoco.mjtState
    parts = (("ctrl", S.mjSTATE_CTRL), ("xfrc", S.mjSTATE_XFRC_APPLIED), ("mocap_pos", S.mjSTATE_MOCAP_POS),
             ("mocap_quat", S.mjSTATE_MOCAP_QUAT))
    spec, at, out = 0, 0, {}
    for name, bit in parts:  # mj_getState concatenates the components in bit order
        n = mujoco.mj_stateSize(m, bit.value)
        out[name] = slice(at, at + n)
        at += n
        spec |= bit.value
    return ControlLayout(spec, out["ctrl"], out["xfrc"], out["mocap_pos"], out["mocap_quat"], at)


def state_size(m) -> int:
    mujoco = load_mujoco()
    return mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS.value)


def qpos_of(states: np.ndarray, nq: int) -> np.ndarray:
    """qpos out of FULLPHYSICS states (time first, then qpos)."""
    return states[..., 1:1 + nq]


@dataclass(frozen=True)
class Segment:
    """A stretch of simulation: from ``state0`` (FULLPHYSICS) and ``warmstart0``, apply
    ``controls`` (one row per step, :class:`ControlLayout`)."""

    state0: np.ndarray
    warmstart0: np.ndarray
    controls: np.ndarray


def initial_state(scene: Scene, plan: Plan) -> np.ndarray:
    """The scene at the start of a planned episode: object at rest, hand at the plan's
    start pose, joints at their pre-shape."""
    mujoco = load_mujoco()
    m = scene.model
    d = mujoco.MjData(m)
    d.qpos[scene.palm_qadr:scene.palm_qadr + 7] = plan.palm_pose0
    d.qpos[scene.joint_qadr] = plan.q0
    d.mocap_pos[0] = plan.palm_pose0[:3]
    d.mocap_quat[0] = plan.palm_pose0[3:]
    mujoco.mj_forward(m, d)
    out = np.empty(state_size(m))
    mujoco.mj_getState(m, d, out, mujoco.mjtState.mjSTATE_FULLPHYSICS.value)
    return out


def controls(scene: Scene, plan: Plan, start: int, stop: int, force_n: np.ndarray | None = None) -> np.ndarray:
    """Control rows for plan steps [start, stop), the force (world, N) on the object's
    centre of mass if given."""
    lay = control_layout(scene.model)
    rows = np.zeros((stop - start, lay.size))
    rows[:, lay.ctrl] = plan.ctrl[start:stop]
    rows[:, lay.mocap_pos] = plan.flange_pos[start:stop]
    rows[:, lay.mocap_quat] = plan.flange_quat
    if force_n is not None:
        b = scene.object_body
        rows[:, lay.xfrc.start + 6 * b:lay.xfrc.start + 6 * b + 3] = force_n
    return rows


def grasp_segment(scene: Scene, plan: Plan) -> Segment:
    """Settle, approach, close and squeeze: the force-free part of a scripted episode."""
    return Segment(initial_state(scene, plan), np.zeros(scene.model.nv), controls(scene, plan, 0, plan.lift_step))


def hold_segment(scene: Scene, plan: Plan, lift_state: np.ndarray, force_n: np.ndarray) -> Segment:
    """Lift and hold from the grasp's final state, the force on from the first step; the
    solver starts cold at the branch point (a saved state carries no warm start)."""
    return Segment(lift_state, np.zeros(scene.model.nv), controls(scene, plan, plan.lift_step, len(plan.ctrl), force_n))


def grasp_links(scene: Scene, state: np.ndarray) -> int:
    """How many distinct links of the hand touch the object in ``state``."""
    mujoco = load_mujoco()
    m = scene.model
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS.value)
    mujoco.mj_forward(m, d)
    links = set()
    for c in d.contact[:d.ncon]:
        b1, b2 = m.geom_bodyid[c.geom[0]], m.geom_bodyid[c.geom[1]]
        if scene.object_body in (b1, b2):
            other = b2 if b1 == scene.object_body else b1
            if other != 0:  # not the table (world)
                links.add(int(other))
    return len(links)


@dataclass(frozen=True)
class Outcome:
    """How one hold ended, and the numbers behind the verdict (mm, deg)."""

    result: str
    max_shift_mm: float
    max_turn_deg: float
    lift_mm: float

    @property
    def success(self) -> bool:
        return self.result == "success"

    def plain(self) -> dict:
        return {"result": self.result, "max_shift_mm": round(self.max_shift_mm, 3),
                "max_turn_deg": round(self.max_turn_deg, 3), "lift_mm": round(self.lift_mm, 3)}


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=-1)


def _conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    qv = np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)
    return _quat_mul(_quat_mul(q, qv), _conj(q))[..., 1:]


def relative_pose(qpos: np.ndarray, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Object pose in the palm frame along a qpos trajectory: (positions, quaternions)."""
    pp, pq = qpos[..., scene.palm_qadr:scene.palm_qadr + 3], qpos[..., scene.palm_qadr + 3:scene.palm_qadr + 7]
    op, oq = qpos[..., scene.object_qadr:scene.object_qadr + 3], qpos[..., scene.object_qadr + 3:scene.object_qadr + 7]
    pq = pq / np.linalg.norm(pq, axis=-1, keepdims=True)
    inv = _conj(pq)
    return _rotate(inv, op - pp), _quat_mul(inv, oq)


def judge(scene: Scene, bench: Benchmark, lift_state: np.ndarray, links: int, qpos: np.ndarray) -> Outcome:
    """The outcome of a hold from its qpos trajectory (one row per step)."""
    t = bench.task
    q0 = qpos_of(lift_state, scene.model.nq)
    p0, r0 = relative_pose(q0, scene)
    p, r = relative_pose(qpos, scene)
    shift = np.linalg.norm(p - p0, axis=-1) * 1000.0
    dot = np.abs(np.sum(r0 * r, axis=-1))  # cos of half the turn between the two orientations
    turn = np.degrees(2 * np.arccos(np.clip(dot, 0.0, 1.0)))
    z_rest = scene.model.qpos0[scene.object_qadr + 2]
    oz = qpos[:, scene.object_qadr + 2]
    rose = float(oz.max() - z_rest) * 1000.0
    final = float(oz[-1] - z_rest) * 1000.0
    s, r_ = float(shift.max()), float(turn.max())
    if links < MIN_GRASP_LINKS or rose < 0.2 * t.lift_mm:
        verdict = "no_grasp"
    elif s > t.drop_mm or final < 0.5 * t.lift_mm:
        verdict = "dropped"
    elif s > t.tolerance_mm or r_ > t.tolerance_deg:
        verdict = "slipped"
    else:
        verdict = "success"
    return Outcome(verdict, s, r_, final)


def directions(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice) under a
    random rotation: stratified random directions, so few trials cover every side."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = k * math.pi * (3 - math.sqrt(5))
    pts = np.column_stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
    Q, Rr = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(Rr))  # a uniformly random rotation
    return pts @ Q.T


# probe directions, the most telling first: pulled down (with gravity), sideways, then the rest
AXES = np.array([[0, 0, -1.0], [1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [-1.0, 0, 0], [0, -1.0, 0]])


def run_policy(scene: Scene, bench: Benchmark, task: TaskInfo, policy: Policy, force_n: np.ndarray,
               lift_step: int, nstep: int) -> tuple[np.ndarray, np.ndarray]:
    """Play ``policy`` closed loop for ``nstep`` steps, the force on from ``lift_step``;
    returns (qpos of every step from the lift on, the FULLPHYSICS state at the lift)."""
    mujoco = load_mujoco()
    m = scene.model
    d = mujoco.MjData(m)
    palm0, q0 = policy.reset(task)
    d.qpos[scene.palm_qadr:scene.palm_qadr + 7] = palm0
    d.qpos[scene.joint_qadr] = q0
    d.mocap_pos[0], d.mocap_quat[0] = palm0[:3], palm0[3:]
    mujoco.mj_forward(m, d)
    lift_state = np.empty(state_size(m))
    out = np.empty((nstep - lift_step, m.nq))
    for k in range(nstep):
        if k == lift_step:
            mujoco.mj_getState(m, d, lift_state, mujoco.mjtState.mjSTATE_FULLPHYSICS.value)
            d.qacc_warmstart[:] = 0  # the branch point starts the solver cold, as a hold segment does
            d.xfrc_applied[scene.object_body, :3] = force_n
        a = policy.act(observe(scene, task, d, k * scene.timestep))
        d.ctrl[:], d.mocap_pos[0], d.mocap_quat[0] = a.motor_ctrl, a.flange_pos, a.flange_quat
        mujoco.mj_step(m, d)
        if k >= lift_step:
            out[k - lift_step] = d.qpos
    return out, lift_state


def observe(scene: Scene, task: TaskInfo, d, time_s: float) -> Observation:
    return Observation(time_s, d.qpos[scene.joint_qadr].copy(), d.site_xpos[scene.tip_sites].copy(),
                       d.qpos[scene.palm_qadr:scene.palm_qadr + 7].copy(),
                       d.qpos[scene.object_qadr:scene.object_qadr + 7].copy(), task.object_id, task.obj.scale)

