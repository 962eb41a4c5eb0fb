"""Parts of the compliant delta (thesis chapters 3 and 4).

* ``delta_top`` (compliant: PP or TPU): the triangular platform and its three legs in one
  flat print. Each leg is a parallelogram of two beams with living hinges (local thinning
  to the hinge thickness over the hinge length, through the full depth: printed as one
  extrusion line when thinner than the nozzle) and a side hinge at each end, at 90 degrees
  to them (a thin bottom layer across the tail). The legs fold down at the platform-side
  side hinges when assembled. Part frame: platform centre at the origin, printed face on
  z = 0, leg i along angle 90 + 120 i degrees.
* ``carriage_mount`` (PLA, x3): caps an actuator rod and holds a leg's end tab.
  Frame: rod axis along z, the rod enters from z = 0.
* ``base_plate`` (PLA): holds the three actuator bodies on the s_b triangle.
* ``fingertip``: planar (PLA, a pocket for the foam pad) or spherical (TPU), on a stem that
  screws to the platform's centre boss. Frame: stem axis z, stem base at z = 0.
Living hinges are reported as declared thin regions (they are meant to be thinner than a
nozzle), so the wall check exempts exactly them and nothing else.
"""

from __future__ import annotations

import math

import numpy as np
from manifold3d import CrossSection, Manifold

from dashcad import frames
from dashcad.fabrication.part import UPRIGHT, Part, ThinRegion
from dashcad.families.delta.layout import LegLayout, home_position, leg_layout, tip_ball_centre_mm
from dashcad.families.delta.schema import DeltaParams, TipShape
from dashcad.geometry.cover import Cover
from dashcad.geometry.primitives import box, cylinder_z, difference, resolution, rounded_rect, union
from dashcad.geometry.solid import check, transform

ANGLES_DEG = (90.0, 210.0, 330.0)


def leg_boxes(lay: LegLayout, y0: float, y1: float) -> list[tuple[str, Manifold]]:
    """The boxes the leg between stations y0 and y1 (leg frame) is made of, named."""
    h, d = lay.h, lay.depth
    pieces = []

    def add(name, solid, a, b):
        lo, hi = max(a, y0), min(b, y1)
        if hi - lo > 1e-9:
            pieces.append((name, solid(lo, hi)))

    tw = lay.tail_w / 2
    for yc in (0.0, lay.L):  # side hinges: a thin bottom layer across the tail
        add(f"side hinge {yc:g}", lambda a, b: box(-tw, tw, a, b, 0.0, lay.side_t), yc - h / 2, yc + h / 2)
    add("top tail", lambda a, b: box(-tw, tw, a, b, 0.0, d), h / 2, lay.k - h / 2)
    add("bottom tail", lambda a, b: box(-tw, tw, a, b, 0.0, d), lay.L - lay.k + h / 2, lay.L - h / 2)
    for x in lay.beam_x:
        for yc in (lay.k, lay.L - lay.k):  # parallelogram hinges, thinned across the beam
            add(f"hinge {x:g} {yc:g}", lambda a, b, x=x: box(x - lay.hinge_t / 2, x + lay.hinge_t / 2, a, b, 0.0, d),
                yc - h / 2, yc + h / 2)
        add(f"beam {x:g}", lambda a, b, x=x: box(x - lay.beam_t / 2, x + lay.beam_t / 2, a, b, 0.0, d),
            lay.k + h / 2, lay.L - lay.k - h / 2)
    add("carriage tab", lambda a, b: box(-tw, tw, a, b, 0.0, d), lay.L + h / 2, lay.end)
    return pieces


def leg_piece(lay: LegLayout, y0: float, y1: float) -> Manifold:
    """The leg between stations y0 and y1 (leg frame), hinges included."""
    return union([b for _, b in leg_boxes(lay, y0, y1)])


def tab_hole(p: DeltaParams, lay: LegLayout) -> Manifold:
    return cylinder_z(p.carriage.screw_mm, -1.0, lay.depth + 1.0, 0.0, lay.L + lay.h / 2 + lay.tab / 2)


def platform_outline(p: DeltaParams, lay: LegLayout) -> CrossSection:
    """Triangle whose edges face the legs, its edges 0.5 mm inside each leg's root block
    (no coincident faces); corners rounded."""
    r_in = p.kinematics.platform_spacing_mm / math.sqrt(3) - lay.h / 2 - 0.5
    r_c = 2 * r_in  # circumradius of an equilateral triangle
    pts = [(r_c * math.cos(math.radians(a + 180.0)), r_c * math.sin(math.radians(a + 180.0))) for a in ANGLES_DEG]
    tri = CrossSection([pts])
    m = min(p.platform.margin_mm, r_in * 0.5)
    return tri.offset(-m).offset(m, **resolution(32))


def platform_pieces(p: DeltaParams, lay: LegLayout) -> list[tuple[str, Manifold]]:
    """The platform plate and the boss the fingertip screws onto."""
    d = lay.depth
    return [("plate", Manifold.extrude(platform_outline(p, lay), d)),
            ("boss", cylinder_z(p.platform.boss_diameter_mm, d, d + p.platform.boss_height_mm))]


