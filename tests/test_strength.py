"""Finger strength by Table 5.3's protocol (issue 10): the quasi-static cable model in
``dashcad metrics``, and the simulated finger giving way where it says.

Measured (N, model vs Table 5.3): v1 28.6 / 37.8, v2 25.1 / 47.6, v3 24.4 / 34.5,
v4 26.9 / 51.8, v5 28.2 / 27.4; rank correlation -0.1. Every version's finger gives way at
the PIP, when the curl cable needs the servo's stall tension; the versions differ only in
the pull's lever about it, where the thesis measured v4 (its 10 mm MCP) strongest. Not
matched (issue 10 asks for 30 %)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import design, sim_build

from dashcad.families.hand.model import hand_statics
from dashcad.families.hand.strength import finger_strength


def _strength(name: str):
    d = design(name)
    s = d.family.session(d)
    return finger_strength(s.model(), hand_statics(d.params, s.layout()), d.params.rigid.motor.stall_torque_nm)


@pytest.mark.parametrize("name", ["v1", "v2", "v3", "v4", "v5"])
def test_strength_is_the_least_joint_and_scales_with_the_stall_torque(name):
    r = _strength(name)
    assert r.force_n == min(r.per_joint_n.values()) and r.gives_way in r.per_joint_n
    assert 5.0 < r.force_n < 200.0 and abs(np.linalg.norm(r.direction_palm) - 1) < 1e-9
    d = design(name)
    s = d.family.session(d)
    half = finger_strength(s.model(), hand_statics(d.params, s.layout()), d.params.rigid.motor.stall_torque_nm / 2)
    assert half.force_n < r.force_n  # a weaker servo gives way sooner


def _pip_after_pull(folder, force_n: float, direction_palm) -> tuple[float, float]:
    m = mujoco.MjModel.from_xml_path(str(folder / "sim/dash_v7.xml"))
    d = mujoco.MjData(m)
    k = m.key("fist").id
    mujoco.mj_resetDataKeyframe(m, d, 0)
    for _ in range(1500):
        d.ctrl[:] = m.key_ctrl[k]
        mujoco.mj_step(m, d)
    pip = m.jnt_qposadr[m.joint("if_pip").id]
    curled = float(np.degrees(d.qpos[pip]))
    b = m.body("if_distal").id
    dw = d.xmat[m.body("palm").id].reshape(3, 3) @ np.asarray(direction_palm)
    for i in range(2000):  # ramp over 1 s, hold 1 s
        F = dw * force_n * min(1.0, i / 1000)
        d.xfrc_applied[b, :3] = F
        d.xfrc_applied[b, 3:] = np.cross(d.site_xpos[m.site("if_tip").id] - d.xipos[b], F)
        d.ctrl[:] = m.key_ctrl[k]
        mujoco.mj_step(m, d)
    return curled, float(np.degrees(d.qpos[pip]))


def test_the_simulated_finger_gives_way_near_the_models_strength(sim_root):
    r = _strength("v7")
    folder = sim_build("v7", sim_root)
    curled, held = _pip_after_pull(folder, 0.8 * r.force_n, r.direction_palm)
    _, pulled = _pip_after_pull(folder, 1.3 * r.force_n, r.direction_palm)
    assert curled - held < 8.0 and curled - pulled > 12.0, (curled, held, pulled)
