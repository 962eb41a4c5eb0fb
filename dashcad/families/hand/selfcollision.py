"""Self-penetration of a built hand over a joint grid (issue 10): every contact enabled
(no excludes, no parent filter), one finger moved at a time through n^4 joint values, the
other fingers at rest. Body pairs that touch at rest (links meeting at a joint plane) are
left out; the rest fall in three classes: pairs the simulator lets pass (excluded bodies,
parent and child), the MCP cylinder's pieces against each other and the links they join
(the contact bits let them overlap: the printed cylinder compresses), and pairs the
simulator collides (contact stops those in simulation).

``python scripts/self_penetration.py v7`` prints the worst of each class per design.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from dashcad.mujoco_env import load_mujoco

FINGERS = ("th", "if", "mf", "rf")
FAMS = ("mcp_side", "mcp_fwd", "pip", "dip")
TOUCH_MM = 0.05  # closer than this at rest counts as touching
CLASSES = ("passes", "compresses", "collides")


def all_pairs_model(mjcf: Path):
    """The built model with every contact enabled (no excludes, no parent filter, every
    collision geom type 1 / affinity 1), its flexure geoms, and why the built model lets a
    geom pair pass (``sim_free(g1, g2)``)."""
    mujoco = load_mujoco()
    path = str(mjcf)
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


def contacts(m, d) -> dict[tuple[int, int], float]:
    """Geom pairs in contact and their distance (mm, negative: penetration)."""
    mujoco = load_mujoco()
    mujoco.mj_forward(m, d)
    out: dict[tuple[int, int], float] = {}
    for c in d.contact[:d.ncon]:
        pair = tuple(sorted((int(c.geom1), int(c.geom2))))
        out[pair] = min(out.get(pair, 0.0), c.dist * 1000.0)
    return out


def touching_at_rest(m, d) -> set[tuple[int, int]]:
    """Body pairs that touch at rest: links meeting at a joint plane."""
    mujoco = load_mujoco()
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


def self_penetration(mjcf: Path, n: int = 5) -> dict:
    """Per finger: the worst penetration (mm, positive) and where, of the pairs the
    simulator lets pass ("passes": excluded bodies, parent and child), of the MCP
    cylinder's pieces against each other and the links they join ("compresses": the
    contact bits let them overlap, as the printed cylinder compresses when it bends), and
    of the pairs the simulator collides ("collides"). Body pairs touching at rest are out."""
    mujoco = load_mujoco()
    m, flex, sim_free = all_pairs_model(mjcf)
    d = mujoco.MjData(m)
    rest = touching_at_rest(m, d)
    flex = set(flex)
    report = {}
    for f in FINGERS:
        js = [m.joint(f"{f}_{j}").id for j in FAMS]
        worst = {k: (0.0, None, None) for k in CLASSES}
        for q in itertools.product(*[np.linspace(*m.jnt_range[j], n) for j in js]):
            mujoco.mj_resetData(m, d)
            for j, v in zip(js, q, strict=True):
                d.qpos[m.jnt_qposadr[j]] = v
            for pair, dist in contacts(m, d).items():
                if tuple(sorted(int(m.geom_bodyid[g]) for g in pair)) in rest:
                    continue
                why = sim_free(*pair)
                cls = "collides" if not why else "compresses" if why == "bits" and flex & set(pair) else "passes"
                if -dist > worst[cls][0]:
                    worst[cls] = (-dist, (m.geom(pair[0]).name, m.geom(pair[1]).name), tuple(np.degrees(q).round(1)))
        report[f] = worst
    return report