def platform_solid(p: DeltaParams, lay: LegLayout) -> Manifold:
    d, bh = lay.depth, p.platform.boss_height_mm
    return difference(union([s for _, s in platform_pieces(p, lay)]),
                      [cylinder_z(p.platform.screw_mm, -1.0, d + (bh + 1.0))])


def T_top_leg(p: DeltaParams, i: int) -> np.ndarray:
    """Leg i's flat frame in the delta_top frame: its y runs outward along angle i."""
    a = math.radians(ANGLES_DEG[i])
    r = np.array([math.cos(a), math.sin(a), 0.0])
    u = np.array([-math.sin(a), math.cos(a), 0.0])
    R = np.column_stack([u, r, [0.0, 0.0, 1.0]])
    return frames.from_rotation(R, p.kinematics.platform_spacing_mm / math.sqrt(3) * r)


def delta_top(p: DeltaParams) -> tuple[Manifold, tuple[ThinRegion, ...]]:
    lay = leg_layout(p)
    # each leg's root overlaps the platform by 1 mm so they fuse (no coplanar touching faces)
    tw = lay.tail_w / 2
    root = box(-tw, tw, -lay.h / 2 - 1.0, -lay.h / 2, 0.0, lay.depth)
    legs = [difference(union([root, leg_piece(lay, -lay.h / 2, lay.end)]), [tab_hole(p, lay)]) for _ in range(3)]
    placed = [transform(leg, T_top_leg(p, i)) for i, leg in enumerate(legs)]
    solid = check("delta_top", union([platform_solid(p, lay)] + placed))
    return solid, thin_regions(lay, [T_top_leg(p, i) for i in range(3)])


def thin_regions(lay: LegLayout, placements) -> tuple[ThinRegion, ...]:
    out = []
    h = lay.h
    for T in placements:
        for yc in (0.0, lay.L):
            out.append(ThinRegion((-lay.tail_w / 2, yc - h / 2, 0.0), (lay.tail_w / 2, yc + h / 2, lay.depth),
                                  "side hinge").moved(T))
        for x in lay.beam_x:
            for yc in (lay.k, lay.L - lay.k):
                out.append(ThinRegion((x - lay.beam_t / 2, yc - h / 2, 0.0),
                                      (x + lay.beam_t / 2, yc + h / 2, lay.depth),
                                      "living hinge").moved(T))
    return tuple(out)


def carriage_mount(p: DeltaParams) -> Manifold:
    """Caps the actuator rod (bore from below) and holds the leg's tab in a slot on top."""
    lay = leg_layout(p)
    c = p.carriage
    rod = p.actuator.rod_diameter_mm
    w = max(lay.tail_w, rod) + 2 * c.wall_mm
    dd = lay.depth + 2 * c.wall_mm
    body = box(-w / 2, w / 2, -dd / 2, dd / 2, 0.0, c.length_mm)
    bore = cylinder_z(rod + 2 * c.clearance_mm, -1.0, c.length_mm / 2)
    slot_depth = lay.tab * 0.8
    slot = box(-lay.tail_w / 2 - c.clearance_mm, lay.tail_w / 2 + c.clearance_mm,
               -lay.depth / 2 - c.clearance_mm, lay.depth / 2 + c.clearance_mm,
               c.length_mm - slot_depth, c.length_mm + 1.0)
    pin = Manifold.cylinder(dd + 2.0, c.screw_mm / 2, **resolution(16)).rotate((90.0, 0.0, 0.0))
    pin = pin.translate((0.0, dd / 2 + 1.0, c.length_mm - slot_depth / 2))
    return check("carriage_mount", difference(body, [bore, slot, pin]))


def base_plate(p: DeltaParams) -> Manifold:
    ks, b = p.kinematics, p.base
    rb = ks.actuator_spacing_mm / math.sqrt(3)
    bw, bt = p.actuator.body_mm
    reach = rb + max(bw, bt) / 2 + b.margin_mm
    body = Manifold.cylinder(b.thickness_mm, reach, **resolution(96))
    cuts = []
    for a in ANGLES_DEG:
        r = np.radians(a)
        pocket = box(-bw / 2 - b.clearance_mm, bw / 2 + b.clearance_mm, -bt / 2 - b.clearance_mm,
                     bt / 2 + b.clearance_mm, -1.0, b.thickness_mm + 1.0)
        cuts.append(pocket.rotate((0.0, 0.0, a)).translate((rb * math.cos(r), rb * math.sin(r), 0.0)))
        m = np.radians(a + 60.0)  # mounting screws between the actuators
        cuts.append(cylinder_z(b.screw_mm, -1.0, b.thickness_mm + 1.0, (reach - 5.0) * math.cos(m),
                               (reach - 5.0) * math.sin(m)))
    cuts.append(cylinder_z(8.0, -1.0, b.thickness_mm + 1.0))  # cable pass
    return check("base_plate", difference(body, cuts))


def tip_stem(p: DeltaParams) -> Manifold:
    return cylinder_z(p.platform.boss_diameter_mm, 0.0, p.fingertip.stem_length_mm)


