"""sim/actuation.yaml: the joint -> motor mapping for the calibration and control code,
the same numbers the MJCF's tendons and actuators use."""

from __future__ import annotations

import math

import yaml

from dashcad.assembly.model import Model


def actuation(model: Model) -> dict:
    md = model.metadata
    joints = {}
    for j in model.joints:
        joints[j.name] = {"range_rad": [round(math.radians(j.range[0]), 9), round(math.radians(j.range[1]), 9)]}
    motors = []
    for i, a in enumerate(model.actuators):
        t = next(t for t in model.tendons if t.name == a.target)
        fid, k = t.name.split("_t")
        motors.append({
            "id": i,
            "name": a.name,
            "finger": fid,
            "tendon": int(k),
            "joints": list(t.coefs),
            "coefficients": [round(c, 9) for c in t.coefs.values()],
            "offset_rad": round(t.offset_rad, 9),
            "span_rad": round(md["spans_rad"][int(k)], 9),
            "ctrl_range_rad": [round(a.ctrlrange[0], 9), round(a.ctrlrange[1], 9)],
            "torque_limit_nm": a.forcerange[1],
        })
    return {
        "model": model.name,
        "motor": md["motor"],
        "source": md["tendon_source"],
        "convention": ("motor_angle_rad = sum(coefficients * joint_angle_rad) + offset_rad; joint angles are "
                       "normalised as q_n = (q - range_rad[0]) / (range_rad[1] - range_rad[0]) and motor angles "
                       "as m_n = motor_angle_rad / span_rad, the [0, 1] units of thesis Table 5.1"),
        "pulley_radius_mm": md["pulley_radius_mm"],
        "joints": joints,
        "motors": motors,
    }


def write_actuation(path, model: Model) -> None:
    path.write_text(yaml.safe_dump(actuation(model), sort_keys=False, width=120))
