"""The finger: one soft print (thumb included; all four are identical).

Part frame (finger frame, mm): origin at the centre of the base's bottom face, z along
the finger, y toward the back (the finger curls toward -y, the palm), x = y cross z.

The finger is built link by link (base, knuckle, proximal, middle, distal), each in its
*segment frame*: the finger frame moved along z to the link's start plane. A link
therefore depends only on the parameters that shape it, so an unchanged link gives the
same triangles in every design (its collision decomposition is cached once), and the
printed finger is the exact union of its links.

Features: rounded-rectangle section; MCP cylinder (the multi-axis flexure) between base
and proximal; PIP and DIP creases as palmar slots with rounded roots (the web left at the
back is the hinge, so the finger curls toward the palm); four tendon channels (lateral
pair for abduction/adduction, MCP flexion, curl) ending in knot cross-holes to the back.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import replace

from manifold3d import Manifold

from dashcad.families.hand import fingertips
from dashcad.families.hand.fingertips import fingertip, fingertip_pieces
from dashcad.families.hand.layout.finger import LINKS, Channel, CreaseLayout, FingerLayout
from dashcad.geometry.cover import Cover
from dashcad.geometry.memo import exact_key, memoised
from dashcad.geometry.primitives import (
    box,
    cylinder_y,
    cylinder_z,
    difference,
    prism_z,
    resolution,
    rounded_rect,
    segments,
    union,
)
from dashcad.geometry.solid import check


def section(fl: FingerLayout):
    p = fl.p
    return rounded_rect(p.width_mm, p.thickness_mm, p.corner_radius_mm)


def slot_root_radius(fl: FingerLayout, crease: CreaseLayout) -> float:
    return min(fl.p.crease_root_radius_mm, crease.width_mm / 2 - 1e-3)


def crease_slot(fl: FingerLayout, crease: CreaseLayout, z_centre: float) -> Manifold:
    """A palmar slot of the crease's width and depth centred on z_centre (segment frame),
    root rounded."""
    w, r = crease.width_mm, slot_root_radius(fl, crease)
    y_out, y_root = -fl.half_t - 1.0, crease.y_root_mm
    x = fl.half_w + 1.0
    z0, z1 = z_centre - w / 2, z_centre + w / 2
    parts = [box(-x, x, y_out, y_root - r, z0, z1), box(-x, x, y_out, y_root, z0 + r, z1 - r)]
    if r > 1e-6:
        for zc in (z0 + r, z1 - r):
            c = Manifold.cylinder(2 * x, r, **resolution(segments(2 * r))).rotate((0.0, 90.0, 0.0))
            parts.append(c.translate((-x, y_root - r, zc)))
    return union(parts)


def channel_bore(fl: FingerLayout, ch: Channel, z0: float, z1: float) -> Manifold:
    return cylinder_z(fl.p.tendons.channel_diameter_mm, z0, z1, ch.x, ch.y)


def knot_direction(ch: Channel) -> str:
    """Which face a channel's knot hole opens on: the side for the abduction pair (their
    channels run along the side faces' flat middle), the back for the others."""
    return {"lateral_pos": "+x", "lateral_neg": "-x"}.get(ch.name, "+y")


def knot_hole(fl: FingerLayout, ch: Channel, z: float) -> Manifold:
    """Cross-hole from the channel's end to the surface, with a counterbore for the knot."""
    t = fl.p.tendons
    d = knot_direction(ch)
    if d == "+y":
        top = fl.half_t + 1.0
        return union([
            cylinder_y(t.channel_diameter_mm, ch.y, top, ch.x, z),
            cylinder_y(t.knot_diameter_mm, fl.half_t - t.knot_depth_mm, top, ch.x, z),
        ])
    sign = 1.0 if d == "+x" else -1.0
    out = fl.half_w + 1.0
    def bore(dia, x_from):  # along x from |x_from| outward
        c = Manifold.cylinder(out - x_from, dia / 2, **resolution(segments(dia))).rotate((0.0, 90.0, 0.0))
        c = c.translate((x_from, 0.0, 0.0))
        return (c if sign > 0 else c.mirror((1.0, 0.0, 0.0))).translate((0.0, ch.y, z))
    # the counterbore's floor stays a wall clear of the channel it joins (no knife edge)
    floor = max(fl.half_w - t.knot_depth_mm, abs(ch.x) + fl.channel_r + 2 * fl.nozzle_mm)
    return union([bore(t.channel_diameter_mm, abs(ch.x)), bore(t.knot_diameter_mm, floor)])


