"""How well the simulated delta follows its own kinematics: actuator commands from the IK
for a grid of workspace points, the MJCF simulated to rest, the platform's position error
and tilt measured (the check behind ``dashcad delta track``)."""

from __future__ import annotations

import math

import numpy as np

from dashcad.families.delta.calibration.robot import robot_of
from dashcad.families.delta.kinematics import widest_z
from dashcad.mujoco_env import load_mujoco
from dashcad.render import compile_visual


def grid(d, rings: int = 2, per_ring: int = 6) -> list[np.ndarray]:
    """The axis at two heights plus rings at 30 % and 60 % of the widest disc, at two heights."""
    z, r = widest_z(d)
    pts = [np.array([0.0, 0.0, z + 2.0]), np.array([0.0, 0.0, z + 12.0])]
    for zz in (z + 2.0, z + 12.0):
        for frac in np.linspace(0.3, 0.6, rings):
            for t in np.linspace(0, 2 * math.pi, per_ring, endpoint=False):
                pts.append(np.array([frac * r * math.cos(t), frac * r * math.sin(t), zz]))
    return pts


def track(session, settle_s: float = 0.75) -> list[dict]:
    mujoco = load_mujoco()

    m = compile_visual(session.model(), look=False)  # no contacts in a delta: visuals suffice
    robot = robot_of(session.design, learned=False)  # the MJCF is the rigid, calibrated geometry
    d = robot.delta
    data = mujoco.MjData(m)
    base, plat = m.body("base").id, m.body("platform").id
    rows = []
    for target in grid(d):
        mujoco.mj_resetDataKeyframe(m, data, 0)
        data.ctrl[:] = robot.commands(target)[0] / 1000.0
        for _ in range(int(settle_s / m.opt.timestep)):
            mujoco.mj_step(m, data)
        R = data.xmat[base].reshape(3, 3)
        got = R.T @ (data.site("ee").xpos - data.xpos[base]) * 1000.0
        up = data.xmat[plat].reshape(3, 3)[:, 2] @ R[:, 2]
        rows.append({"target_mm": [round(float(x), 3) for x in target], "sim_mm": [round(float(x), 4) for x in got],
                     "error_mm": round(float(np.linalg.norm(got - target)), 4),
                     "tilt_deg": round(math.degrees(math.acos(min(1.0, max(-1.0, float(up))))), 4)})
    return rows
