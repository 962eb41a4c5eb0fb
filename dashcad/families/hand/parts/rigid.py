"""The rigid (PLA) parts under the palm.

* top plate: part frame = palm frame; the plate occupies y in [-thickness, 0]. Tendon
  holes where the palm's passages come out, counterbored screws up into the palm and
  down into the motor housing's ears.
* motor housing: housing frame (origin at the centre of its top face, x and z as the
  palm's, y up; occupies y in [-height, 0]). An open routing chamber on top, 12 XC330
  pockets open at the bottom, tendon holes tangent to each pulley through the chamber
  floor, and tapped bolt ears.
* arm mount: origin at the centre of its top face (against the housing's bottom), y up.
  Counterbored screws into the housing ears and under every motor, the arm's 4-bolt
  flange pattern with counterbores, and the flange's centring recess.
* pulley: origin at the centre of its base, axis z; a spool with two flanges, the horn's
  screw circle and a tie hole for the tendon.
"""

from __future__ import annotations

import math

from manifold3d import Manifold

from dashcad.families.hand.layout.palm import PalmLayout
from dashcad.families.hand.layout.rigid import RigidLayout
from dashcad.families.hand.schema import HandParams
from dashcad.geometry.cover import Cover
from dashcad.geometry.memo import exact_key, memoised
from dashcad.geometry.primitives import (
    cylinder_y,
    cylinder_z,
    difference,
    prism_y,
    resolution,
    rounded_rect,
    union,
    with_holes,
    yaw_box,
)
from dashcad.geometry.solid import check


def _footprint(x0: float, x1: float, z0: float, z1: float, r: float):
    return rounded_rect(x1 - x0, z1 - z0, r, (x0 + x1) / 2, (z0 + z1) / 2)


def top_plate_body(p: HandParams, rl: RigidLayout) -> Manifold:
    return prism_y(_footprint(*rl.plate_footprint, 4.0), -p.rigid.top_plate.thickness_mm, 0.0)


@memoised(lambda p, lay, rl, cavities=True: (exact_key((p.rigid, p.palm, lay.passages, lay.exits, lay.bolts, rl)),
                                               cavities))
def top_plate(p: HandParams, lay: PalmLayout, rl: RigidLayout, cavities: bool = True) -> Manifold:
    """``cavities=False``: the plate without its holes (they open onto the palm and the
    housing: the collision envelope). The holes through the plate are cut from its
    outline before it is extruded; only the counterbores are 3D cuts."""
    tp = p.rigid.top_plate
    t = tp.thickness_mm
    if not cavities:
        return check("top_plate", top_plate_body(p, rl))
    r_pass = lay.passages[0].radius
    dz = p.palm.thickness_mm / 2
    through = [(x, z, 2 * r_pass) for _, _, x, z in lay.exits]
    through += [(x, z, tp.bolt_clearance_mm) for x, z in lay.bolts]  # screws up into the palm
    through += [(x, z + dz, tp.bolt_clearance_mm) for x, z in rl.ears]  # screws down into the housing
    body = prism_y(with_holes(_footprint(*rl.plate_footprint, 4.0), through), -t, 0.0)
    heads = [cylinder_y(tp.head_diameter_mm, -t - 1, -t + tp.head_depth_mm, x, z) for x, z in lay.bolts]
    heads += [cylinder_y(tp.head_diameter_mm, -tp.head_depth_mm, 1.0, x, z + dz) for x, z in rl.ears]
    return check("top_plate", difference(body, heads))  # palm screws' heads from below, housing's flush on top


def housing_pieces(p: HandParams, rl: RigidLayout) -> list[tuple[str, Manifold]]:
    """The housing's outer solids: the walls' prism and a boss at every bolt ear."""
    x0, x1, z0, z1 = rl.footprint
    H = rl.height
    return [("walls", prism_y(_footprint(x0, x1, z0, z1, 3.0), -H, 0.0))] + [
        (f"ear {k}", cylinder_y(p.rigid.housing.corner_boss_mm, -H, 0.0, x, z)) for k, (x, z) in enumerate(rl.ears)]


@memoised(lambda p, rl, cavities=True: (exact_key((p.rigid, rl)), cavities), shared=True)
def motor_housing(p: HandParams, rl: RigidLayout, cavities: bool = True) -> Manifold:
    h = p.rigid.housing
    x0, x1, z0, z1 = rl.footprint
    H = rl.height
    body = union([s for _, s in housing_pieces(p, rl)])
    if not cavities:
        return check("motor_housing", body)
    w = h.wall_mm
    cuts = [prism_y(_footprint(x0 + w, x1 - w, z0 + w, z1 - w, 2.0), -h.chamber_depth_mm, 1.0)]
    sx, sy, sz = rl.slot_size
    pocket_top = rl.pocket_top
    cuts += [yaw_box(s.x, s.z, sx / 2, sz / 2, s.yaw_deg, -H - 1.0, pocket_top) for s in rl.slots]
    cuts += [cylinder_y(h.tendon_hole_mm, pocket_top - 0.5, -h.chamber_depth_mm + 0.5, x, z)
             for _, _, x, z in rl.tendon_holes(p)]
    for x, z in rl.ears:
        cuts += [cylinder_y(h.bolt_tap_mm, -h.bolt_depth_mm, 1.0, x, z),
                 cylinder_y(h.bolt_tap_mm, -H - 1.0, -H + h.bolt_depth_mm, x, z)]
    return check("motor_housing", difference(body, cuts))