def relief_groove(fl: FingerLayout, ch: Channel, link: str) -> Manifold | None:
    """Where a channel leaves through the MCP's palmar relief (a plane oblique to it), its
    palmar side opened into a groove as deep as the relief: the bore's exit would leave a
    knife-edge lip there, and a lip would cut the cable as the finger folds. None for a
    channel that leaves through the flat face, or a link without a relief."""
    r_mcp = fl.p.mcp.diameter_mm / 2
    if fl.mcp_relief(link) is None or ch.y > -r_mcp:
        return None
    r, m, out = fl.channel_r, 2 * fl.nozzle_mm, fl.half_t + 1.0
    edge = fl.mcp_relief_edge(link)
    z0, z1 = (edge - m, fl.z_base + 1.0) if link == "base" else (fl.z_mcp_top - fl.z_fwd - 1.0, edge + m)
    return box(ch.x - r, ch.x + r, -out, ch.y, z0, z1)


def channel_cuts(fl: FingerLayout, link: str) -> tuple[tuple[Channel, float, float | None], ...]:
    """The channels inside one link, in its segment frame: (channel, z of the bore's top,
    z of its knot hole or None where the channel runs on into the next link)."""
    start, length, r = fl.link_start(link), fl.length(link), fl.channel_r
    out = []
    for ch in fl.channels:
        anchor = ch.z_anchor - start  # local
        if anchor < -r:
            continue  # this channel ended in an earlier link
        out.append((ch, min(length + 1.0, anchor + r), anchor if anchor <= length else None))
    return tuple(out)


def _channels(fl: FingerLayout, link: str) -> list[Manifold]:
    """The channel pieces inside one link, in its segment frame."""
    cuts = []
    for ch, top, knot in channel_cuts(fl, link):
        cuts.append(channel_bore(fl, ch, -1.0, top))
        if knot is not None:
            cuts.append(knot_hole(fl, ch, knot))
        groove = relief_groove(fl, ch, link)
        if groove is not None:
            cuts.append(groove)
    return cuts


def relieved(fl: FingerLayout, link: str, solid: Manifold) -> Manifold:
    """A piece of the base or the proximal with the MCP's palmar relief cut off (the
    layout's half-space; unchanged without reliefs or for other links)."""
    keep = fl.mcp_relief(link)
    return solid if keep is None else solid.trim_by_plane(*keep)


def link_outer(fl: FingerLayout, link: str) -> Manifold:
    """The link's envelope: everything but the tendon channels, in its segment frame."""
    p, L = fl.p, fl.length(link)
    sec = section(fl)
    d_mcp = p.mcp.diameter_mm
    if link == "base":
        return union([relieved(fl, link, prism_z(sec, 0.0, fl.z_base)), cylinder_z(d_mcp, fl.z_base, L)])
    if link == "knuckle":
        return cylinder_z(d_mcp, 0.0, L)
    if link == "proximal":
        z_cyl = (1.0 - fl.mcp_fwd_at) * p.mcp.height_mm
        body = union([cylinder_z(d_mcp, 0.0, z_cyl), relieved(fl, link, prism_z(sec, z_cyl, L))])
        return difference(body, [crease_slot(fl, fl.pip, L)])
    if link == "middle":
        return difference(prism_z(sec, 0.0, L), [crease_slot(fl, fl.pip, 0.0), crease_slot(fl, fl.dip, L)])
    if link == "distal":
        z_tip = L - p.fingertip.length_mm
        body = union([prism_z(sec, 0.0, z_tip), fingertip(p, z_tip, L)])
        return difference(body, [crease_slot(fl, fl.dip, 0.0)])
    raise ValueError(link)


