"""The kinematic model every exporter reads (units: mm, deg, g, g*mm^2, N*mm; the
exporters convert to SI once, at the boundary).

A model is a tree of links. Each link frame sits on the axis of the joint that moves it;
``T_parent_link`` is its pose in the parent at the zero pose. Meshes are kept by name
(shared: four identical fingers use the same five link meshes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dashcad.units import mm_to_m


@dataclass(frozen=True)
class MeshRef:
    """A mesh placed in a link: ``T_link_mesh`` maps mesh coordinates into the link."""

    mesh: str
    T_link_mesh: np.ndarray
    material: str  # display material key (rgba looked up by the exporter)
    part: str = ""  # the printed part this mesh comes from ("" for bought parts)


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str  # "hinge" or "slide"
    axis: tuple[float, float, float]  # in the child link frame
    range: tuple[float, float]  # deg (hinge) or mm (slide)
    cls: str  # default class (joint family)
    stiffness: float = 0.0  # N*mm/rad (hinge) or N/mm (slide)
    springref: float = 0.0  # deg or mm
    damping: float = 0.0  # N*m*s/rad or N*s/m (already SI: documented defaults)
    armature: float = 0.0  # kg*m^2 or kg
    derivation: str = ""  # how range and stiffness follow from the geometry
    frictionloss: float = 0.0  # N*m or N (SI: dry friction, e.g. a gear train's)


@dataclass(frozen=True)
class Inertial:
    mass_g: float
    com_mm: tuple[float, float, float]  # link frame
    inertia_g_mm2: np.ndarray  # 3x3 about the COM, link axes


@dataclass(frozen=True)
class Link:
    name: str
    parent: str | None
    T_parent_link: np.ndarray
    joint: Joint | None
    inertial: Inertial
    visuals: tuple[MeshRef, ...]
    collision_mesh: str | None  # key of the envelope to decompose (mesh frame = visuals[0]'s)
    collision_T: np.ndarray = field(default_factory=lambda: np.eye(4))
    extra_hulls: tuple[str, ...] = ()  # meshes used as single convex hulls (rigid blocks)
    extra_hull_T: tuple[np.ndarray, ...] = ()
    # a link only the MJCF carries (a motor's rotor behind its cables): URDF consumers
    # command the joints, not the motors, so the URDF leaves it out
    sim_only: bool = False


@dataclass(frozen=True)
class Site:
    name: str
    link: str
    pos_mm: tuple[float, float, float]


@dataclass(frozen=True)
class Tendon:
    """A fixed tendon: motor angle (rad) = sum(coef * joint angle (rad)) + offset."""

    name: str
    coefs: dict[str, float]  # joint -> rad/rad
    offset_rad: float
    group: str = ""  # what it belongs to (the finger)
    index: int = 0  # its number within the group (0 lateral pair, 1 MCP flexion, 2 curl)


@dataclass(frozen=True)
class Cable:
    """A cable that only pulls, as a fixed tendon whose length is the cable's slack (mm):
    ``slack = sum(arms_mm[j] * q_j)`` (q in rad). A motor's rotor enters with minus its
    pulley radius (plus or minus by the cable's winding), a joint the cable crosses with
    its moment arm there (positive: turning the joint positive shortens the cable's path).
    The tendon's range keeps ``slack >= 0``: taut, the cable pulls; slack, it does nothing.
    The rotor's zero is where the cable is just taut at the joints' zero pose."""

    name: str
    arms_mm: dict[str, float]  # joint -> mm/rad
    motor: str  # the actuator that winds it
    group: str = ""  # what it belongs to (the finger)
    index: int = 0  # the motor's number within the group
    frictionloss_n: float = 0.0  # dry friction in its channels
    timeconst_s: float = 0.002  # the taut cable's stiffness: MuJoCo limit time constant


@dataclass(frozen=True)
class Keyframe:
    """A named state: joint values (deg / mm, missing ones 0) and the actuator controls
    (SI) that hold it."""

    name: str
    qpos: dict[str, float]
    ctrl: tuple[float, ...]


@dataclass(frozen=True)
class Actuator:
    name: str
    target: str  # tendon or joint name
    on: str  # "tendon" or "joint"
    ctrlrange: tuple[float, float]  # SI (rad or m)
    kp: float  # SI
    kv: float
    forcerange: tuple[float, float]  # SI (N*m or N)
    bias_offset: float = 0.0  # the tendon's offset, so ctrl is the motor angle itself
    max_speed: float | None = None  # SI (rad/s or m/s) at the actuator; None: not known


@dataclass(frozen=True)
class Connect:
    """A loop closure: two points (each in its link frame) held together."""

    name: str
    link1: str
    pos1_mm: tuple[float, float, float]
    link2: str
    pos2_mm: tuple[float, float, float]


@dataclass(frozen=True)
class Transmission:
    """How the motors drive the tendons: the numbers sim/actuation.yaml records."""

    source: str  # where the coefficients come from (a calibration, or the geometry)
    motor: str  # motor model
    pulley_radius_mm: float
    spans_rad: dict[int, float]  # motor travel for normalised 0..1, per tendon index


@dataclass(frozen=True)
class MotorCommand:
    """One motor's command from joint targets, as a controller computes it (independent of
    how the simulator transmits force): ``motor_rad = offset_rad + sum(coefs[j] * q_j)``
    with joint angles in rad; its servo goal is ``zero_tick + direction * motor_rad *
    ticks_per_rev / (2 pi)``; ``motor_rad / span_rad`` is the calibration's [0, 1] unit."""

    actuator: str
    coefs: dict[str, float]  # joint -> rad/rad
    offset_rad: float
    span_rad: float
    zero_tick: float = 0.0
    direction: int = 1
    group: str = ""
    index: int = 0


@dataclass(frozen=True)
class JointTarget:
    """How a teleoperation input (a glove angle, rad) becomes a joint target:
    ``q = scale * glove + offset_rad``, clamped to ``range_rad`` (which also normalises
    the joint to the calibration's [0, 1])."""

    joint: str
    scale: float
    offset_rad: float
    range_rad: tuple[float, float]


@dataclass(frozen=True)
class CommandMap:
    """Joint targets -> motor commands (the calibration a controller uses), its own piece
    of the model: the MJCF carries it as ``<custom>`` data and sim/actuation.yaml as its
    ``command_map`` section."""

    source: str
    motors: tuple[MotorCommand, ...]
    joints: tuple[JointTarget, ...] = ()
    ticks_per_rev: int = 0  # 0: the servos take no goal ticks
    tick_limits: tuple[int, int] = (0, 0)

    def motor_rad(self, q_rad: dict[str, float]) -> dict[str, float]:
        """Motor angle (rad) of every motor for joint angles (rad; missing joints are 0)."""
        return {m.actuator: m.offset_rad + sum(c * q_rad.get(j, 0.0) for j, c in m.coefs.items())
                for m in self.motors}

    def joint_targets(self, glove_rad: dict[str, float]) -> dict[str, float]:
        """Joint targets (rad, clamped to the joints' ranges) for teleoperation inputs."""
        out = {}
        for t in self.joints:
            if t.joint in glove_rad:
                q = t.scale * glove_rad[t.joint] + t.offset_rad
                out[t.joint] = min(max(q, t.range_rad[0]), t.range_rad[1])
        return out

    def goal_ticks(self, motor_rad: dict[str, float]) -> dict[str, int]:
        """Servo goal positions, rounded and clamped to the tick limits."""
        lo, hi = self.tick_limits
        out = {}
        for m in self.motors:
            t = m.zero_tick + m.direction * motor_rad[m.actuator] * self.ticks_per_rev / (2 * math.pi)
            out[m.actuator] = int(min(max(round(t), lo), hi))
        return out


@dataclass
class Model:
    name: str
    links: list[Link]  # parents before children
    meshes: dict[str, tuple[np.ndarray, np.ndarray]]  # name -> (vertices mm, faces)
    materials: dict[str, tuple[float, float, float, float]]
    sites: list[Site] = field(default_factory=list)
    tendons: list[Tendon] = field(default_factory=list)
    actuators: list[Actuator] = field(default_factory=list)
    excludes: list[tuple[str, str]] = field(default_factory=list)
    connects: list[Connect] = field(default_factory=list)
    home_qpos: dict[str, float] = field(default_factory=dict)  # joint -> deg or mm
    T_world_root: np.ndarray = field(default_factory=lambda: np.eye(4))
    timestep_s: float = 0.001
    solver: str = "Newton"
    transmission: Transmission | None = None
    command_map: CommandMap | None = None  # joint targets -> motor commands (a controller's calibration)
    # identical repeated sub-chains, by name prefix (the hand's fingers: "th", "if", ...),
    # and the symbol that stands for any of them in summaries ("<f>_pip")
    groups: tuple[str, ...] = ()
    group_symbol: str = "g"
    # loop closures: as stiff as the timestep allows (solref time constant >= 2 dt) and
    # almost hard (solimp near 1), else MuJoCo's mass-scaled softness lets light links sag
    eq_solref: tuple[float, float] = (0.002, 1.0)
    eq_solimp: tuple[float, float, float] = (0.999, 0.9999, 0.0001)
    cables: list[Cable] = field(default_factory=list)  # one-sided tendons (motors on rotor joints)
    # joint targets -> motor commands that hold them in this simulation (the model's own
    # calibration: its transmission's quasi-static inverse); None: the command map's
    sim_command_map: CommandMap | None = None
    # joint limits' stiffness (MJCF solreflimit: time constant s, damping ratio); None: MuJoCo's default
    limit_solref: tuple[float, float] | None = None
    keyframes: list[Keyframe] = field(default_factory=list)  # named states besides "home"
    # pairs whose links meet only through a flexure (pieces of one compliant joint that
    # stand between them): excluded unless both links' flexure pieces are geoms of their
    # own (:mod:`dashcad.export.contactbits` then keeps the flexure out of its links' contacts)
    flexure_excludes: list[tuple[str, str]] = field(default_factory=list)
    # link -> the flexure group that joins it (:mod:`dashcad.export.contactbits`)
    flexure_groups: dict[str, str] = field(default_factory=dict)

    def link(self, name: str) -> Link:
        return next(lk for lk in self.links if lk.name == name)

    def tendon(self, name: str) -> Tendon:
        return next(t for t in self.tendons if t.name == name)

    @property
    def joints(self) -> list[Joint]:
        return [lk.joint for lk in self.links if lk.joint is not None]

    def home_ctrl(self) -> list[float]:
        """Actuator commands that hold the home pose (tendon offsets + coefs at home)."""
        out = []
        for a in self.actuators:
            if a.on == "tendon":
                t = self.tendon(a.target)
                q = {j: math.radians(self.home_qpos.get(j, 0.0)) for j in t.coefs}
                out.append(sum(c * q[j] for j, c in t.coefs.items()) + t.offset_rad)
            else:
                j = next(j for j in self.joints if j.name == a.target)
                v = self.home_qpos.get(j.name, 0.0)
                out.append((mm_to_m(v) if j.kind == "slide" else math.radians(v)) + a.bias_offset)
        return [float(np.clip(u, *a.ctrlrange)) for u, a in zip(out, self.actuators, strict=True)]
