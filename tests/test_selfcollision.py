"""Self-penetration over a 5^4 joint grid per finger (issue 10), measured on the built
MJCF with every contact pair enabled (no excludes, no parent filter), the other fingers
at rest.

Pairs fall in three classes: those that touch at rest (links meeting at a joint plane:
exempt), those the simulator collides (a penetration on the grid is a pose contact
forbids, reported), and those the simulator lets pass (excluded, but not touching at
rest): these must not pass through each other. Measured on v7: the explicit palm-proximal
excludes let the thumb's proximal phalanx 19 mm into the palm (its own base, at mcp_side
-24 and mcp_fwd -61 deg: the faces' corners, past where either axis alone would close) and
every finger's 3.8 mm at full side and full flexion; the pairs the simulator collides reach
26 mm on the grid (thumb middle into the palm, neighbouring fingers swung into each other),
which contact prevents."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest
from conftest import SHIPPED_HAND_DESIGNS, sim_build

FINGERS = ("th", "if", "mf", "rf")
FAMS = ("mcp_side", "mcp_fwd", "pip", "dip")
TOUCH_MM = 0.05


def _all_pairs_model(folder, name: str):
    """The built model with every contact enabled (no excludes, no parent filter, every
    collision geom type 1 / affinity 1), its flexure geoms, and why the built model lets a
    geom pair pass (:func:`sim_free`)."""
    path = str(folder / f"sim/dash_{name}.xml")
    built = mujoco.MjModel.from_xml_path(path)
    spec = mujoco.MjSpec.from_file(path)
    excluded = {tuple(sorted((e.bodyname1, e.bodyname2))) for e in spec.excludes}
    for e in list(spec.excludes):
        spec.delete(e)
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    for g in spec.geoms:
        if g.contype or g.conaffinity:
            g.contype, g.conaffinity = 1, 1
    flex = [g.name for g in spec.geoms if g.classname.name == "flexure"]
    m = spec.compile()
    assert m.ngeom == built.ngeom

    def sim_free(g1: int, g2: int) -> str:
        """Why the built model lets the pair pass ("body": excluded or parent and child,
        "bits": disjoint contact bits), or "" where it collides them."""
        b1, b2 = built.geom_bodyid[g1], built.geom_bodyid[g2]
        if built.body_parentid[b1] == b2 or built.body_parentid[b2] == b1:
            return "body"
        if tuple(sorted((built.body(b1).name, built.body(b2).name))) in excluded:
            return "body"
        collide = (built.geom_contype[g1] & built.geom_conaffinity[g2] or
                   built.geom_contype[g2] & built.geom_conaffinity[g1])
        return "" if collide else "bits"
    return m, [m.geom(n).id for n in flex], sim_free


def _contacts(m, d) -> dict[tuple[int, int], float]:
    """Geom pairs in contact and their distance (mm, negative: penetration)."""
    mujoco.mj_forward(m, d)
    out: dict[tuple[int, int], float] = {}
    for c in d.contact[:d.ncon]:
        pair = tuple(sorted((int(c.geom1), int(c.geom2))))
        out[pair] = min(out.get(pair, 0.0), c.dist * 1000.0)
    return out


def _touching_at_rest(m, d) -> set[tuple[int, int]]:
    """Body pairs that touch at rest: links meeting at a joint plane."""
    mujoco.mj_resetData(m, d)
    mujoco.mj_forward(m, d)
    ft = np.zeros(6)
    geoms: dict[int, list[int]] = {}
    for g in range(m.ngeom):
        if m.geom_contype[g] or m.geom_conaffinity[g]:
            geoms.setdefault(int(m.geom_bodyid[g]), []).append(g)
    return {(a, b) for a, b in itertools.combinations(sorted(geoms), 2)
            if any(mujoco.mj_geomDistance(m, d, x, y, 1.0, ft) * 1000.0 <= TOUCH_MM
                   for x in geoms[a] for y in geoms[b])}


def self_penetration(folder, name: str, n: int = 5) -> dict:
    """Per finger: the worst penetration (mm, positive) and where, of the pairs the
    simulator lets pass ("passes": excluded bodies, parent and child), of the MCP
    cylinder's pieces against each other and the links they join ("compresses": the
    contact bits let them overlap, as the printed cylinder compresses when it bends), and
    of the pairs the simulator collides ("collides"). Body pairs touching at rest are out."""
    m, flex, sim_free = _all_pairs_model(folder, name)
    d = mujoco.MjData(m)
    rest = _touching_at_rest(m, d)
    flex = set(flex)
    report = {}
    for f in FINGERS:
        js = [m.joint(f"{f}_{j}").id for j in FAMS]
        worst = {k: (0.0, None, None) for k in ("passes", "compresses", "collides")}
        for q in itertools.product(*[np.linspace(*m.jnt_range[j], n) for j in js]):
            mujoco.mj_resetData(m, d)
            for j, v in zip(js, q, strict=True):
                d.qpos[m.jnt_qposadr[j]] = v
            for pair, dist in _contacts(m, d).items():
                if tuple(sorted(int(m.geom_bodyid[g]) for g in pair)) in rest:
                    continue
                why = sim_free(*pair)
                cls = "collides" if not why else "compresses" if why == "bits" and flex & set(pair) else "passes"
                if -dist > worst[cls][0]:
                    worst[cls] = (-dist, (m.geom(pair[0]).name, m.geom(pair[1]).name), tuple(np.degrees(q).round(1)))
        report[f] = worst
    return report


@pytest.fixture(scope="module")
def v7_report(sim_root):
    return self_penetration(sim_build("v7", sim_root), "v7")


@pytest.fixture(scope="module", params=SHIPPED_HAND_DESIGNS)
def report(request, sim_root):
    name = request.param
    return self_penetration(sim_build(name, sim_root), name)


def test_nothing_the_simulator_collides_touches_at_rest(sim_root):
    folder = sim_build("v7", sim_root)
    m, _, sim_free = _all_pairs_model(folder, "v7")
    d = mujoco.MjData(m)
    mujoco.mj_resetData(m, d)
    touching = [pair for pair in _contacts(m, d) if not sim_free(*pair)]
    assert not touching, [(m.geom(a).name, m.geom(b).name) for a, b in touching]


def test_palm_and_proximal_collide_except_through_the_mcp_cylinder(sim_root):
    """No palm-proximal exclude: the MCP cylinder's pieces (base, knuckle, proximal) are
    flexure geoms that touch neither each other nor the knuckle's and proximal's rigid
    pieces, and touch everything else (the world, the palm, the finger's own middle and
    distal folding back); the palm's and the proximal's rigid pieces collide."""
    path = str(sim_build("v7", sim_root) / "sim/dash_v7.xml")
    m, spec = mujoco.MjModel.from_xml_path(path), mujoco.MjSpec.from_file(path)
    assert not [e for e in spec.excludes if {e.bodyname1, e.bodyname2} == {"palm", "if_proximal"}]
    flex = {g.name for g in spec.geoms if g.classname.name == "flexure"}
    assert sum(n.startswith("palm_collision") for n in flex) == len(FINGERS)

    def collide(a: str, b: str) -> bool:
        x, y = m.geom(a).id, m.geom(b).id
        return bool(m.geom_contype[x] & m.geom_conaffinity[y] or m.geom_contype[y] & m.geom_conaffinity[x])
    for f in FINGERS:
        knuckle, stub = f"{f}_knuckle_collision_0", f"{f}_proximal_collision_0"
        assert {knuckle, stub} <= flex and f"{f}_proximal_collision_1" not in flex
        assert not collide(knuckle, stub) and not collide(stub, f"{f}_proximal_collision_1")
        assert collide(stub, f"{f}_distal_collision_0") and collide(stub, "palm_collision_0")
        assert collide("palm_collision_0", f"{f}_proximal_collision_1")  # the rigid pieces
    bases = sorted(n for n in flex if n.startswith("palm"))
    # each base's cylinder piece keeps out of its own proximal's prisms only
    assert sum(collide(n, "if_proximal_collision_1") for n in bases) == len(FINGERS) - 1


def test_the_grid_is_measured_for_every_finger(v7_report):
    assert set(v7_report) == set(FINGERS)
    # neighbouring fingers swung into each other: contact forbids it, the grid sees it
    assert v7_report["if"]["collides"][0] > 1.0 and "mf_proximal" in " ".join(v7_report["if"]["collides"][1])


def test_no_pair_the_simulator_lets_pass_penetrates_more_than_1mm(report):
    worst = max(r["passes"][0] for r in report.values())
    assert worst <= 1.0, {f: r["passes"] for f, r in report.items()}


def test_the_mcp_cylinder_compresses_by_less_than_its_radius(report, request):
    """The pairs the contact bits let overlap are the bent cylinder's pieces: their overlap
    must stay a compression of the cylinder (under its radius), not a pass-through."""
    from conftest import design
    name = request.node.callspec.params["report"]
    radius = design(name).params.finger.mcp.diameter_mm / 2
    worst = max(r["compresses"][0] for r in report.values())
    assert 0.0 < worst <= radius, {f: r["compresses"] for f, r in report.items()}