def envelope_inputs(fl: FingerLayout, link: str) -> Hashable:
    """Everything a link's envelope depends on: the finger's section, MCP, creases and
    tendon settings, the fingertip's for the distal only (not the other phalanges' lengths)
    and its own length."""
    shape = replace(fl.p, proximal_length_mm=0.0, middle_length_mm=0.0, distal_length_mm=0.0)
    tip = None
    if link == "distal":
        tip = fingertips.get(fl.p.fingertip.shape).end
    else:
        shape = replace(shape, fingertip=None)
    creases = tuple(replace(c, z_mm=0.0) for c in fl.creases)
    return exact_key((link, shape, fl.length(link), fl.mcp_fwd_at, creases, fl.nozzle_mm, tip))


def link_inputs(fl: FingerLayout, link: str, cavities: bool = True) -> Hashable:
    """Everything :func:`link_solid` reads: the envelope's inputs, the MCP planes its
    reliefs and grooves are cut from, and its channel cuts in its own frame; not the other
    phalanges' lengths, so a link recurs in every design that has it (a sweep builds each
    distinct phalanx once)."""
    cuts = [(ch.name, ch.x, ch.y, top, knot) for ch, top, knot in channel_cuts(fl, link)] if cavities else []
    return outer_inputs(fl, link), cavities, exact_key(cuts)


def outer_inputs(fl: FingerLayout, link: str) -> Hashable:
    """Everything :func:`link_outer` and :func:`link_cover` read: the envelope's inputs and
    the MCP planes the reliefs are cut from."""
    return envelope_inputs(fl, link), exact_key((fl.z_base, fl.z_side, fl.z_fwd, fl.z_mcp_top))


@memoised(link_inputs, shared=True)
def link_solid(fl: FingerLayout, link: str, cavities: bool = True) -> Manifold:
    """One link in its segment frame; ``cavities=False`` leaves the channels filled (the
    envelope used for collision: internal channels never touch anything)."""
    outer = link_outer(fl, link)
    solid = difference(outer, _channels(fl, link)) if cavities else outer
    return check(f"finger {link}", solid)


@memoised(outer_inputs, shared=True)
def link_envelope(fl: FingerLayout, link: str) -> Manifold:
    """A link without its channels, for its collision mesh only. Shared by every design
    whose link has the same shape (a phalanx of the same length); it must not feed a
    boolean (a solid reused from an earlier design changes a boolean's output bytes),
    which is what :func:`link_solid` with ``cavities=False`` is for."""
    return check(f"finger {link}", link_outer(fl, link))


@memoised(lambda fl, cavities=True: (exact_key(fl), cavities))
def finger(fl: FingerLayout, cavities: bool = True) -> Manifold:
    """The whole printed finger in the finger frame: the union of its links."""
    pieces = [link_solid(fl, link, cavities).translate((0.0, 0.0, fl.link_start(link))) for link in LINKS]
    return check("finger", union(pieces))


# --- the links as convex pieces (collision from construction) ---------------------------

