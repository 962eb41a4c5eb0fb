"""Named poses found by the model (issue 10): each an MJCF keyframe with the motor
controls that hold it, reached from rest by those controls alone.

The search stops the thumb where its distal link's collision would enter the other tip's
(keyframes start free of contact). Tip sites at the pinch keyframe (mm): v1 4.3, v2 7.8,
v3 1.4, v4 7.8, v5 6.8, v6/v7 1.2 (the tips meet at an angle); in MuJoCo the distal links
touch (surfaces within 1 mm) after 2 s at the pinch controls. By the model's kinematics the
thumb reaches the index on v2-v5 and the middle tip on v1 (its thumb turned 45 deg in the
94 mm palm) and v6/v7. The fist folds the
fingers onto the palm (MCP 87 deg with its palmar reliefs, PIP 75, DIP 43-61 deg): the
search stops each finger where its links would enter the palm's collision, the thumb where
it would enter the palm or a fingertip (see the hand README, "Poses")."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import design, sim_build

from dashcad.families.hand import poses

FINGERS = ("th", "if", "mf", "rf")
HANDS = ["v1", "v2", "v3", "v4", "v5", "v6", "v7"]
PINCHING = {"v1": "mf", "v2": "if", "v3": "if", "v4": "if", "v5": "if", "v6": "mf", "v7": "mf"}
FOLDED_SHORT = {"v1", "v4"}  # every flexion stop reached before the tips reach the palm


def _model(name: str):
    d = design(name)
    return d.family.session(d).model()


def _tips(model, qpos: dict) -> dict:
    return {f: poses.tip_mm(model, f, np.radians([[qpos[f"{f}_{j}"] for j in poses.FAMS]]))[0] for f in FINGERS}


@pytest.mark.parametrize("name", HANDS)
def test_every_pose_is_a_keyframe_with_its_controls(name):
    m = _model(name)
    assert [k.name for k in m.keyframes] == [p for p in poses.POSES if p != "home"]
    for k in m.keyframes:
        assert len(k.ctrl) == len(m.actuators)
        pairs = zip(k.ctrl, m.actuators, strict=True)
        assert all(a.ctrlrange[0] - 1e-12 <= u <= a.ctrlrange[1] + 1e-12 for u, a in pairs)
        for j in m.joints:  # every joint within its range
            assert j.range[0] - 1e-9 <= k.qpos.get(j.name, 0.0) <= j.range[1] + 1e-9, (k.name, j.name)


@pytest.mark.parametrize("name", HANDS)
def test_spread_turns_each_finger_away_from_the_middle(name):
    m = _model(name)
    home = _tips(m, {f"{f}_{j}": 0.0 for f in FINGERS for j in poses.FAMS})
    spread = _tips(m, next(k for k in m.keyframes if k.name == "spread").qpos)
    mid = home["mf"][0]
    assert np.linalg.norm(spread["mf"] - home["mf"]) < 1e-6
    for f in ("if", "rf"):
        side = np.sign(home[f][0] - mid)
        assert side * (spread[f][0] - home[f][0]) > 20.0, f  # mm farther from the middle finger


@pytest.mark.parametrize("name", list(PINCHING))
def test_pinch_pose_brings_the_thumb_onto_the_tip_it_opposes(name):
    """The pose moves the thumb and the one finger it opposes (the others stay at rest),
    and brings the thumb's tip nearest that finger's; the tips' surfaces meet (MuJoCo test
    below), so the tip points stop a few mm apart where the tips meet at an angle."""
    m = _model(name)
    k = next(k for k in m.keyframes if k.name == "pinch")
    moved = {f for f in FINGERS if any(abs(k.qpos[f"{f}_{j}"]) > 1e-9 for j in poses.FAMS)}
    assert moved == {"th", PINCHING[name]}
    tips = _tips(m, k.qpos)
    near = min(("if", "mf", "rf"), key=lambda f: np.linalg.norm(tips["th"] - tips[f]))
    assert near == PINCHING[name] and np.linalg.norm(tips["th"] - tips[near]) < 10.0


def _settle(folder, name: str, pose: str, seconds: float = 2.0):
    m = mujoco.MjModel.from_xml_path(str(folder / f"sim/dash_{name}.xml"))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)  # from rest
    k = m.key(pose).id
    for _ in range(int(seconds / m.opt.timestep)):
        d.ctrl[:] = m.key_ctrl[k]
        mujoco.mj_step(m, d)
    return m, d, k


def _gap_mm(m, d, a: str, b: str) -> float:
    """Least distance between two bodies' collision geoms (negative: penetration)."""
    ft = np.zeros(6)
    ga = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body(a).id and m.geom_contype[g]]
    gb = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body(b).id and m.geom_contype[g]]
    return min(mujoco.mj_geomDistance(m, d, x, y, 0.1, ft) for x in ga for y in gb) * 1000.0


@pytest.mark.parametrize("name", ["v1", "v2", "v4", pytest.param("v5", marks=pytest.mark.slow), "v7"])
def test_pinch_controls_close_thumb_and_tip_in_mujoco(name, sim_root):
    """The thumb's distal link touches the opposed one (surfaces within 1 mm, neither
    pressed more than 1 mm into the other)."""
    m, d, _ = _settle(sim_build(name, sim_root), name, "pinch")
    gap = _gap_mm(m, d, "th_distal", f"{PINCHING[name]}_distal")
    assert -1.0 <= gap <= 1.0, gap


