"""Finger layout in the finger frame (mm): origin at the centre of the base's bottom face,
z toward the tip, y dorsal (the finger curls toward -y), x = y cross z.

Along z: base [0, z_base] (the socket depth, then the standoff above the socket rim), MCP
cylinder [z_base, z_mcp_top] with the mcp_side and mcp_fwd axes inside it, proximal
[z_mcp_top, z_pip], middle [z_pip, z_dip], distal [z_dip, z_end], the last
``fingertip.length_mm`` of which is the shaped tip. Creases are palmar slots centred on
z_pip and z_dip; their hinge axis runs along x through the middle of the web left between
the slot root and the back of the finger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dashcad.families.hand import fingertips
from dashcad.families.hand.schema import Finger
from dashcad.model import physics

# link names of one finger, base to tip; "base" is the part that stays in the palm socket
LINKS = ("base", "knuckle", "proximal", "middle", "distal")


@dataclass(frozen=True)
class Channel:
    """A straight tendon channel along z at (x, y), from below the base to its anchor."""

    name: str
    tendon: int  # 0 abduction pair, 1 MCP flexion, 2 curl
    x: float
    y: float
    z_anchor: float  # centre of the knot cross-hole


@dataclass(frozen=True)
class CreaseLayout:
    """A crease (palmar slot) and the hinge it leaves, in the finger frame: the one owner
    of every number derived from a crease (rules, parts and the model read these)."""

    name: str  # "pip" or "dip"
    width_mm: float  # along the finger, at the palmar surface
    depth_mm: float  # from the palmar surface toward the back
    z_mm: float  # centre of the slot along the finger
    y_root_mm: float  # y of the slot's root
    web_mm: float  # the hinge web left between the root and the back
    y_hinge_mm: float  # the hinge axis: the middle of the web
    finger_thickness_mm: float

    @property
    def closing_deg(self) -> float:
        """The angle at which the slot's faces meet: 2 atan(w / (d + T))."""
        return physics.crease_range_deg(self.width_mm, self.depth_mm, self.finger_thickness_mm)


def crease_layout(name: str, c, z_mm: float, thickness_mm: float) -> CreaseLayout:
    y_root = -thickness_mm / 2 + c.depth_mm
    return CreaseLayout(name, c.width_mm, c.depth_mm, z_mm, y_root, thickness_mm - c.depth_mm,
                        (y_root + thickness_mm / 2) / 2, thickness_mm)


@dataclass(frozen=True)
class FingerLayout:
    p: Finger
    z_base: float
    z_side: float
    z_fwd: float
    z_mcp_top: float
    z_pip: float
    z_dip: float
    z_tip0: float
    z_end: float
    pip: CreaseLayout
    dip: CreaseLayout
    channels: tuple[Channel, ...]
    lengths: tuple[float, ...]  # per link, in LINKS order
    mcp_fwd_at: float
    nozzle_mm: float  # the walls the layout keeps (knot pockets) are at least this thick

    def length(self, link: str) -> float:
        return self.lengths[LINKS.index(link)]

    def link_start(self, link: str) -> float:
        """z of a link's start plane in the finger frame (cumulative, exact)."""
        return {"base": 0.0, "knuckle": self.z_side, "proximal": self.z_fwd,
                "middle": self.z_pip, "distal": self.z_dip}[link]

    @property
    def half_w(self) -> float:
        return self.p.width_mm / 2

    @property
    def half_t(self) -> float:
        return self.p.thickness_mm / 2

    @property
    def channel_r(self) -> float:
        return self.p.tendons.channel_diameter_mm / 2

    @property
    def length_mm(self) -> float:
        """Finger length as Table 5.3 defines it: top of the MCP joint to the fingertip."""
        return self.z_end - self.z_mcp_top

    def link_origin(self, link: str) -> np.ndarray:
        """Origin of a link's frame in the finger frame: its proximal joint axis point."""
        return np.array({
            "base": (0.0, 0.0, 0.0),
            "knuckle": (0.0, 0.0, self.z_side),
            "proximal": (0.0, 0.0, self.z_fwd),
            "middle": (0.0, self.pip.y_hinge_mm, self.z_pip),
            "distal": (0.0, self.dip.y_hinge_mm, self.z_dip),
        }[link])

    @property
    def tip_point(self) -> np.ndarray:
        """The fingertip in the finger frame: the centre of the tip's far end."""
        y = self.half_t - fingertips.get(self.p.fingertip.shape).end_thickness(self.p) / 2
        return np.array([0.0, y, self.z_end])

    @property
    def creases(self) -> tuple[CreaseLayout, CreaseLayout]:
        return self.pip, self.dip

    def mcp_relief(self, link: str) -> tuple[tuple[float, float, float], float] | None:
        """The half-space n . x >= c (segment frame, unit n) that the face beside the MCP
        keeps when the MCP has palmar reliefs: bounded by the plane through the mcp_fwd
        axis and the cylinder's palmar line on that face (the base's top, the proximal's
        bottom). None for other links or without reliefs."""
        if not self.p.mcp.palmar_relief or link not in ("base", "proximal"):
            return None
        r = self.p.mcp.diameter_mm / 2
        z_axis, z_face = (self.z_fwd, self.z_base) if link == "base" else (0.0, self.z_mcp_top - self.z_fwd)
        g = (z_axis - z_face) / r  # the plane: z - g y = z_axis
        sign = -1.0 if link == "base" else 1.0  # the base keeps what lies below it, the proximal above
        norm = math.hypot(g, 1.0)
        return (0.0, -sign * g / norm, sign / norm), sign * z_axis / norm

    def mcp_relief_edge(self, link: str) -> float:
        """z (segment frame) where the relief of ``link`` (base or proximal) meets the
        palmar surface: its lowest point on the base, its highest on the proximal."""
        r = self.p.mcp.diameter_mm / 2
        if link == "base":
            return self.z_fwd - (self.z_fwd - self.z_base) * self.half_t / r
        return (self.z_mcp_top - self.z_fwd) * self.half_t / r

    @property
    def mcp_square_faces_deg(self) -> float:
        """Where the MCP's square faces meet, 2 atan(h / T): the extension limit, and the
        flexion limit without reliefs."""
        return physics.mcp_range_deg(self.p.mcp.height_mm, self.half_t)

    @property
    def mcp_fwd_closing_deg(self) -> float:
        """Flexion at which the MCP's faces meet: the reliefs' planes (both through the
        axis) or, without reliefs, the faces' palmar edges."""
        m = self.p.mcp
        if m.palmar_relief:
            return physics.relief_range_deg(self.z_fwd - self.z_base, self.z_mcp_top - self.z_fwd, m.diameter_mm / 2)
        return self.mcp_square_faces_deg


