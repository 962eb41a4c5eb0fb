"""Who moves the hand: the :class:`Policy` interface and the scripted grasp controller.

A policy maps an :class:`Observation` to an :class:`Action` (motor commands and the arm
flange's target pose). The thesis trained one reinforcement-learning policy per design
(conditioned on a one-hot object id) to pick up *and reorient* each object in hand; a
learned policy plugs in here. The scripted controller below only picks up and holds: it
approaches, closes a synergy through the design's own command map (joint targets ->
motor commands, as a teleoperator commands the real hand), lifts and holds. It ignores its
observations, so its whole episode is a plan computed up front (:meth:`ScriptedGrasp.plan`),
which lets the runner batch episodes and branch them after the grasp closes.

Grasp candidates (approach pose x synergy) are drawn from the benchmark's own seed, per
object instance, so every design meets the same candidates; what a candidate becomes on a
design (where the palm goes) follows from that design's kinematics (:func:`place`): its
tip sites along the synergy give the opposition axis and the closure at which the digits
span the object, whose midpoint goes on the object's centre, and the palm is raised until
the pre-shaped hand clears the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from dashcad.families.hand.evaluate.command import ControlMap
from dashcad.families.hand.evaluate.config import FINGERS, OBJECT_NAMES, Benchmark, Synergy
from dashcad.families.hand.evaluate.objects import ObjectInstance
from dashcad.families.hand.evaluate.scene import Scene, quat_of
from dashcad.mujoco_env import load_mujoco
from dashcad.units import mm_to_m


@dataclass(frozen=True)
class Observation:
    """What a policy sees each control step (SI units, world frame)."""

    time_s: float
    joint_pos: np.ndarray  # hand joints (rad), in the scene's joint order
    tip_pos: np.ndarray  # (4, 3) thumb, index, middle, ring tips
    palm_pose: np.ndarray  # (7,) position, quaternion (w, x, y, z)
    object_pose: np.ndarray  # (7,)
    object_id: np.ndarray  # one-hot over the six objects (the thesis's conditioning)
    scale: float


@dataclass(frozen=True)
class Action:
    motor_ctrl: np.ndarray  # (nu,) in the scene's actuator order
    flange_pos: np.ndarray  # (3,) target of the arm's flange (the hand's root)
    flange_quat: np.ndarray  # (4,)


@dataclass(frozen=True)
class TaskInfo:
    """What a policy is told when an episode starts."""

    scene: Scene
    obj: ObjectInstance
    bench: Benchmark

    @property
    def object_id(self) -> np.ndarray:
        return np.eye(len(OBJECT_NAMES))[OBJECT_NAMES.index(self.obj.name)]


class Policy(Protocol):
    """Observation -> motor commands. ``reset`` starts an episode and returns the hand's
    initial pose: (palm pose (7,), hand joint angles (rad)), where the episode starts."""

    def reset(self, task: TaskInfo) -> tuple[np.ndarray, np.ndarray]: ...

    def act(self, obs: Observation) -> Action: ...


@dataclass(frozen=True)
class Candidate:
    """One approach pose and closing synergy."""

    index: int
    synergy: str
    yaw_deg: float  # about the vertical, from the object's long axis
    tilt_deg: float  # about the finger-width axis (+: fingertips down)
    preshape: float  # fraction of the synergy closed during the approach
    offset_mm: tuple[float, float, float]  # grasp centre from the object centre (world)

    @property
    def label(self) -> str:
        return f"{self.synergy} yaw {self.yaw_deg:+.0f} tilt {self.tilt_deg:+.0f} pre {self.preshape:.2f}"


def candidates(bench: Benchmark, obj: ObjectInstance) -> list[Candidate]:
    """The instance's grasp candidates: every synergy at every listed yaw in turn, with
    tilt, pre-shape, offset and yaw jitter drawn from the search's seed."""
    s = bench.search
    rng = np.random.default_rng([s.seed, OBJECT_NAMES.index(obj.name), int(round(obj.scale * 1000))])
    names = sorted(bench.synergies)
    out = []
    for k in range(s.candidates):
        yaw = s.yaw_deg[(k // len(names)) % len(s.yaw_deg)] + rng.uniform(-1, 1) * s.yaw_jitter_deg
        tilt = rng.uniform(*s.tilt_deg)
        pre = rng.uniform(*s.preshape)
        off = tuple(float(rng.uniform(-1, 1) * v * obj.scale) for v in s.offset_mm)
        out.append(Candidate(k, names[k % len(names)], float(yaw), float(tilt), float(pre), off))
    return out


def synergy_targets(scene: Scene, syn: Synergy, amount: float = 1.0) -> np.ndarray:
    """Joint targets (rad, scene order) with the synergy closed by ``amount``: its angles,
    each clipped to the joint's range."""
    q = np.zeros(len(scene.joint_names))
    for i, name in enumerate(scene.joint_names):
        finger, fam = name.split("_", 1)
        if finger not in syn.fingers or finger not in FINGERS:
            continue
        lo, hi = scene.joint_range[i]
        q[i] = float(np.clip(amount * math.radians(getattr(syn, f"{fam}_deg", 0.0)), lo, hi))
    return q


@dataclass(frozen=True)
class Placement:
    """Where a candidate puts the hand on this design (world, m)."""

    R: np.ndarray  # palm orientation
    grasp_pos: np.ndarray  # palm position at the grasp
    start_pos: np.ndarray  # palm position at the start of the approach
    q_pre: np.ndarray
    q_close: np.ndarray
    raised_mm: float  # how far the palm was lifted to clear the table


def rot_z(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def object_rest_pose(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(position, rotation matrix) of the object as the scene starts."""
    mujoco = load_mujoco()
    q = scene.model.qpos0[scene.object_qadr:scene.object_qadr + 7]
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q[3:])
    return q[:3].copy(), R.reshape(3, 3)


def hand_at(scene: Scene, data, palm_pos, R, q) -> None:
    mujoco = load_mujoco()
    data.qpos[scene.palm_qadr:scene.palm_qadr + 3] = palm_pos
    data.qpos[scene.palm_qadr + 3:scene.palm_qadr + 7] = quat_of(R)
    data.qpos[scene.joint_qadr] = q
    mujoco.mj_kinematics(scene.model, data)


def lowest_point(scene: Scene, data) -> float:
    """The lowest z of the hand's collision geoms (m), as posed in ``data``."""
    m = scene.model
    low = math.inf
    for g in scene.hand_geoms:
        R = data.geom_xmat[g].reshape(3, 3)
        mid = m.geom_dataid[g]
        if m.geom_type[g] == 7 and mid >= 0:  # mjGEOM_MESH
            a, n = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
            z = (m.mesh_vert[a:a + n] @ R.T)[:, 2] + data.geom_xpos[g][2]
            low = min(low, float(z.min()))
        else:
            c, h = m.geom_aabb[g][:3], m.geom_aabb[g][3:]
            low = min(low, float(data.geom_xpos[g][2] + R[2] @ c - np.abs(R[2]) @ h))
    return low


def closure_path(scene: Scene, syn: Synergy, steps: int = 20) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(amount, thumb tip, mean tip of the closing fingers) along the synergy, palm frame."""
    mujoco = load_mujoco()
    data = mujoco.MjData(scene.model)
    active = [i for i, f in enumerate(FINGERS) if f in syn.fingers and f != "th"]
    out = []
    for k in range(steps + 1):
        a = k / steps
        hand_at(scene, data, np.zeros(3), np.eye(3), synergy_targets(scene, syn, a))
        tips = data.site_xpos[scene.tip_sites]
        out.append((a, tips[0].copy(), tips[active].mean(axis=0)))
    return out


def contact_closure(path, R: np.ndarray, points: np.ndarray) -> tuple[float, np.ndarray]:
    """The first closure at which the thumb and the fingers are no farther apart than the
    object is wide along the line between them (palm oriented by R): (amount, midpoint
    of the digits, palm frame). The fully closed synergy if they never get that close."""
    for a, th, fi in path:
        d = fi - th
        width = float(np.ptp(points @ (R @ d / np.linalg.norm(d))))
        if np.linalg.norm(d) <= width:
            return a, 0.5 * (th + fi)
    a, th, fi = path[-1]
    return a, 0.5 * (th + fi)


def grasp_frame(path, nominal: float = 0.6) -> np.ndarray:
    """The palm's base orientation for a synergy: the digits' opposition axis (thumb to
    fingers, at a nominal closure) horizontal along world y, and the direction from the
    palm to the digits' midpoint, made square to it, pointing down."""
    a, th, fi = min(path, key=lambda p: abs(p[0] - nominal))
    u = (fi - th) / np.linalg.norm(fi - th)
    c = 0.5 * (th + fi)
    down = c - (c @ u) * u
    down /= np.linalg.norm(down)
    palm = np.column_stack([u, down, np.cross(u, down)])
    world = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])
    return world @ palm.T


def place(scene: Scene, bench: Benchmark, cand: Candidate, obj: ObjectInstance) -> Placement:
    """Where the candidate puts the hand: the digits' opposition axis across the object
    (yaw 0) or along it (90), rolled about that axis by the tilt; the digits' midpoint at
    the closure where they meet the object placed on the object's centre (plus the
    candidate's offset); the pre-shape a fraction of that closure; the palm raised until
    the pre-shaped hand clears the table."""
    mujoco = load_mujoco()
    syn = bench.synergies[cand.synergy]
    o_pos, o_R = object_rest_pose(scene)
    long_axis = o_R[:, 0]
    yaw = math.degrees(math.atan2(long_axis[1], long_axis[0])) + cand.yaw_deg
    path = closure_path(scene, syn)
    R = rot_z(yaw) @ rot_y(cand.tilt_deg) @ grasp_frame(path)
    points = mm_to_m(object_points(obj)) @ o_R.T
    a_touch, centre = contact_closure(path, R, points)
    q_close = synergy_targets(scene, syn)
    q_pre = synergy_targets(scene, syn, cand.preshape * a_touch)
    pos = o_pos + mm_to_m(np.asarray(cand.offset_mm)) - R @ centre
    data = mujoco.MjData(scene.model)
    hand_at(scene, data, pos, R, q_pre)
    raised = max(0.0, mm_to_m(bench.task.table_clearance_mm) - lowest_point(scene, data))
    pos = pos + np.array([0.0, 0.0, raised])
    start = pos + np.array([0.0, 0.0, mm_to_m(bench.task.approach_mm)])  # straight down onto the object
    return Placement(R, pos, start, q_pre, q_close, raised * 1000.0)


def object_points(obj: ObjectInstance, n: int = 2000) -> np.ndarray:
    """Up to ``n`` of the solid's vertices (object frame, mm): enough for its widths."""
    from dashcad.geometry.solid import arrays
    v, _ = arrays(obj.solid)
    return v[:: max(1, len(v) // n)]


def smoothstep(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


@dataclass(frozen=True)
class Plan:
    """A whole scripted episode, one row per simulation step: the motor commands and the
    flange position; ``lift_step`` is where the lift (and the external force) begins."""

    ctrl: np.ndarray  # (nstep, nu)
    flange_pos: np.ndarray  # (nstep, 3)
    flange_quat: np.ndarray  # (4,)
    lift_step: int
    palm_pose0: np.ndarray  # (7,)
    q0: np.ndarray  # hand joints at the start


def phase_steps(bench: Benchmark, dt: float) -> dict[str, int]:
    t = bench.task
    return {k: int(round(v / dt)) for k, v in (("settle", t.settle_s), ("approach", t.approach_s),
                                               ("close", t.close_s), ("squeeze", t.squeeze_s),
                                               ("lift", t.lift_s), ("hold", t.hold_s))}


def scripted_plan(scene: Scene, cmap: ControlMap, bench: Benchmark, cand: Candidate, obj: ObjectInstance) -> Plan:
    """Approach, close, squeeze, lift, hold: the candidate's episode as open-loop rows."""
    pl = place(scene, bench, cand, obj)
    n = phase_steps(bench, scene.timestep)
    order = list(n)
    start = {k: sum(n[j] for j in order[:i]) for i, k in enumerate(order)}
    total = sum(n.values())
    step = np.arange(total)
    app = smoothstep((step - start["approach"] + 1) / max(n["approach"], 1))[:, None]
    lift = smoothstep((step - start["lift"] + 1) / max(n["lift"], 1))[:, None]
    pos = pl.start_pos + app * (pl.grasp_pos - pl.start_pos) + lift * np.array([0.0, 0.0, mm_to_m(bench.task.lift_mm)])
    close = smoothstep((step - start["close"] + 1) / max(n["close"], 1))[:, None]
    q = pl.q_pre + close * (pl.q_close - pl.q_pre)
    cols = scene.joint_index(cmap.joints)
    rows = scene.actuator_index(cmap.actuators)
    ctrl = np.zeros((total, scene.model.nu))
    ctrl[:, rows] = np.array([cmap(qi[cols]) for qi in q])
    ctrl = np.clip(ctrl, *scene.model.actuator_ctrlrange.T)  # the compiled limits are the motors'
    quat = quat_of(pl.R)
    return Plan(ctrl, pos, quat, start["lift"], np.concatenate([pl.start_pos, quat]), pl.q_pre)


class ScriptedGrasp:
    """The scripted pick-and-hold controller as a :class:`Policy` (open loop: it plays
    its plan; the runner may also play the plan directly, which gives the same episode)."""

    def __init__(self, cmap: ControlMap, cand: Candidate):
        self.cmap, self.cand = cmap, cand
        self._plan: Plan | None = None

    def reset(self, task: TaskInfo) -> tuple[np.ndarray, np.ndarray]:
        self._plan = scripted_plan(task.scene, self.cmap, task.bench, self.cand, task.obj)
        self._dt = task.scene.timestep
        return self._plan.palm_pose0, self._plan.q0

    def plan(self) -> Plan:
        assert self._plan is not None, "reset() first"
        return self._plan

    def act(self, obs: Observation) -> Action:
        p = self.plan()
        k = min(int(round(obs.time_s / self._dt)), len(p.ctrl) - 1)
        return Action(p.ctrl[k], p.flange_pos[k], p.flange_quat)
