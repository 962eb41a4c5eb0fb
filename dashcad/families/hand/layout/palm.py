"""Where the fingers, the thumb, the tendon passages and the bolts sit in the palm frame.

Palm frame: origin at the centre of the palm's bottom edge on its dorsal face; x toward the
index finger, y toward the fingers, z out of the palmar face (see dashcad.families.hand.schema).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dashcad import frames
from dashcad.families.hand.layout.finger import FingerLayout, finger_layout
from dashcad.families.hand.schema import FINGER_IDS, HandParams, ThumbPlacement
from dashcad.geometry.geom2d import segment_apart_from_all


@dataclass(frozen=True)
class Passage:
    """A straight tendon passage: a cylinder of ``radius`` from ``a`` to ``b`` (palm frame)."""

    finger: str
    channel: str
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float


@dataclass(frozen=True)
class PalmLayout:
    finger: FingerLayout
    T_palm_finger: dict[str, np.ndarray]  # th, if, mf, rf
    passages: tuple[Passage, ...]
    exits: tuple[tuple[str, str, float, float], ...]  # (finger, channel, x, z) on y = 0
    bolts: tuple[tuple[float, float], ...]  # (x, z) of the top-plate screws on y = 0
    problems: tuple[str, ...]  # routing that does not fit, in words


def T_palm_finger(x: float, y: float, orientation_deg: float, z_plane: float, base_h: float) -> np.ndarray:
    """A finger on the palm's top edge: its z along the palm, turned about the palm normal."""
    th = math.radians(orientation_deg)
    a = np.array([-math.sin(th), math.cos(th), 0.0])  # finger z
    yf = np.array([0.0, 0.0, -1.0])  # finger back faces the back of the hand
    xf = np.cross(yf, a)
    R = np.column_stack([xf, yf, a])
    origin = np.array([x, y, z_plane]) - base_h * a
    return frames.from_rotation(R, origin)


def T_palm_thumb(x: float, y: float, angle_deg: float, floor_z: float) -> np.ndarray:
    """The thumb stands out of the palmar face; its palmar side faces the fingers, turned
    by ``angle_deg`` toward the ring finger."""
    al = math.radians(angle_deg)
    zf = np.array([0.0, 0.0, 1.0])
    yf = np.array([math.sin(al), -math.cos(al), 0.0])
    xf = np.cross(yf, zf)
    return frames.from_rotation(np.column_stack([xf, yf, zf]), (x, y, floor_z))


def thumb_position(p: HandParams) -> tuple[float, float]:
    t = p.thumb
    if t.placement is ThumbPlacement.BOTTOM_CORNER:
        return p.palm.width_mm / 2 - t.inset_mm, t.inset_mm
    return 0.0, t.inset_mm


def palm_layout(p: HandParams) -> PalmLayout:
    fl = finger_layout(p)
    pa, f = p.palm, p.finger
    base_h = f.base_height_mm
    r_pass = fl.channel_r + f.tendons.passage_clearance_mm
    nozzle = p.print.nozzle_mm
    transforms: dict[str, np.ndarray] = {}
    passages: list[Passage] = []
    exits: list[tuple[str, str, float, float]] = []
    problems: list[str] = []
    for fid in FINGER_IDS:
        m = p.fingers.get(fid)
        if m is None:
            continue
        T = T_palm_finger(m.position_mm[0], m.position_mm[1], m.orientation_deg, pa.finger_plane_mm, base_h)
        transforms[fid] = T
        for ch in fl.channels:
            # from the socket floor straight down (-y) to below the palm's bottom face, so a
            # turned finger's passages stay inside the palm
            a = frames.apply(T, [(ch.x, ch.y, 0.5)])[0]
            passages.append(Passage(fid, ch.name, tuple(a), (a[0], -1.0, a[2]), r_pass))
            exits.append((fid, ch.name, float(a[0]), float(a[2])))

    xt, yt = thumb_position(p)
    floor_z = pa.thickness_mm - base_h
    Tt = T_palm_thumb(xt, yt, p.thumb.angle_deg, floor_z)
    transforms["th"] = Tt
    pitch = 2 * r_pass + 2 * nozzle
    clearance = 2 * r_pass + nozzle
    thumb_passages: list[Passage] = []
    for ch in fl.channels:
        q = frames.apply(Tt, [(ch.x, ch.y, 0.0)])[0]
        placed = False
        for k in range(8):
            level = floor_z - (k + 1) * pitch
            if level - r_pass < nozzle:
                break
            legs = [
                Passage("th", ch.name, (q[0], q[1], floor_z + 0.5), (q[0], q[1], level), r_pass),
                Passage("th", ch.name, (q[0], q[1], level), (q[0], -1.0, level), r_pass),
            ]
            others = passages + thumb_passages
            q0 = np.array([o.a for o in others], dtype=float).reshape(-1, 3)
            q1 = np.array([o.b for o in others], dtype=float).reshape(-1, 3)
            if all(segment_apart_from_all(leg.a, leg.b, q0, q1, clearance) for leg in legs):
                thumb_passages += legs
                exits.append(("th", ch.name, float(q[0]), float(level)))
                placed = True
                break
        if not placed:
            problems.append(
                f"the thumb's {ch.name} tendon cannot be routed from its socket floor (z = {floor_z:.1f} mm) "
                f"to the palm's bottom face without passing within {clearance:.2f} mm of another passage")
    passages += thumb_passages

    # top-plate screws: in the dorsal band below every passage
    low = min((min(pp.a[2], pp.b[2]) - pp.radius) for pp in passages) if passages else pa.thickness_mm / 2
    z_bolt = low / 2
    bolt_r = pa.bolt_hole_mm / 2
    if z_bolt - bolt_r < nozzle or low - (z_bolt + bolt_r) < nozzle:
        problems.append(f"the top-plate screw holes (diameter {pa.bolt_hole_mm} mm) do not fit between the "
                        f"palm's back and the lowest tendon passage (z = {low:.1f} mm)")
    w = pa.width_mm
    bolts = tuple((sx * xb, z_bolt) for xb in (w / 2 - 6.0, w / 6) for sx in (-1, 1))
    return PalmLayout(fl, transforms, tuple(passages), tuple(exits), bolts, tuple(problems))
