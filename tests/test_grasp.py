"""Grasps closed by motor commands alone and held against gravity (issue 10). The hand is
turned palm down; a 50 g sphere (water, 22.9 mm radius) or cube (40 mm) rests on the
palm face in line with the thumb, 60 mm from the palm's bottom edge, held there while
every flexion and curl motor ramps to its full command (0.6 s); then it is let go, and for
2 s gravity pulls it away from the palm: it must keep touching the hand, within 15 mm of
where the hand closed on it (less than either object's half size: it settled into the
grasp rather than sliding out of it), with no MuJoCo warnings.

Measured (mm moved in 2 s): v2 13.2 / 7.8, v3 12.1 / 9.3, v6 and v7 13.2 / 9.2 (sphere /
cube; the soft fingers and servos give under the load, then hold: the sphere comes to
rest after about 2.5 s). v1 and v4 drop the sphere and hold the cube (8.8, 11.0 mm); v5
drops both. With the fingers folding onto the palm (87 deg MCP), the grasp depends on
where the object lies: v7's sphere at 50 or 55 mm from the bottom edge is squeezed out."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import design, sim_build

FINGERS = ("th", "if", "mf", "rf")
MASS_KG = 0.05
FROM_BOTTOM_M = 0.060


def _object(shape: str) -> tuple[float, dict]:
    if shape == "sphere":
        r = (3 * MASS_KG / (4 * np.pi * 1000)) ** (1 / 3)
        return r, dict(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r, 0, 0])
    return 0.02, dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02] * 3)


def _scene(folder, name: str, shape: str):
    spec = mujoco.MjSpec.from_file(str(folder / f"sim/dash_{name}.xml"))
    palm = spec.body("palm")
    palm.pos, palm.quat = [0, 0, 0.30], [0, 1, 0, 0]  # palm face looking down
    m0 = spec.compile()
    d0 = mujoco.MjData(m0)
    mujoco.mj_forward(m0, d0)
    b = m0.body("palm").id
    R, p0 = d0.xmat[b].reshape(3, 3), d0.xpos[b]
    thumb = R.T @ (d0.xpos[m0.body("th_knuckle").id] - p0)
    r, geom = _object(shape)
    face = design(name).params.palm.thickness_mm / 1000  # the palmar face, palm frame z
    local = np.array([thumb[0], FROM_BOTTOM_M, face + r + 0.0005])
    body = spec.worldbody.add_body(name="object", pos=(p0 + R @ local).tolist())
    body.add_freejoint()
    body.add_geom(mass=MASS_KG, friction=[0.9, 0.005, 0.0001], condim=4, **geom)
    return spec.compile()


def _grasp(folder, name: str, shape: str, seconds: float = 2.0):
    m = _scene(folder, name, shape)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    rest, full = d.ctrl.copy(), d.ctrl.copy()
    for f in FINGERS:
        for k in (1, 2):
            a = m.actuator(f"{f}_m{k}").id
            full[a] = m.actuator_ctrlrange[a][1]
    oid = m.body("object").id
    jq, jv = m.jnt_qposadr[m.body_jntadr[oid]], m.jnt_dofadr[m.body_jntadr[oid]]
    q_obj = d.qpos[jq:jq + 7].copy()
    for i in range(int(1.2 / m.opt.timestep)):  # close while the object is held in place
        d.ctrl[:] = rest + (full - rest) * min(1.0, i * m.opt.timestep / 0.6)
        mujoco.mj_step(m, d)
        d.qpos[jq:jq + 7], d.qvel[jv:jv + 6] = q_obj, 0
    start = d.xpos[oid].copy()
    for _ in range(int(seconds / m.opt.timestep)):
        d.ctrl[:] = full
        mujoco.mj_step(m, d)
    moved = float(np.linalg.norm(d.xpos[oid] - start))
    touching = any(oid in (m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]) for c in d.contact[:d.ncon])
    warnings = [mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number]
    return moved, touching, warnings


@pytest.mark.parametrize("shape", ["sphere", "cube"])
@pytest.mark.parametrize("name", ["v2", "v3", "v6", "v7"])
def test_50g_object_is_held_2s_against_gravity(name, shape, sim_root):
    moved, touching, warnings = _grasp(sim_build(name, sim_root), name, shape)
    assert moved < 0.015 and touching and warnings == [], (moved, touching, warnings)