def link_lengths(p: Finger, mcp_side_at: float, mcp_fwd_at: float) -> dict[str, float]:
    """Length of every link along the finger, from its own start plane.

    Absolute positions are cumulative sums of these, so a link built in its own frame and
    moved to its place meets its neighbour exactly (bit for bit) at the joint plane."""
    h = p.mcp.height_mm
    return {
        "base": p.base_height_mm + p.base_standoff_mm + mcp_side_at * h,
        "knuckle": (mcp_fwd_at - mcp_side_at) * h,
        "proximal": (1.0 - mcp_fwd_at) * h + p.proximal_length_mm,
        "middle": p.middle_length_mm,
        "distal": p.distal_length_mm,
    }


def finger_layout(hand) -> FingerLayout:
    """The finger layout of a hand design (``HandParams``)."""
    p, mcp_side_at, mcp_fwd_at = hand.finger, hand.sim.mcp_side_at, hand.sim.mcp_fwd_at
    ll = link_lengths(p, mcp_side_at, mcp_fwd_at)
    z_side = ll["base"]
    z_fwd = z_side + ll["knuckle"]
    z_pip = z_fwd + ll["proximal"]
    z_dip = z_pip + ll["middle"]
    z_end = z_dip + ll["distal"]
    z_mcp_top = z_fwd + (1.0 - mcp_fwd_at) * p.mcp.height_mm
    t = p.tendons
    channels = (
        Channel("lateral_pos", 0, +t.lateral_offset_mm, 0.0, z_mcp_top + t.lateral_anchor_mm),
        Channel("lateral_neg", 0, -t.lateral_offset_mm, 0.0, z_mcp_top + t.lateral_anchor_mm),
        Channel("flexion", 1, t.flexion_lateral_mm, -t.flexion_offset_mm, z_mcp_top + t.flexion_anchor_mm),
        Channel("curl", 2, t.curl_lateral_mm, -t.curl_offset_mm, z_dip + t.curl_anchor_mm),
    )
    return FingerLayout(
        p=p,
        z_base=p.base_height_mm + p.base_standoff_mm,
        z_side=z_side,
        z_fwd=z_fwd,
        z_mcp_top=z_mcp_top,
        z_pip=z_pip,
        z_dip=z_dip,
        z_tip0=z_end - p.fingertip.length_mm,
        z_end=z_end,
        pip=crease_layout("pip", p.pip_crease, z_pip, p.thickness_mm),
        dip=crease_layout("dip", p.dip_crease, z_dip, p.thickness_mm),
        channels=channels,
        lengths=tuple(ll[k] for k in LINKS),
        mcp_fwd_at=mcp_fwd_at,
        nozzle_mm=hand.print.nozzle_mm,
    )


def rounded_rect_clearance(x: float, y: float, half_w: float, half_t: float, rc: float) -> float:
    """Distance from an interior point to the boundary of a rounded rectangle."""
    dx, dy = half_w - abs(x), half_t - abs(y)
    cx, cy = half_w - rc, half_t - rc
    if abs(x) > cx and abs(y) > cy:
        return rc - math.hypot(abs(x) - cx, abs(y) - cy)
    return min(dx, dy)