@pytest.mark.parametrize("pose", ["curl", "fist", "spread", "pinch"])
def test_each_keyframe_is_reached_from_its_controls(pose, sim_root):
    """Within 2 deg of the keyframe on every finger joint after 2 s (gravity included)."""
    m, d, k = _settle(sim_build("v7", sim_root), "v7", pose)
    fj = [j for j in range(m.njnt) if "rotor" not in m.joint(j).name and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    err = {m.joint(j).name: np.degrees(abs(d.qpos[m.jnt_qposadr[j]] - m.key_qpos[k][m.jnt_qposadr[j]])) for j in fj}
    assert max(err.values()) < 2.0, max(err.items(), key=lambda kv: kv[1])


@pytest.mark.parametrize("name", HANDS)
def test_fist_puts_every_fingertip_on_the_palm_or_the_thumb(name, sim_root):
    """After 2 s at the fist controls each fingertip rests on the palm or the thumb
    (surfaces within 1 mm), except a finger that has folded onto every stop first: on v1
    (a 90 mm finger with a 10.3 mm DIP crease, 2-3 mm short) and v4 (its 10 mm MCP folds
    to 75 deg, 7-9 mm short: the thesis's "limited folding")."""
    m, d, _ = _settle(sim_build(name, sim_root), name, "fist")
    for f in ("if", "mf", "rf"):
        gap = min(_gap_mm(m, d, f"{f}_distal", "palm"), _gap_mm(m, d, f"{f}_distal", "th_distal"))
        stops = [np.degrees(m.jnt_range[m.joint(f"{f}_{j}").id][1] - d.qpos[m.jnt_qposadr[m.joint(f"{f}_{j}").id]])
                 for j in ("mcp_fwd", "pip", "dip")]
        assert gap <= 1.0 or (name in FOLDED_SHORT and max(stops) < 2.0), (f, gap, stops)


def test_pattern_search_finds_a_box_constrained_minimum():
    """A convex quadratic whose minimum lies outside the box: the search stops on the box's
    face at the closed-form constrained minimum."""
    centre = np.array([0.3, -2.0, 0.7])
    lo, hi = np.array([0.0, -1.0, 0.0]), np.array([1.0, 1.0, 1.0])

    def cost(x):
        return ((x - centre) ** 2 * np.array([1.0, 4.0, 9.0])).sum(axis=1)
    x, f = poses.pattern_search(cost, np.array([0.9, 0.9, 0.1]), (hi - lo) / 8, lo, hi, tol=1e-9)
    assert np.allclose(x, [0.3, -1.0, 0.7], atol=1e-6) and f == pytest.approx(4.0, abs=1e-9)


def test_pattern_search_split_evaluates_the_same_stencil_by_parts():
    """A cost coupling two parts only through what each computes (a distance between two
    points, each moved by its own coordinates): searched whole or split, the same steps and
    the same minimum, and the split search asks each part for 3^k points, never 3^d."""
    lo, hi = np.array([0.0, 0.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0, 1.0])
    asked = []

    def a_point(a):
        return np.column_stack([a[:, 0] ** 2, a[:, 1]])

    def b_point(b):
        return np.column_stack([0.5 + 0.3 * b[:, 0], 0.2 * b[:, 1] ** 3 + 0.4])

    def whole(x):
        return np.linalg.norm(a_point(x[:, :2]) - b_point(x[:, 2:]), axis=1)

    def split(a, b):
        asked.append((len(a), len(b)))
        return np.linalg.norm(a_point(a)[:, None] - b_point(b)[None], axis=-1)
    x0, step = np.array([0.9, 0.1, -0.8, 0.7]), (hi - lo) / 8
    xw, fw = poses.pattern_search(whole, x0, step, lo, hi, tol=1e-7)
    xs, fs = poses.pattern_search(split, x0, step, lo, hi, tol=1e-7, split=2)
    assert np.array_equal(xw, xs) and fw == fs and fw < 1e-5
    assert max(asked) == (9, 9)


def test_pieces_overlap_only_past_the_tolerance_and_through_every_plane():
    """A spike against a many-faced convex piece (more planes than one chunk): they
    overlap when the spike's tip is 0.1 mm inside, not when it is 0.1 mm outside or only
    0.01 mm in (the tolerance is 0.05 mm); nothing overlaps an empty set."""
    from manifold3d import Manifold

    from dashcad.families.hand.poses import Placed, hull_planes, pieces_overlap
    ball = np.asarray(Manifold.sphere(10.0, 48).to_mesh().vert_properties)[:, :3].astype(float)
    planes = hull_planes(ball)
    assert len(planes) > 100
    k = int(np.argmax(planes[:, 3]))  # the face plane nearest the centre
    n, inner = planes[k, :3], -float(planes[k, 3])
    t1 = np.cross(n, [0.0, 0.0, 1.0] if abs(n[2]) < 0.9 else [1.0, 0.0, 0.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)

    def spike(depth):  # a tetrahedron pointing at that face, its tip `depth` behind it
        tip = n * (inner - depth)
        pts = np.array([tip, tip + 3 * n + t1, tip + 3 * n + t2, tip + 3 * n - t1 - t2])
        return Placed.of([(pts, hull_planes(pts))])
    ball_set = Placed.of([(ball, planes)])
    assert pieces_overlap(spike(0.1), ball_set) and pieces_overlap(ball_set, spike(0.1))
    assert not pieces_overlap(spike(-0.1), ball_set)
    assert not pieces_overlap(spike(0.01), ball_set)
    assert not pieces_overlap(Placed.of([]), ball_set)