def tip_ball(p: DeltaParams) -> Manifold:
    return Manifold.sphere(p.fingertip.sphere_diameter_mm / 2, 64).translate((0.0, 0.0, tip_ball_centre_mm(p)))


def tip_pad(p: DeltaParams) -> Manifold:
    f = p.fingertip
    w, hgt = f.pad_mm
    return Manifold.extrude(rounded_rect(w, hgt, 2.0), f.thickness_mm).translate((0.0, 0.0, f.stem_length_mm))


def fingertip_pieces(p: DeltaParams) -> list[tuple[str, Manifold]]:
    """The stem and the ball (spherical) or the pad (planar) the fingertip is made of."""
    if p.fingertip.shape is TipShape.SPHERICAL:
        return [("stem", tip_stem(p)), ("ball", tip_ball(p))]
    return [("stem", tip_stem(p)), ("pad", tip_pad(p))]


def fingertip(p: DeltaParams) -> Manifold:
    # solids are made in this order on purpose: manifold3d orders the output's triangles by
    # creation, and the print files must not change
    f, pl = p.fingertip, p.platform
    stem = tip_stem(p)
    hole = cylinder_z(pl.screw_mm, -1.0, f.stem_length_mm * 0.6)
    if f.shape is TipShape.SPHERICAL:
        return check("fingertip", difference(union([stem, tip_ball(p)]), [hole]))
    w, hgt = f.pad_mm
    pad = tip_pad(p)
    recess = Manifold.extrude(rounded_rect(w - 3.0, hgt - 3.0, 1.5), f.foam_recess_mm + 1.0)
    recess = recess.translate((0.0, 0.0, f.stem_length_mm + f.thickness_mm - f.foam_recess_mm))
    cuts = [hole] + ([recess] if f.foam_recess_mm > 0 else [])
    return check("fingertip", difference(union([stem, pad]), cuts))


def delta_parts(p: DeltaParams) -> dict:
    """Every printed part of a delta design (x the gripper's deltas), with materials,
    quantities, print orientations and where each copy sits."""
    flip = frames.from_rotation(frames.rot_x(180.0))
    n = p.gripper.deltas
    top, thin = delta_top(p)
    home = frames.translation(*home_position(p))
    place = tuple(home for _ in range(n))
    tip_orient = UPRIGHT if p.fingertip.shape is TipShape.SPHERICAL else flip
    return {
        "delta_top": Part("delta_top", top, p.material, n, UPRIGHT, place, note=(
            "printed flat: platform and legs in one piece; the legs fold down at their top side hinges"),
            thin_regions=thin),
        "carriage_mount": Part("carriage_mount", carriage_mount(p), p.mount_material, 3 * n, UPRIGHT,
                               tuple(np.eye(4) for _ in range(3 * n))),
        "base_plate": Part("base_plate", base_plate(p), p.mount_material, n, UPRIGHT,
                           tuple(np.eye(4) for _ in range(n))),
        "fingertip": Part("fingertip", fingertip(p), p.fingertip.material, n, tip_orient, place,
                          infill=p.fingertip.infill,
                          note="pad face down" if tip_orient is not UPRIGHT else "stem down"),
    }


def collision_envelopes(p: DeltaParams) -> dict[str, tuple[Manifold, Cover]]:
    """Every collision mesh of the model (names and frames as the model's meshes), as its
    envelope and that envelope's convex pieces: the leg pieces are boxes, the platform a
    plate, a boss and the legs' roots, the fingertip a stem and its ball or pad. Holes
    and pockets are filled: the tab's pin hole sits in the carriage's slot, the boss's
    screw hole under the fingertip's stem, the stem's under the boss, the pad's pocket
    holds the foam."""
    lay = leg_layout(p)
    h, tw = lay.h, lay.tail_w / 2
    out: dict[str, tuple[Manifold, Cover]] = {}
    for name, (y0, y1) in (("leg_tab", (lay.L, lay.end)), ("leg_btail", (lay.L - lay.k, lay.L)),
                           ("leg_ttail", (0.0, lay.k))):
        out[name] = (leg_piece(lay, y0, y1), Cover.of(leg_boxes(lay, y0, y1)))
    beams = leg_boxes(lay, lay.k, lay.L - lay.k)
    for name, normal in (("leg_beamA", (-1.0, 0.0, 0.0)), ("leg_beamB", (1.0, 0.0, 0.0))):
        out[name] = (leg_piece(lay, lay.k, lay.L - lay.k).trim_by_plane(normal, 0.0),
                     Cover.of((n, b.trim_by_plane(normal, 0.0)) for n, b in beams))
    named = list(platform_pieces(p, lay))
    for i in range(3):
        T = T_top_leg(p, i)
        root = [(f"leg {i} root", box(-tw, tw, -h / 2 - 1.0, -h / 2, 0.0, lay.depth))]
        named += [(f"leg {i} {n}", transform(b, T)) for n, b in root + leg_boxes(lay, -h / 2, 0.0)]
    out["platform"] = (union([s for _, s in named]), Cover.of(named))
    tip = fingertip_pieces(p)
    out["fingertip"] = (union([s for _, s in tip]), Cover.of(tip))
    return out
