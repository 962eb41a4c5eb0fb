"""Every printed part of a DASH hand, with material, quantity, print orientation and
where each copy sits in the palm frame. One module per part family: finger, palm, rigid
(top plate, motor housing, arm mount, pulley); each builder is a pure function returning
a checked manifold3d solid in the part's own frame."""

from __future__ import annotations

import math

import numpy as np
from manifold3d import Manifold

from dashcad import frames
from dashcad.fabrication.part import UPRIGHT, Y_UP, Part
from dashcad.families.hand.layout import HandLayout, hand_layout
from dashcad.families.hand.layout.rigid import RigidLayout
from dashcad.families.hand.parts import finger as finger_part
from dashcad.families.hand.parts import palm as palm_part
from dashcad.families.hand.parts import rigid
from dashcad.families.hand.schema import ALL_FINGERS, HandParams
from dashcad.geometry.cover import Cover
from dashcad.geometry.memo import exact_key, memoised
from dashcad.geometry.solid import check


def T_palm_arm_mount(p: HandParams, rl: RigidLayout) -> np.ndarray:
    return rl.T_palm_housing @ frames.translation(0.0, -rl.height, 0.0)


def T_housing_pulleys(p: HandParams, rl: RigidLayout) -> list[np.ndarray]:
    _, y, zc = rl.pulley_centre_local
    w = p.rigid.pulley.width_mm
    out = []
    for s in rl.slots:
        c, si = math.cos(math.radians(s.yaw_deg)), math.sin(math.radians(s.yaw_deg))
        R = np.array([[c, 0.0, -si], [0.0, 1.0, 0.0], [si, 0.0, c]])
        out.append(frames.from_rotation(R, (s.x, 0.0, s.z)) @ frames.translation(0.0, y, zc - w / 2))
    return out


def hand_parts(p: HandParams, lay: HandLayout | None = None) -> dict[str, Part]:
    lay = lay or hand_layout(p)
    soft, hard = p.soft_material, p.rigid_material
    T_h = lay.rigid.T_palm_housing
    parts = [
        Part("finger", finger_part.finger(lay.finger), soft, 4, UPRIGHT,
             tuple(lay.palm.T_palm_finger[f] for f in ALL_FINGERS),
             "printed upright on its base: channels vertical, crease slots print as bridges"),
        Part("palm", palm_part.palm(p, lay.palm), soft, 1, Y_UP, (np.eye(4),),
             "printed standing on its bottom face: finger sockets open upward, passages vertical"),
        Part("top_plate", rigid.top_plate(p, lay.palm, lay.rigid), hard, 1, Y_UP, (np.eye(4),)),
        Part("motor_housing", rigid.motor_housing(p, lay.rigid), hard, 1, Y_UP, (T_h,),
             "printed as assembled: pockets open on the bed, chamber on top"),
        Part("arm_mount", rigid.arm_mount(p, lay.rigid), hard, 1, Y_UP, (T_palm_arm_mount(p, lay.rigid),)),
        Part("pulley", rigid.pulley(p), hard, 12, UPRIGHT,
             tuple(T_h @ T for T in T_housing_pulleys(p, lay.rigid))),
    ]
    return {part.name: part for part in parts}


def envelope(p: HandParams, name: str, lay: HandLayout | None = None) -> Manifold:
    """A part without its internal cavities and the holes that open onto its neighbours
    (collision input)."""
    lay = lay or hand_layout(p)
    if name == "palm":
        return palm_part.palm(p, lay.palm, cavities=False)
    if name == "finger":
        return finger_part.finger(lay.finger, cavities=False)
    if name == "motor_housing":
        return rigid.motor_housing(p, lay.rigid, cavities=False)
    if name == "top_plate":
        return rigid.top_plate(p, lay.palm, lay.rigid, cavities=False)
    if name == "arm_mount":
        return rigid.arm_mount(p, lay.rigid, cavities=False)
    return check(name, hand_parts(p, lay)[name].solid.hull())


@memoised(lambda p, lay: (palm_part.palm_inputs(p, lay.palm), exact_key(lay.finger)))
def palm_envelope_cover(p: HandParams, lay: HandLayout) -> Cover:
    """The palm link's envelope (the palm with every finger base in its socket) as convex
    pieces; the bases' prisms inside the bosses and the block drop out."""
    base = finger_part.link_cover(lay.finger, "base")
    placed = [base.moved(lay.palm.T_palm_finger[f]).grouped(f) for f in ALL_FINGERS]
    return sum(placed, palm_part.palm_cover(p, lay.palm)).pruned()
