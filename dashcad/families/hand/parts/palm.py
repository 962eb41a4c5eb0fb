"""The palm: one soft print.

Part frame = palm frame (mm): origin at the centre of the palm's bottom edge on its back
face; x toward the index finger, y toward the fingers, z out of the palmar face. The palm
is a W x H x T block with a socket per finger (raised where a finger stands above the top
edge, as v6/v7's do), a socket for the thumb in the palmar face, a tendon passage for
every channel of every finger down to the bottom face, and blind holes for the screws
that hold it to the top plate.
"""

from __future__ import annotations

from manifold3d import Manifold

from dashcad.families.hand.layout.palm import PalmLayout
from dashcad.families.hand.schema import HandParams
from dashcad.geometry.cover import Cover
from dashcad.geometry.memo import exact_key, memoised
from dashcad.geometry.primitives import (
    box,
    cylinder_between,
    cylinder_y,
    difference,
    prism_z,
    rounded_rect,
    segments,
    union,
)
from dashcad.geometry.solid import check, transform


def socket_boss(p: HandParams) -> Manifold:
    """The walls around a finger socket, in the finger frame."""
    f, pa = p.finger, p.palm
    grow = pa.socket_clearance_mm + pa.socket_wall_mm
    sec = rounded_rect(f.width_mm + 2 * grow, f.thickness_mm + 2 * grow, f.corner_radius_mm + grow)
    return prism_z(sec, -2.0, f.base_height_mm)


def socket(p: HandParams, depth_extra: float = 1.0) -> Manifold:
    """The pocket a finger base plugs into, in the finger frame (open at the mount face)."""
    f, c = p.finger, p.palm.socket_clearance_mm
    sec = rounded_rect(f.width_mm + 2 * c, f.thickness_mm + 2 * c, f.corner_radius_mm + c)
    return prism_z(sec, 0.0, f.base_height_mm + depth_extra)


def block(p: HandParams) -> Manifold:
    pa = p.palm
    return box(-pa.width_mm / 2, pa.width_mm / 2, 0.0, pa.height_mm, 0.0, pa.thickness_mm)


def bosses(p: HandParams, lay: PalmLayout) -> list[Manifold]:
    return [transform(socket_boss(p), lay.T_palm_finger[f]) for f in ("if", "mf", "rf")]


def palm_cover(p: HandParams, lay: PalmLayout) -> Cover:
    """The palm's envelope (``palm(cavities=False)``) as convex pieces: the block and the
    socket bosses (sockets, passages and screw holes are filled: the finger bases plug
    the sockets, the passages and holes open onto the top plate)."""
    return Cover.of([("block", block(p))] + [(f"{f} socket boss", b) for f, b in zip(("if", "mf", "rf"),
                                                                                     bosses(p, lay), strict=True)])


def palm_inputs(p: HandParams, lay: PalmLayout, cavities: bool = True) -> tuple:
    """Everything :func:`palm` reads: the palm's parameters, the finger section its
    sockets take (not the phalanges or the fingertip), the sockets' frames, the passages
    and the screws."""
    f = p.finger
    return (exact_key((p.palm, f.width_mm, f.thickness_mm, f.corner_radius_mm, f.base_height_mm,
                       lay.T_palm_finger, lay.passages, lay.bolts)), cavities)


@memoised(lambda p, lay: palm_inputs(p, lay, False))
def palm_body(p: HandParams, lay: PalmLayout) -> Manifold:
    """The block and the socket bosses: the palm's envelope (its sockets are filled by the
    finger bases, it has no passages), and what the cavities are cut from."""
    return check("palm", union([block(p)] + bosses(p, lay)))


@memoised(palm_inputs)
def palm(p: HandParams, lay: PalmLayout, cavities: bool = True) -> Manifold:
    pa = p.palm
    body = palm_body(p, lay)
    if not cavities:
        return body
    cuts = [transform(socket(p), lay.T_palm_finger[f]) for f in ("th", "if", "mf", "rf")]
    cuts += [cylinder_between(s.a, s.b, 2 * s.radius) for s in lay.passages]
    # round elbows where a thumb passage turns from -z to -y
    for s in lay.passages:
        if s.finger == "th" and s.a[1] == s.b[1]:
            cuts.append(Manifold.sphere(s.radius, segments(2 * s.radius)).translate(s.b))
    cuts += [cylinder_y(pa.bolt_hole_mm, -1.0, pa.bolt_depth_mm, x, z) for x, z in lay.bolts]
    return check("palm", difference(body, cuts))