def arm_mount_body(p: HandParams, rl: RigidLayout) -> Manifold:
    x0, x1, z0, z1 = rl.footprint
    xs = [e[0] for e in rl.ears]
    return prism_y(_footprint(min(xs) - rl.ear_radius, max(xs) + rl.ear_radius, z0, z1, 4.0),
                   -p.rigid.arm_mount.thickness_mm, 0.0)


@memoised(lambda p, rl, cavities=True: (exact_key((p.rigid, p.print, rl)), cavities), shared=True)
def arm_mount(p: HandParams, rl: RigidLayout, cavities: bool = True) -> Manifold:
    """``cavities=False``: the plate without its holes (they open onto the housing and
    the arm's flange: the collision envelope)."""
    a, tp = p.rigid.arm_mount, p.rigid.top_plate
    t = a.thickness_mm
    body = arm_mount_body(p, rl)
    if not cavities:
        return check("arm_mount", body)
    cuts = []
    for x, z in rl.ears:
        cuts += [cylinder_y(tp.bolt_clearance_mm, -t - 1, 1.0, x, z),
                 cylinder_y(tp.head_diameter_mm, -t - 1, -t + tp.head_depth_mm, x, z)]
    flange = []
    for k in range(4):
        ang = math.radians(45.0 + 90.0 * k)
        x, z = a.flange_pcd_mm / 2 * math.cos(ang), a.flange_pcd_mm / 2 * math.sin(ang)
        flange.append((x, z))
        cuts += [cylinder_y(a.flange_bolt_mm, -t - 1, 1.0, x, z),
                 cylinder_y(a.flange_head_mm, -a.flange_head_depth_mm, 1.0, x, z)]
    cuts.append(cylinder_y(a.pilot_diameter_mm, -t - 1, -t + a.pilot_depth_mm, 0.0, 0.0))
    # a screw up into each motor's bottom, wherever it clears the flange features
    keep = a.flange_head_mm / 2 + tp.head_diameter_mm / 2 + 2 * p.print.nozzle_mm
    body_z = rl.motor_centre_local[2]
    for s in rl.slots:
        for x, z in s.to_housing([(0.0, body_z)]):
            if math.hypot(x, z) < a.pilot_diameter_mm / 2 + tp.head_diameter_mm / 2 + 1.0:
                continue
            if any(math.hypot(x - fx, z - fz) < keep for fx, fz in flange):
                continue
            cuts += [cylinder_y(a.motor_screw_mm, -t - 1, 1.0, x, z),
                     cylinder_y(tp.head_diameter_mm - 1.5, -t - 1, -t + 2.0, x, z)]
    return check("arm_mount", difference(body, cuts))


@memoised(lambda p: exact_key(p.rigid.pulley), shared=True)
def pulley(p: HandParams) -> Manifold:
    q = p.rigid.pulley
    body = union([
        cylinder_z(q.flange_diameter_mm, 0.0, q.flange_mm),
        cylinder_z(q.core_diameter_mm, q.flange_mm, q.width_mm - q.flange_mm),
        cylinder_z(q.flange_diameter_mm, q.width_mm - q.flange_mm, q.width_mm),
    ])
    cuts = [cylinder_z(q.bore_mm, -1.0, q.width_mm + 1.0)]
    for k in range(4):
        ang = math.radians(45.0 + 90.0 * k)
        r = q.horn_bolt_pcd_mm / 2
        cuts.append(cylinder_z(q.horn_bolt_mm, -1.0, q.width_mm + 1.0, r * math.cos(ang), r * math.sin(ang)))
    # tie hole: radially through the core at mid-width, along x
    tie = Manifold.cylinder(q.core_diameter_mm + 2, q.tie_hole_mm / 2, **resolution(12))
    cuts.append(tie.rotate((0.0, 90.0, 0.0)).translate((-q.core_diameter_mm / 2 - 1, 0.0, q.width_mm / 2)))
    return check("pulley", difference(body, cuts))


def rigid_covers(p: HandParams, rl: RigidLayout) -> dict[str, Cover]:
    """The envelopes of the plate, the housing and the mount (``cavities=False``) as
    convex pieces, by part name."""
    return {"top_plate": Cover.of([("plate", top_plate_body(p, rl))]),
            "motor_housing": Cover.of(housing_pieces(p, rl)),
            "arm_mount": Cover.of([("plate", arm_mount_body(p, rl))])}
