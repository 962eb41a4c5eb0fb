"""The benchmark scene, composed around the design's own MJCF (never edited in place):
a table, one object, and the hand on a 6-DoF arm attachment.

The arm is a mocap body welded to the hand's root (the palm, which carries the arm mount):
the controller moves the mocap body like an xArm's tool flange under Cartesian position
control, and the weld drags the free-floating hand after it with a stiff, damped spring,
so the hand keeps real velocities (friction on the object sees the lift). Gravity on the
palm is compensated, as the arm carries it.

Collision only where it matters: hand against object and table, object against table;
the hand's own links do not collide with each other (the fingers are open or closing on
the object, and the hand MJCF's self-contacts cost more than the rest of the scene).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad.errors import ExportError
from dashcad.families.hand.evaluate.config import Benchmark
from dashcad.families.hand.evaluate.objects import ObjectInstance, object_instance
from dashcad.mujoco_env import load_mujoco
from dashcad.units import g_mm2_to_kg_m2, g_to_kg, mm_to_m

TIP_SITES = ("th_tip", "if_tip", "mf_tip", "rf_tip")
ROOT_BODY = "palm"
OBJECT_BODY = "object"
FLANGE_BODY = "arm_flange"
# contype / conaffinity bits: the object collides with everything, the table with the
# hand, the hand with nothing of its own
OBJECT_BITS, TABLE_BITS, HAND_BITS = (1, 1), (1, 2), (2, 1)
WELD_SOLREF = (0.01, 1.0)  # ASSUMPTION: an arm holding its pose within ~1 mm under the hand's loads
OBJECT_CONDIM = 4  # sliding and torsional friction (a pinched object resists spinning)




@dataclass(frozen=True)
class SceneOptions:
    """``actuator_scale`` multiplies every motor's gains and torque limit (0 disables the
    motors: the hand cannot close)."""

    actuator_scale: float = 1.0


@dataclass(frozen=True)
class SceneRecipe:
    """Everything that makes a scene (small and picklable: every worker process rebuilds
    the same scene from it)."""

    mjcf: str  # the design's MJCF (a build's sim folder)
    object: str
    scale: float
    bench: Benchmark
    options: SceneOptions = SceneOptions()


class Scene:
    """A compiled scene and the addresses the controller and the scoring read."""

    def __init__(self, recipe: SceneRecipe):
        mujoco = load_mujoco()
        self.recipe = recipe
        self.obj = object_instance(recipe.object, recipe.scale, recipe.bench.objects)
        self.model = compile_scene(recipe, self.obj)
        m = self.model
        jid = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ("palm_root", "object_root")}
        self.palm_qadr = int(m.jnt_qposadr[jid["palm_root"]])
        self.object_qadr = int(m.jnt_qposadr[jid["object_root"]])
        self.palm_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
        self.object_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, OBJECT_BODY)
        self.table_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table")
        self.tip_sites = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) for s in TIP_SITES])
        hinge = [i for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE]
        self.joint_names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in hinge)
        self.joint_qadr = np.array([m.jnt_qposadr[i] for i in hinge])
        self.joint_range = np.array([m.jnt_range[i] for i in hinge])
        self.actuator_names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu))
        self.hand_geoms = np.array([g for g in range(m.ngeom) if m.geom_contype[g] == HAND_BITS[0]])
        self.timestep = float(m.opt.timestep)

    def joint_index(self, names: tuple[str, ...]) -> np.ndarray:
        """Positions of ``names`` in this scene's hand joints."""
        pos = {n: i for i, n in enumerate(self.joint_names)}
        return np.array([pos[n] for n in names])

    def actuator_index(self, names: tuple[str, ...]) -> np.ndarray:
        pos = {n: i for i, n in enumerate(self.actuator_names)}
        return np.array([pos[n] for n in names])


