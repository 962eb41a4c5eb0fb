"""sim/actuation.yaml: the joint -> motor mapping for the calibration and control code:
``motors`` are the numbers the MJCF's tendons and actuators use (the force transmission),
``command_map`` the calibration a controller uses to command the motors (the MJCF's
``<custom>`` data)."""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from dashcad.errors import ExportError
from dashcad.export.simmeshes import Hull
from dashcad.export.spec import SimOutput
from dashcad.model.model import CommandMap, Model


def actuation(model: Model) -> dict:
    tr = model.transmission
    if tr is None:
        raise ExportError(f"{model.name} has no tendon transmission: it has no actuation.yaml to write")
    joints = {}
    for j in model.joints:
        joints[j.name] = {"range_rad": [round(math.radians(j.range[0]), 9), round(math.radians(j.range[1]), 9)]}
    motors = [motor_entry(model, i, a) for i, a in enumerate(model.actuators)]
    out = {
        "model": model.name,
        "motor": tr.motor,
        "source": tr.source,
        "convention": CONVENTION if model.cables else LEGACY_CONVENTION,
        "pulley_radius_mm": tr.pulley_radius_mm,
        "joints": joints,
        "motors": motors,
    }
    if model.command_map is not None:
        out["command_map"] = command_map(model.command_map)
    if model.sim_command_map is not None:
        out["sim_command_map"] = command_map(model.sim_command_map)
    return out


CONVENTION = ("each motor turns a rotor joint (ctrl: its goal angle, rad); each of its cables is a fixed tendon "
              "whose length is the cable's slack (m) = sum(slack_m_per_rad * joint angle), limited to >= 0: it pulls "
              "when taut and never pushes; the rotor's zero is where the cable is just taut at the joints' zero pose")
LEGACY_CONVENTION = ("motor_angle_rad = sum(coefficients * joint_angle_rad) + offset_rad; joint angles are "
                     "normalised as q_n = (q - range_rad[0]) / (range_rad[1] - range_rad[0]) and motor angles "
                     "as m_n = motor_angle_rad / span_rad, the [0, 1] units of thesis Table 5.1")


def motor_entry(model: Model, i: int, a) -> dict:
    """One motor: its rotor and cables (cable models) or its two-way tendon."""
    tr = model.transmission
    common = {"id": i, "name": a.name}
    cables = [c for c in model.cables if c.motor == a.name]
    if cables:
        c0 = cables[0]
        return {**common, "finger": c0.group, "tendon": c0.index, "rotor_joint": a.target,
                "span_rad": round(tr.spans_rad[c0.index], 9),
                "ctrl_range_rad": [round(a.ctrlrange[0], 9), round(a.ctrlrange[1], 9)],
                "rest_ctrl_rad": round(math.radians(model.home_qpos.get(a.target, 0.0)), 9),
                "torque_limit_nm": a.forcerange[1], "servo_kp_nm_rad": round(a.kp, 9),
                "no_load_speed_rad_s": round(a.max_speed, 9) if a.max_speed else None,
                "cables": [{"tendon": c.name,
                            "slack_m_per_rad": {j: round(v / 1000.0, 9) for j, v in c.arms_mm.items()},
                            "frictionloss_n": c.frictionloss_n} for c in cables]}
    t = model.tendon(a.target)
    return {**common, "finger": t.group, "tendon": t.index, "joints": list(t.coefs),
            "coefficients": [round(c, 9) for c in t.coefs.values()], "offset_rad": round(t.offset_rad, 9),
            "span_rad": round(tr.spans_rad[t.index], 9),
            "ctrl_range_rad": [round(a.ctrlrange[0], 9), round(a.ctrlrange[1], 9)],
            "torque_limit_nm": a.forcerange[1]}


def command_map(cm: CommandMap) -> dict:
    """The controller's joint -> motor map (the MJCF's <custom> data, readable)."""
    return {
        "source": cm.source,
        "convention": ("motor_rad = offset_rad + sum(coefficients * joint_rad); goal_tick = zero_tick + direction "
                       "* motor_rad * ticks_per_rev / (2 pi), clamped to tick_limits; motor_rad / span_rad is the "
                       "calibration's normalised motor angle; teleop: joint_rad = scale * glove_rad + offset_rad, "
                       "clamped to range_rad"),
        "ticks_per_rev": cm.ticks_per_rev,
        "tick_limits": list(cm.tick_limits),
        "motors": [{"actuator": m.actuator, "finger": m.group, "motor": m.index, "joints": list(m.coefs),
                    "coefficients": [round(c, 9) for c in m.coefs.values()], "offset_rad": round(m.offset_rad, 9),
                    "span_rad": round(m.span_rad, 9), "zero_tick": m.zero_tick, "direction": m.direction}
                   for m in cm.motors],
        "teleop": {t.joint: {"scale": t.scale, "offset_rad": round(t.offset_rad, 9),
                             "range_rad": [round(t.range_rad[0], 9), round(t.range_rad[1], 9)]} for t in cm.joints},
    }


def write_actuation(out: SimOutput, collisions: dict[str, list[Hull]], sim: Path) -> dict[str, str]:
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml's emitter: the same text, faster
    (sim / "actuation.yaml").write_text(yaml.dump(actuation(out.model), Dumper=dumper, sort_keys=False, width=120))
    return {"actuation": "sim/actuation.yaml"}


WRITERS = {"actuation": write_actuation}
