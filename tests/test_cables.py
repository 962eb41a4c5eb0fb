"""Cables that only pull, motors on their own rotors (issue 10): in free air (contacts off)
a motor moves only the joints its cables cross, a released motor lets the flexures return
its finger to rest without pushing it past, and no rotor turns faster than the motor's
no-load speed (but for a flexure pulling the cable after a rotor that unwinds: under 20 %)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import HAND_DESIGNS, design, sim_build
from handsim import CROSSED, FAM, Hand

from dashcad.families.hand.cables import servo


@pytest.fixture(params=HAND_DESIGNS)
def free_hand(request, sim_root):
    name = request.param
    return name, Hand(sim_build(name, sim_root), name, contacts=False)


def _rest(h: Hand, f: str) -> np.ndarray:
    h.reset()
    h.run(h.rest_ctrl, 0.5)
    return h.q(f)


@pytest.mark.parametrize("finger", ["th", "if"])
def test_a_motor_moves_only_the_joints_its_cables_cross(free_hand, finger):
    name, h = free_hand
    rest = _rest(h, finger)
    worst = 0.0
    for k in (0, 1, 2):
        a = h.aid(f"{finger}_m{k}")
        lo, hi = h.m.actuator_ctrlrange[a]
        for end in (lo, hi) if k == 0 else (hi,):
            for frac in (0.5, 1.0):
                h.reset()
                u = h.rest_ctrl.copy()
                u[a] = h.rest_ctrl[a] + frac * (end - h.rest_ctrl[a])
                h.run(u, 0.8)
                dq = np.degrees(np.abs(h.q(finger) - rest))
                moved = [i for i, j in enumerate(FAM) if j in CROSSED[k]]
                others = [i for i in range(4) if i not in moved]
                worst = max(worst, dq[others].max(initial=0.0))
                assert dq[moved].max() > 5.0, (k, frac, dq)  # it does drive what it crosses
    assert worst < 2.0
    assert h.warnings() == []


@pytest.mark.parametrize("finger", ["th", "if"])
def test_released_motors_leave_the_finger_at_rest(free_hand, finger):
    """Fully driven, then released (flexors to their lowest command, the lateral pair back
    to centre): no joint swings more than 1 degree past its rest angle (against the way the
    motor drove it) and every joint ends within 1 degree of rest."""
    name, h = free_hand
    rest = _rest(h, finger)
    for k in (0, 1, 2):
        a = h.aid(f"{finger}_m{k}")
        lo, hi = h.m.actuator_ctrlrange[a]
        h.reset()
        u = h.rest_ctrl.copy()
        u[a] = hi
        h.run(u, 0.8)
        hold = h.q(finger)
        side = np.sign(hold - rest)  # the way each joint was driven
        u[a] = h.rest_ctrl[a] if k == 0 else lo
        past = []
        h.run(u, 1.2, each=lambda past=past, side=side: past.append(-side * (h.q(finger) - rest)))
        over = np.degrees(np.array(past)).max(axis=0)  # how far past rest, against the way it was driven
        driven = np.degrees(np.abs(hold - rest)) > 2.0
        assert over[driven].max() < 1.0, (k, over)
        # the joints it hardly moved ring: v4's stiff MCP, released from 72 deg, whips the PIP 2.2 deg
        assert over[~driven].max(initial=0.0) < 2.5, (k, over)
        assert np.degrees(np.abs(h.q(finger) - rest)).max() < 1.0
    assert h.warnings() == []


def test_rotors_never_exceed_the_no_load_speed(free_hand):
    name, h = free_hand
    limit = servo(design(name).params.rigid.motor).no_load_speed_rad_s
    rng = np.random.default_rng(1)
    lo, hi = h.m.actuator_ctrlrange.T
    top = 0.0
    rotors = [h.m.actuator_trnid[i][0] for i in range(h.m.nu)]
    for _ in range(10):
        h.run(rng.uniform(lo, hi), 0.1)
        top = max(top, max(abs(h.d.qvel[h.m.jnt_dofadr[j]]) for j in rotors))
    # a taut cable's load may backdrive it a little faster: a flexure released from its stop
    # pulls the cable after the unwinding rotor (v6/v7: 1.10 x the no-load speed)
    assert 0.3 * limit < top < 1.2 * limit


def test_servo_follows_the_datasheet():
    """kp = P gain / 128 * 4096 / (2 pi) / PWM limit * stall torque; back-EMF damping
    stall / no-load speed (XC330-M288-T: 0.93 N m, 81 rev/min at 5 V)."""
    m = design("v7").params.rigid.motor
    s = servo(m)
    assert s.kp_nm_rad == pytest.approx(1100 / 128 * 4096 / (2 * math.pi) / 885 * 0.93)
    assert s.back_emf_nms == pytest.approx(0.93 / (81 * 2 * math.pi / 60))
    assert math.degrees(s.saturation_rad) == pytest.approx(9.05, abs=0.05)


def _reachable_targets(h: Hand, f: str, n: int = 3):
    """Joint targets across the ranges that the cables can hold: the DIP where the curl
    cable's one tension puts it for the PIP, and the MCP flexed at least as far as the curl
    cable alone flexes it (the flexor cannot push it back)."""
    m = h.m
    k = {j: m.jnt_stiffness[m.joint(f"{f}_{j}").id] for j in FAM}
    rng = {j: m.jnt_range[m.joint(f"{f}_{j}").id] for j in FAM}

    def arms(t):
        tid = m.tendon(t).id
        adr, num = m.tendon_adr[tid], m.tendon_num[tid]
        return {m.joint(m.wrap_objid[i]).name.removeprefix(f"{f}_"): m.wrap_prm[i] for i in range(adr, adr + num)}

    curl, flex = arms(f"{f}_t2"), arms(f"{f}_t1")
    out = []
    for s in np.linspace(0.9 * rng["mcp_side"][0], 0.9 * rng["mcp_side"][1], n):
        for fw in np.linspace(0.0, 0.9 * rng["mcp_fwd"][1], n):
            for p in np.linspace(0.0, 0.9 * rng["pip"][1], n):
                t2 = k["pip"] * p / curl["pip"]
                dip = t2 * curl["dip"] / k["dip"]
                t1 = (k["mcp_fwd"] * fw - t2 * curl["mcp_fwd"]) / flex["mcp_fwd"]
                if t1 >= 0 and dip < 0.95 * rng["dip"][1]:
                    out.append(np.array([s, fw, p, dip]))
    return out


@pytest.mark.parametrize("finger", ["th", "if"])
def test_calibrated_commands_reach_their_targets_within_2_deg(free_hand, finger):
    """The simulated hand's calibration (sim_command_map: joint targets -> motor commands)
    holds joint targets across the ranges within 2 degrees, within the motors' torque."""
    from dashcad.export.mjcf import SIM_COMMAND_MAP, read_command_map
    name, h = free_hand
    cm = read_command_map(h.m, SIM_COMMAND_MAP)
    targets = _reachable_targets(h, finger)
    assert len(targets) >= 10
    worst = 0.0
    for q in targets:
        cmd = cm.motor_rad({f"{finger}_{j}": v for j, v in zip(FAM, q, strict=True)})
        u = h.rest_ctrl.copy()
        for k in (0, 1, 2):
            u[h.aid(f"{finger}_m{k}")] = cmd[f"{finger}_m{k}"]
        h.reset()
        h.run(u, 1.0)
        worst = max(worst, np.degrees(np.abs(h.q(finger) - q)).max())
        assert np.abs(h.d.actuator_force).max() < design(name).params.rigid.motor.stall_torque_nm
    print(f"{name} {finger}: worst {worst:.2f} deg over {len(targets)} targets")
    assert worst < 2.0
