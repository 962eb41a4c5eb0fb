"""Self-penetration over a 5^4 joint grid per finger (issue 10), measured on the built
MJCF with every contact enabled (dashcad/families/hand/selfcollision.py), on every shipped
design. The pairs the simulator lets pass must stay within 1 mm; the MCP cylinder's pieces,
which the contact bits let overlap, within the cylinder's radius. Before the cylinder's
pieces became flexure geoms, the palm-proximal excludes let v7's thumb proximal 19 mm into
the palm."""

from __future__ import annotations

import mujoco
import pytest
from conftest import SHIPPED_HAND_DESIGNS, sim_build

from dashcad.families.hand.selfcollision import FINGERS, all_pairs_model, contacts, self_penetration


def _mjcf(name: str, sim_root):
    return sim_build(name, sim_root) / f"sim/dash_{name}.xml"


@pytest.fixture(scope="module")
def v7_report(sim_root):
    return self_penetration(_mjcf("v7", sim_root))


@pytest.fixture(scope="module", params=SHIPPED_HAND_DESIGNS)
def report(request, sim_root):
    return self_penetration(_mjcf(request.param, sim_root))


def test_nothing_the_simulator_collides_touches_at_rest(sim_root):
    m, _, sim_free = all_pairs_model(_mjcf("v7", sim_root))
    d = mujoco.MjData(m)
    mujoco.mj_resetData(m, d)
    touching = [pair for pair in contacts(m, d) if not sim_free(*pair)]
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