def slot_root(fl: FingerLayout, crease: CreaseLayout, z_centre: float) -> list[tuple[float, float]]:
    """The root of :func:`crease_slot` in the (z, y) plane, wall to wall: its rounded
    corners are the corner cylinders' polygons (vertices every 360/n degrees from the
    cylinder's own start, n = segments(2 r)), so the pieces below meet the slot exactly."""
    r = slot_root_radius(fl, crease)
    z0, z1, y_root = z_centre - crease.width_mm / 2, z_centre + crease.width_mm / 2, crease.y_root_mm
    if r <= 1e-6:
        return [(z0, y_root), (z1, y_root)]
    n = segments(2 * r)
    quarter = [360.0 * k / n for k in range(n // 4 + 1)]
    near = [(z0 + r - r * math.cos(math.radians(a)), y_root - r + r * math.sin(math.radians(a))) for a in quarter]
    far = [(z1 - r - r * math.cos(math.radians(90.0 + a)), y_root - r + r * math.sin(math.radians(90.0 + a)))
           for a in quarter]
    return near + far


def creased_prism(fl: FingerLayout, za: float, zb: float,
                  slots: list[tuple[CreaseLayout, float]]) -> list[tuple[str, Manifold]]:
    """The section prism from za to zb less the crease slots centred at the given z, as
    convex pieces: whole prisms between slots and, over a slot, the prism above each edge
    of its root (the slot runs through the whole width, so above its root is all there is)."""
    sec = section(fl)
    out: list[tuple[str, Manifold]] = []
    z = za
    for crease, zc in sorted(slots, key=lambda s: s[1]):
        root = slot_root(fl, crease, zc)
        if root[0][0] - z > 1e-9 and z < zb:
            out.append((f"prism {z:.2f}-{min(root[0][0], zb):.2f}", prism_z(sec, z, min(root[0][0], zb))))
        for k, ((z0, y0), (z1, y1)) in enumerate(zip(root[:-1], root[1:], strict=True)):
            lo, hi = max(z0, za), min(z1, zb)
            if hi - lo <= 1e-9:
                continue
            ny, nz = z1 - z0, -(y1 - y0)  # normal toward the material (+y side of the edge)
            norm = math.hypot(ny, nz)
            ny, nz = ny / norm, nz / norm
            piece = prism_z(sec, lo, hi).trim_by_plane((0.0, ny, nz), ny * y0 + nz * z0)
            out.append((f"{crease.name} root {k}", piece))
        z = max(z, min(root[-1][0], zb))
    if zb - z > 1e-9:
        out.append((f"prism {z:.2f}-{zb:.2f}", prism_z(sec, z, zb)))
    return out


def mcp_flexure(diameter_mm: float, z0: float, z1: float) -> Cover:
    """A link's piece of the MCP cylinder: base, knuckle and proximal each hold a piece of
    the one printed cylinder that bends at the MCP, so the pieces are flexures of the
    finger's group: bent, they overlap where the printed cylinder compresses, so they do not
    collide with each other or with the knuckle and proximal pieces, only with the rest."""
    return Cover.of([("mcp cylinder", cylinder_z(diameter_mm, z0, z1))], flexure="*")


@memoised(outer_inputs, shared=True)
def link_cover(fl: FingerLayout, link: str) -> Cover:
    """Convex pieces whose union is :func:`link_outer` (the envelope the collision stands
    for), from the same primitives: the MCP cylinder, the section prism split at the crease
    slots' root edges, and the fingertip's hulls."""
    p, L = fl.p, fl.length(link)
    d_mcp = p.mcp.diameter_mm
    if link == "base":
        return (Cover.of([("base prism", relieved(fl, link, prism_z(section(fl), 0.0, fl.z_base)))])
                + mcp_flexure(d_mcp, fl.z_base, L))
    if link == "knuckle":
        return mcp_flexure(d_mcp, 0.0, L)
    if link == "proximal":
        z_cyl = (1.0 - fl.mcp_fwd_at) * p.mcp.height_mm
        pieces = [(name, relieved(fl, link, pc)) for name, pc in creased_prism(fl, z_cyl, L, [(fl.pip, L)])]
        return mcp_flexure(d_mcp, 0.0, z_cyl) + Cover.of(pieces)
    if link == "middle":
        return Cover.of(creased_prism(fl, 0.0, L, [(fl.pip, 0.0), (fl.dip, L)]))
    if link == "distal":
        z_tip = L - p.fingertip.length_mm
        tip = [(f"fingertip {k}", s) for k, s in enumerate(fingertip_pieces(p, z_tip, L))]
        return Cover.of(creased_prism(fl, 0.0, z_tip, [(fl.dip, 0.0)]) + tip)
    raise ValueError(link)