def compile_scene(recipe: SceneRecipe, obj: ObjectInstance):
    """The MjModel of the scene; a clear error if the design's MJCF cannot be used."""
    mujoco = load_mujoco()
    path = Path(recipe.mjcf)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as e:  # noqa: BLE001 - MuJoCo raises plain ValueError
        raise ExportError(f"cannot read the design's MJCF {path}: {e}") from e
    if spec.body(ROOT_BODY) is None or any(spec.site(s) is None for s in TIP_SITES):
        raise ExportError(f"{path.name} has no '{ROOT_BODY}' body or lacks the tip sites {', '.join(TIP_SITES)}: "
                          "it is not a hand model dashcad evaluate can drive")
    for key in list(spec.keys):  # the hand's keyframes do not fit the scene's state
        spec.delete(key)
    if recipe.bench.task.timestep_s > 0:
        spec.option.timestep = recipe.bench.task.timestep_s
    _free_hand(mujoco, spec)
    _add_table(mujoco, spec, recipe.bench)
    _add_object(mujoco, spec, obj, recipe.bench)
    _scale_actuators(spec, recipe.options.actuator_scale)
    try:
        return spec.compile()
    except Exception as e:  # noqa: BLE001
        raise ExportError(f"the benchmark scene around {path.name} does not compile: {e}") from e


def _free_hand(mujoco, spec) -> None:
    """Free the hand's root, weld it to a mocap flange, compensate its weight, and set
    its collision geoms to touch the object and the table only."""
    palm = spec.body(ROOT_BODY)
    j = palm.add_freejoint()
    j.name = "palm_root"
    palm.gravcomp = 1.0
    flange = spec.worldbody.add_body(name=FLANGE_BODY, mocap=True, pos=list(palm.pos), quat=list(palm.quat))
    weld = spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1=flange.name, name2=ROOT_BODY,
                             objtype=mujoco.mjtObj.mjOBJ_BODY)
    weld.data[0:11] = [0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1]  # anchor, relpos, relquat, torquescale: flange = hand root
    weld.solref = list(WELD_SOLREF)
    for g in spec.geoms:
        if g.contype or g.conaffinity:
            g.contype, g.conaffinity = HAND_BITS


def _add_table(mujoco, spec, bench: Benchmark) -> None:
    sx, sy, sz = (mm_to_m(v) / 2 for v in bench.table.size_mm)
    g = spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[sx, sy, sz], pos=[0, 0, -sz],
                                rgba=[0.55, 0.45, 0.35, 1])
    g.contype, g.conaffinity = TABLE_BITS
    g.friction = [bench.table.friction, 0.005, 0.0001]


def _add_object(mujoco, spec, obj: ObjectInstance, bench: Benchmark) -> None:
    kinds = {"sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
             "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER, "box": mujoco.mjtGeom.mjGEOM_BOX}
    body = spec.worldbody.add_body(name=OBJECT_BODY, pos=[0, 0, mm_to_m(obj.rest_height_mm) + 5e-4],
                                   quat=list(quat_of(obj.R_rest)))
    j = body.add_freejoint()
    j.name = "object_root"
    ine = obj.inertial
    I = g_mm2_to_kg_m2(ine.inertia_g_mm2)
    body.explicitinertial = True
    body.mass = g_to_kg(ine.mass_g)
    body.ipos = list(mm_to_m(np.asarray(ine.com_mm)))
    body.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    for k, p in enumerate(obj.primitives):
        size = list(mm_to_m(np.asarray(p.size_mm))) + [0] * (3 - len(p.size_mm))
        g = body.add_geom(name=f"object_{k}", type=kinds[p.kind], size=size,
                          pos=list(mm_to_m(np.asarray(p.pos_mm))), quat=list(quat_z_to(p.axis)),
                          rgba=[0.85, 0.35, 0.2, 1], density=0)
        g.contype, g.conaffinity = OBJECT_BITS
        g.condim = OBJECT_CONDIM
        g.friction = list(bench.objects.friction)


def _scale_actuators(spec, s: float) -> None:
    if s == 1.0:
        return
    for a in spec.actuators:
        a.gainprm[0] = a.gainprm[0] * s
        a.biasprm[:3] = [v * s for v in a.biasprm[:3]]
        if s > 0:  # zero gains already disable a motor; a zero torque range is invalid
            a.forcerange = [v * s for v in a.forcerange]


def quat_of(R: np.ndarray) -> np.ndarray:
    mujoco = load_mujoco()
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, dtype=float).ravel())
    return q


def quat_z_to(axis) -> np.ndarray:
    """The rotation taking +z onto ``axis`` (capsules and cylinders lie along their z)."""
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    z = np.array([0.0, 0.0, 1.0])
    c = float(u @ z)
    if c > 1 - 1e-12:
        return np.array([1.0, 0, 0, 0])
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0, 0])
    v = np.cross(z, u)
    q = np.concatenate([[1 + c], v])
    return q / np.linalg.norm(q)
