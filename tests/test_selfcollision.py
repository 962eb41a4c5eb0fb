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
from conftest import sim_build

FINGERS = ("th", "if", "mf", "rf")
FAMS = ("mcp_side", "mcp_fwd", "pip", "dip")
TOUCH_MM = 0.05


def _all_pairs_model(folder, name: str):
    spec = mujoco.MjSpec.from_file(str(folder / f"sim/dash_{name}.xml"))
    excluded = {tuple(sorted((e.bodyname1, e.bodyname2))) for e in spec.excludes}
    for e in list(spec.excludes):
        spec.delete(e)
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    m = spec.compile()
    parent = {tuple(sorted((m.body(b).name, m.body(m.body_parentid[b]).name))) for b in range(1, m.nbody)}
    return m, excluded | parent


def _penetration(m, d) -> dict[tuple[str, str], float]:
    mujoco.mj_forward(m, d)
    out: dict[tuple[str, str], float] = {}
    for c in d.contact[:d.ncon]:
        pair = tuple(sorted((m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name)))
        out[pair] = min(out.get(pair, 0.0), c.dist * 1000.0)
    return out


def _touching_at_rest(m, d, pairs) -> set:
    mujoco.mj_resetData(m, d)
    mujoco.mj_forward(m, d)
    ft = np.zeros(6)
    geoms = {}
    for g in range(m.ngeom):
        if m.geom_contype[g] or m.geom_conaffinity[g]:
            geoms.setdefault(m.body(m.geom_bodyid[g]).name, []).append(g)
    out = set()
    for a, b in pairs:
        if a in geoms and b in geoms:
            gap = min(mujoco.mj_geomDistance(m, d, x, y, 1.0, ft) for x in geoms[a] for y in geoms[b]) * 1000.0
            if gap <= TOUCH_MM:
                out.add((a, b))
    return out


def self_penetration(folder, name: str, n: int = 5) -> dict:
    """Per finger: the worst penetration (mm, positive) and where, of the pairs the
    simulator lets pass and of the pairs it collides."""
    m, sim_free = _all_pairs_model(folder, name)
    d = mujoco.MjData(m)
    rest = _touching_at_rest(m, d, sim_free)
    report = {}
    for f in FINGERS:
        js = [m.joint(f"{f}_{j}").id for j in FAMS]
        worst = {"passes": (0.0, None, None), "collides": (0.0, None, None)}
        for q in itertools.product(*[np.linspace(*m.jnt_range[j], n) for j in js]):
            mujoco.mj_resetData(m, d)
            for j, v in zip(js, q, strict=True):
                d.qpos[m.jnt_qposadr[j]] = v
            for pair, dist in _penetration(m, d).items():
                if pair in rest:
                    continue
                cls = "passes" if pair in sim_free else "collides"
                if -dist > worst[cls][0]:
                    worst[cls] = (-dist, pair, tuple(np.degrees(q).round(1)))
        report[f] = worst
    return report


@pytest.fixture(scope="module")
def v7_report(sim_root):
    return self_penetration(sim_build("v7", sim_root), "v7")


def test_nothing_the_simulator_collides_touches_at_rest(sim_root):
    folder = sim_build("v7", sim_root)
    m, sim_free = _all_pairs_model(folder, "v7")
    d = mujoco.MjData(m)
    mujoco.mj_resetData(m, d)
    pen = _penetration(m, d)
    assert all(pair in sim_free for pair in pen), sorted(p for p in pen if p not in sim_free)


def test_the_grid_is_measured_for_every_finger(v7_report):
    assert set(v7_report) == set(FINGERS)
    # neighbouring fingers swung into each other: contact forbids it, the grid sees it
    assert v7_report["if"]["collides"][0] > 1.0 and "mf_proximal" in v7_report["if"]["collides"][1]


@pytest.mark.xfail(strict=True, reason="issue 10: the palm-proximal excludes let the thumb 19 mm into the palm; "
                                       "without them the MCP stop's contact holds the poses short (up to 15 deg)")
def test_no_pair_the_simulator_lets_pass_penetrates_more_than_1mm(v7_report):
    worst = max(r["passes"][0] for r in v7_report.values())
    assert worst <= 1.0, {f: r["passes"] for f, r in v7_report.items()}
