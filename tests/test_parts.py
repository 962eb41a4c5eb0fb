"""Part geometry against closed-form values and the parameters that should shape it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import HAND_DESIGNS, design, hand_parts_of

from dashcad.families.hand.layout.finger import LINKS, finger_layout
from dashcad.families.hand.parts.finger import link_solid
from dashcad.geometry.identity import solid_hash
from dashcad.geometry.primitives import rounded_rect, segments
from dashcad.geometry.solid import arrays


def ngon_area(d: float) -> float:
    n = segments(d)
    return n / 2 * (d / 2) ** 2 * math.sin(2 * math.pi / n)


def layout(name):
    p = design(name).params
    return finger_layout(p)


@pytest.mark.parametrize("name", HAND_DESIGNS)
def test_mcp_cylinder_volume_is_closed_form(name):
    fl = layout(name)
    knuckle = link_solid(fl, "knuckle")
    expected = ngon_area(fl.p.mcp.diameter_mm) * fl.length("knuckle")
    assert knuckle.volume() == pytest.approx(expected, rel=1e-9)
    # and within a percent of the true (round) cylinder
    true = math.pi * (fl.p.mcp.diameter_mm / 2) ** 2 * fl.length("knuckle")
    assert knuckle.volume() == pytest.approx(true, rel=1e-2)


@pytest.mark.parametrize("name", HAND_DESIGNS)
def test_base_volume_is_closed_form(name):
    """Without the palmar relief: the section prism less four channels, plus the MCP stub."""
    fl = finger_layout(without_relief(design(name).params))
    f = fl.p
    r_mcp = f.mcp.diameter_mm / 2
    assert all(math.hypot(c.x, c.y) > r_mcp + fl.channel_r for c in fl.channels)
    sec = rounded_rect(f.width_mm, f.thickness_mm, f.corner_radius_mm).area()
    expected = (sec - 4 * ngon_area(f.tendons.channel_diameter_mm)) * fl.z_base \
        + ngon_area(f.mcp.diameter_mm) * (fl.length("base") - fl.z_base)
    assert link_solid(fl, "base").volume() == pytest.approx(expected, rel=1e-9)


def without_relief(p):
    return replace(p, finger=replace(p.finger, mcp=replace(p.finger.mcp, palmar_relief=False)))


def relief_wedge_mm3(W: float, e: float, rc: float, r: float, rise: float) -> float:
    """The material a palmar relief takes off a rounded-rectangle prism: over the strip
    r < u < e (u the palmar distance from the axis) the plane is rise (u - r) / r deep;
    the two rounded corners (radius rc, centred at u = e - rc) hold no material."""
    A, t0 = e - rc - r, max(0.0, r - (e - rc))

    def corner(t):  # antiderivative of (A + t)(rc - sqrt(rc^2 - t^2))
        root = math.sqrt(max(rc * rc - t * t, 0.0))
        return rc * (A * t + t * t / 2) - A * (t * root + rc * rc * math.asin(t / rc)) / 2 + root ** 3 / 3
    return rise / r * (W * (e - r) ** 2 / 2 - 2 * (corner(rc) - corner(t0)))


@pytest.mark.parametrize("name", HAND_DESIGNS)
@pytest.mark.parametrize("link", ["base", "proximal"])
def test_the_palmar_relief_takes_off_its_closed_form_wedge(name, link):
    """The relief's plane runs through the mcp_fwd axis and the cylinder's palmar line on
    the face, so it cuts s (u - r) / r deep (s: the axis's distance to the face)."""
    p = design(name).params
    fl, flat = finger_layout(p), finger_layout(without_relief(p))
    f = fl.p
    s = fl.z_fwd - fl.z_base if link == "base" else fl.z_mcp_top - fl.z_fwd
    cut = link_solid(flat, link, cavities=False).volume() - link_solid(fl, link, cavities=False).volume()
    expected = relief_wedge_mm3(f.width_mm, fl.half_t, f.corner_radius_mm, f.mcp.diameter_mm / 2, s)
    assert cut == pytest.approx(expected, rel=2e-3)
    closing = math.degrees(math.atan((fl.z_fwd - fl.z_base) / (f.mcp.diameter_mm / 2))
                           + math.atan((fl.z_mcp_top - fl.z_fwd) / (f.mcp.diameter_mm / 2)))
    assert fl.mcp_fwd_closing_deg == pytest.approx(closing, abs=1e-9)


@pytest.mark.parametrize("name", HAND_DESIGNS)
def test_middle_phalanx_with_both_creases(name):
    fl = layout(name)
    f = fl.p
    W, L, rc, r = f.width_mm, f.middle_length_mm, f.corner_radius_mm, f.crease_root_radius_mm
    wp, wd = f.pip_crease.width_mm, f.dip_crease.width_mm
    assert f.pip_crease.depth_mm == f.dip_crease.depth_mm
    d = f.pip_crease.depth_mm
    a_sec = W * f.thickness_mm - 4 * (1 - math.pi / 4) * rc ** 2
    a_below = W * d - 2 * (1 - math.pi / 4) * rc ** 2
    a_ch = math.pi * fl.channel_r ** 2
    expected = a_sec * L - (wp + wd) / 2 * a_below + 2 * (1 - math.pi / 4) * r ** 2 * W - a_ch * (L - (wp + wd) / 2)
    assert link_solid(fl, "middle").volume() == pytest.approx(expected, rel=3e-3)


@pytest.mark.parametrize("name", HAND_DESIGNS)
def test_finger_is_the_union_of_its_links(name):
    fl = layout(name)
    finger = hand_parts_of(name)["finger"].solid
    assert finger.volume() == pytest.approx(sum(link_solid(fl, k).volume() for k in LINKS), rel=1e-9)
    # Table 5.3: finger length = top of the MCP joint to the fingertip = the phalanges
    f = fl.p
    assert fl.length_mm == pytest.approx(f.proximal_length_mm + f.middle_length_mm + f.distal_length_mm)
    assert finger.bounding_box()[5] == pytest.approx(fl.z_end)


@pytest.mark.parametrize("name", HAND_DESIGNS)
def test_fingertip_point_is_on_the_tip(name):
    fl = layout(name)
    v, _ = arrays(hand_parts_of(name)["finger"].solid)
    end = v[v[:, 2] > fl.z_end - 1e-6]
    centre = (end.min(axis=0) + end.max(axis=0)) / 2
    assert np.linalg.norm(centre - fl.tip_point) < 0.5


def test_reference_finger_length_matches_table_5_3():
    for name in ("v2", "v3", "v4", "v5"):
        assert layout(name).length_mm == design(name).params.reference.finger_length_mm == 100
    # v1: Table 9.1's phalanges (45 + 20 + 30) against Table 5.3's 90; documented choice
    assert layout("v1").length_mm == 95 and design("v1").params.reference.finger_length_mm == 90


def _hashes(params):
    from dashcad.families.hand.parts import hand_parts
    return {k: solid_hash(v.solid) for k, v in hand_parts(params).items()}


def _with(name, **changes):
    """v-design params with dotted-path changes, validated like a file would be."""
    from dashcad.families import REGISTRY
    from dashcad.params import validate
    from dashcad.params.resolve import Resolved
    d = design(name)
    data = {k: v for k, v in d.resolved.data.items()}
    import copy
    data = copy.deepcopy(data)
    for path, value in changes.items():
        node = data
        keys = path.split("__")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return validate(Resolved(data, d.resolved.origins, d.resolved.chain), name, REGISTRY)[1]


ALL_PARTS = {"finger", "palm", "top_plate", "motor_housing", "arm_mount", "pulley"}


@pytest.mark.parametrize("change, parts", [
    ({"finger__dip_crease__width_mm": 12.0}, {"finger"}),
    ({"finger__fingertip__thickness_mm": 9.5}, {"finger"}),
    ({"finger__mcp__diameter_mm": 9.0}, {"finger"}),
    ({"fingers__if__position_mm": [30, 84]}, {"palm", "top_plate"}),
    ({"fingers__rf__orientation_deg": -4.0}, {"palm", "top_plate"}),
    ({"thumb__angle_deg": 10.0}, {"palm", "top_plate", "motor_housing", "arm_mount"}),
    ({"rigid__pulley__flange_diameter_mm": 17.0}, {"pulley"}),
    ({"rigid__arm_mount__flange_pcd_mm": 48.0}, {"arm_mount"}),
])
def test_one_parameter_changes_only_its_parts(change, parts):
    base = _hashes(design("v7").params)
    new = _hashes(_with("v7", **change))
    changed = {k for k in ALL_PARTS if base[k] != new[k]}
    assert changed == parts


def test_versions_differ_as_the_tables_say():
    parts = {n: hand_parts_of(n) for n in ("v1", "v2", "v3", "v4", "v5", "v7")}
    size = {n: np.ptp(arrays(parts[n]["palm"].solid)[0], axis=0) for n in parts}
    assert size["v1"][0] > size["v2"][0] and size["v1"][1] > size["v2"][1]  # v1's larger palm
    knuckle = {n: link_solid(layout(n), "knuckle").volume() / layout(n).length("knuckle") for n in parts}
    assert knuckle["v4"] > knuckle["v5"] > knuckle["v3"]  # v4's thicker MCP
    for n, thin in (("v3", True), ("v2", False)):  # v3's wedge: a thin end edge
        x0, y0, x1, y1 = parts[n]["finger"].solid.slice(layout(n).z_end - 0.5).bounds()
        assert bool(y1 - y0 < 2.5) is thin
    mid = {n: link_solid(layout(n), "middle").volume() for n in ("v4", "v5")}
    assert mid["v5"] < mid["v4"]  # v5's wider DIP crease removes more
    from dashcad.families.hand.layout.palm import palm_layout
    th = {n: palm_layout(design(n).params).T_palm_finger["th"][:3, 3] for n in ("v5", "v7")}
    assert abs(th["v7"][0]) < 1e-9 and th["v5"][0] > 20  # v7's centred thumb
