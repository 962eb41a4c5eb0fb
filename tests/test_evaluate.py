"""dashcad evaluate: the hand benchmark of thesis §7.5 (objects, scene, controller,
episodes, scores, runners, cache). Small benchmarks on one object keep this fast; the
full default evaluation is marked slow."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, design

from dashcad.cli import cli
from dashcad.errors import ExportError, ParamsError
from dashcad.fabrication.meshcheck import report
from dashcad.families.hand.evaluate import controller as ctl
from dashcad.families.hand.evaluate.command import control_map
from dashcad.families.hand.evaluate.config import DEFAULT_FILE as BENCH_FILE
from dashcad.families.hand.evaluate.config import OBJECT_NAMES, load_benchmark
from dashcad.families.hand.evaluate.episodes import (
    control_layout,
    directions,
    grasp_segment,
    hold_segment,
    judge,
    run_policy,
)
from dashcad.families.hand.evaluate.evaluation import evaluate_design, sim_model
from dashcad.families.hand.evaluate.objects import instances
from dashcad.families.hand.evaluate.runner import Context, GraspJob, HoldJob, Library, make_runner, step_segments
from dashcad.families.hand.evaluate.scene import Scene, SceneOptions, SceneRecipe
from dashcad.families.hand.evaluate.score import auc
from dashcad.family import EvalOptions
from dashcad.geometry.solid import arrays
from dashcad.model.physics import inertia_is_physical

BENCH = load_benchmark()


def small_bench(candidates: int = 3):
    """The benchmark with a short search (tests only)."""
    s = dataclasses.replace(BENCH.search, candidates=candidates, probe_forces_n=(1.0,), probe_directions=2)
    return dataclasses.replace(BENCH, search=s)


@pytest.fixture(scope="session")
def eval_root(tmp_path_factory):
    return tmp_path_factory.mktemp("evaluate")


def opts(root, cache="cache", **kw) -> EvalOptions:
    base = dict(objects=("sphere",), scales=(1.0,), forces=3, trials=3, out_dir=root, cache_dir=root / cache,
                collision="hull", jobs=2)
    base.update(kw)
    return EvalOptions(**base)


def quiet(*_):
    pass


@pytest.fixture(scope="session")
def v7_ctx(eval_root):
    d = design("v7")
    mjcf, _ = sim_model(d, opts(eval_root), quiet)
    return Context(mjcf, small_bench(), SceneOptions(), control_map(mjcf, d.family.session(d).model()))


# objects -------------------------------------------------------------------------------

@pytest.mark.parametrize("inst", instances(BENCH.objects), ids=lambda i: i.label)
def test_object_solids_pass_the_mesh_checks(inst):
    v, f = arrays(inst.solid)
    rep = report(v, f)
    assert rep.ok, rep
    assert inst.inertial.mass_g > 0 and inertia_is_physical(inst.inertial.inertia_g_mm2)
    # the primitives are the collision geoms: their union is the solid, so no vertex lies outside them
    assert inst.rest_height_mm > 0
    expect = BENCH.objects.density_g_cm3 * rep.volume_mm3 / 1000.0
    assert inst.inertial.mass_g == pytest.approx(expect, rel=1e-3)


def test_objects_scale_uniformly():
    small, one = (i for i in instances(BENCH.objects, ("barbell",), (0.75, 1.0)))
    assert small.size_mm == pytest.approx(0.75 * one.size_mm, rel=1e-3)
    assert small.inertial.mass_g == pytest.approx(0.75 ** 3 * one.inertial.mass_g, rel=2e-2)


def test_benchmark_errors_are_collected(tmp_path):
    text = BENCH_FILE.read_text().replace("density_g_cm3: 0.6", "density_g_cm3: -1").replace(
        "max_n: 1.0", "max_n: nope")
    bad = tmp_path / "bench.yaml"
    bad.write_text(text)
    with pytest.raises(ParamsError) as e:
        load_benchmark(bad)
    assert len(e.value.problems) == 2 and "bench.yaml" in e.value.render()

# scoring -------------------------------------------------------------------------------


def test_auc_matches_a_hand_computed_example():
    # trapezoids of width 0.25 N: (1+1)/2 + (1+0.5)/2 + (0.5+0.5)/2 + (0.5+0)/2 = 2.5 -> 2.5 * 0.25 / 1 N
    assert auc([0, 0.25, 0.5, 0.75, 1.0], [1, 1, 0.5, 0.5, 0], 1.0) == pytest.approx(0.625)
    assert auc([0, 1, 2], [0.3, 0.3, 0.3], 2.0) == pytest.approx(0.3)
    with pytest.raises(ValueError):
        auc([0.1, 1.0], [1, 1], 1.0)


def test_directions_are_unit_and_spread():
    d = directions(16, np.random.default_rng(3))
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.linalg.norm(d.mean(axis=0)) < 0.1  # stratified: no side favoured
    assert np.array_equal(d, directions(16, np.random.default_rng(3)))


# the command map and the controller ---------------------------------------------------------

@pytest.mark.parametrize("name", ["v3", "v7"])
def test_the_control_map_is_the_designs_command_map(name, eval_root):
    """Read from the MJCF's command map, it equals the model's own simulated calibration
    (the cables' inverse, not Table 5.1's printed-hand map) to the MJCF's 9 digits."""
    d = design(name)
    mjcf = sim_model(d, opts(eval_root), quiet)[0]
    model = d.family.session(d).model()
    cmap = control_map(mjcf, model)
    assert "command map" in cmap.source
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.3, 0.3, len(cmap.joints))
    want = model.sim_command_map.motor_rad(dict(zip(cmap.joints, q, strict=True)))
    assert np.allclose(cmap(q), [np.clip(want[a], lo, hi) for a, lo, hi in zip(cmap.actuators, cmap.lo, cmap.hi,
                                                                                 strict=True)], atol=1e-7)


def test_the_control_map_falls_back_to_the_models_map(eval_root):
    """An MJCF without a command map (written before they existed): the model's own."""
    d = design("v7")
    src = Path(sim_model(d, opts(eval_root), quiet)[0])
    bare = src.with_name("no_command_map.xml")  # beside it: its mesh paths are relative
    bare.write_text(re.sub(r"<custom>.*?</custom>", "", src.read_text(), flags=re.S))
    model = d.family.session(d).model()
    try:
        cmap = control_map(str(bare), model)
        with pytest.raises(ExportError, match="no command map"):
            control_map(str(bare))
    finally:
        bare.unlink()
    assert "the model's command map" in cmap.source
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.3, 0.3, len(cmap.joints))
    want = model.sim_command_map.motor_rad(dict(zip(cmap.joints, q, strict=True)))
    assert np.allclose(cmap(q), [np.clip(want[a], lo, hi) for a, lo, hi in zip(cmap.actuators, cmap.lo, cmap.hi,
                                                                                 strict=True)])


def test_candidates_are_the_same_for_every_design_and_placed_by_its_kinematics(v7_ctx, eval_root):
    d3 = design("v3")
    mjcf3 = sim_model(d3, opts(eval_root), quiet)[0]
    v3_ctx = Context(mjcf3, v7_ctx.bench, SceneOptions(), control_map(mjcf3, d3.family.session(d3).model()))
    s7, s3 = Library(v7_ctx).scene("sphere", 1.0), Library(v3_ctx).scene("sphere", 1.0)
    c7, c3 = ctl.candidates(BENCH, s7.obj), ctl.candidates(BENCH, s3.obj)
    assert c7 == c3 and {c.synergy for c in c7} == set(BENCH.synergies)
    p7, p3 = (ctl.place(s, v7_ctx.bench, c7[0], s.obj) for s in (s7, s3))
    assert not np.allclose(p7.grasp_pos, p3.grasp_pos)  # the same candidate lands where each hand needs it


def test_control_layout_matches_mujoco(v7_ctx):
    sc = Library(v7_ctx).scene("sphere", 1.0)
    m = sc.model
    lay = control_layout(m)
    d = mujoco.MjData(m)
    row = np.arange(lay.size, dtype=float)
    mujoco.mj_setState(m, d, row, lay.spec)
    assert np.array_equal(d.ctrl, row[lay.ctrl])
    assert np.array_equal(d.xfrc_applied.ravel(), row[lay.xfrc])
    assert np.array_equal(d.mocap_pos.ravel(), row[lay.mocap_pos])


def test_the_plan_clears_the_table_and_approaches_from_above(v7_ctx):
    lib = Library(v7_ctx)
    sc = lib.scene("board", 1.0)
    for c in ctl.candidates(v7_ctx.bench, sc.obj):
        pl = ctl.place(sc, v7_ctx.bench, c, sc.obj)
        d = mujoco.MjData(sc.model)
        ctl.hand_at(sc, d, pl.grasp_pos, pl.R, pl.q_pre)
        assert ctl.lowest_point(sc, d) >= v7_ctx.bench.task.table_clearance_mm / 1000 - 1e-9
        assert pl.start_pos[2] > pl.grasp_pos[2]
        plan = lib.plan("board", 1.0, c.index)
        assert np.all((plan.ctrl >= sc.model.actuator_ctrlrange[:, 0] - 1e-12)
                      & (plan.ctrl <= sc.model.actuator_ctrlrange[:, 1] + 1e-12))


# episodes and runners -------------------------------------------------------------------

def test_backends_give_identical_episodes(v7_ctx):
    jobs = [GraspJob("sphere", 1.0, 0)]
    out = {}
    for backend in ("rollout", "pool"):
        r = make_runner(backend, v7_ctx, 2)
        try:
            g = r.run(jobs)[0]
            holds = [HoldJob("sphere", 1.0, 0, g.lift_state, g.links, (0.0, 0.0, -f)) for f in (0.0, 0.6, 1.0)]
            out[backend] = (g, r.run(holds))
        finally:
            r.close()
    assert out["rollout"] == out["pool"]


def test_a_closed_loop_policy_plays_the_same_episode(v7_ctx):
    lib = Library(v7_ctx)
    sc = lib.scene("sphere", 1.0)
    cand = ctl.candidates(v7_ctx.bench, sc.obj)[0]
    plan = lib.plan("sphere", 1.0, 0)
    force = np.array([0.3, 0.0, -0.5])
    d = mujoco.MjData(sc.model)
    grasp = step_segments(sc.model, d, [grasp_segment(sc, plan)])[0]
    hold = step_segments(sc.model, d, [hold_segment(sc, plan, grasp[-1], force)])[0]
    policy = ctl.ScriptedGrasp(v7_ctx.cmap, cand)
    task = ctl.TaskInfo(sc, sc.obj, v7_ctx.bench)
    qpos, lift_state = run_policy(sc, v7_ctx.bench, task, policy, force, plan.lift_step, len(plan.ctrl))
    assert np.array_equal(lift_state, grasp[-1])
    assert np.array_equal(qpos, hold[:, 1:1 + sc.model.nq])
    out = judge(sc, v7_ctx.bench, lift_state, 3, qpos)
    assert out.result == "success" and out.lift_mm > 90.0, out  # the scripted grasp holds v7's sphere


# whole evaluations ------------------------------------------------------------------------

def test_a_hand_that_cannot_close_scores_zero(eval_root):
    r = evaluate_design(design("v7"), opts(eval_root), quiet, SceneOptions(actuator_scale=0.0), small_bench())
    assert r["score"] == 0.0
    assert r["outcomes"]["success"] == 0 and sum(r["outcomes"].values()) == 3 * 3


def test_a_stronger_servo_never_lowers_the_sphere_score(eval_root):
    scores = [evaluate_design(design("v7"), opts(eval_root, forces=5, trials=4), quiet, SceneOptions(s),
                              small_bench(4))["score"] for s in (0.3, 1.0, 3.0)]
    assert scores == sorted(scores) and scores[-1] > 0.5


def test_deterministic_for_a_seed_and_resumable(eval_root, tmp_path):
    kw = dict(objects=("sphere", "cross3d"), scales=(1.0,), forces=3, trials=3, seeds=(5,))
    first = evaluate_design(design("v7"), opts(eval_root, cache=str(tmp_path / "a"), **kw), quiet, bench=small_bench())
    # a fresh cache: the same numbers
    again = evaluate_design(design("v7"), opts(eval_root, cache=str(tmp_path / "b"), **kw), quiet, bench=small_bench())
    assert first["instances"] == again["instances"]
    # all from the cache: it says so in the number of holds the first run simulated
    cached = evaluate_design(design("v7"), opts(eval_root, cache=str(tmp_path / "b"), **kw), quiet, bench=small_bench())
    assert cached["timing"]["episodes"] == 0 and cached["timing"]["cached_episodes"] == again["timing"]["episodes"] > 0
    # interrupted after the first instance: its results are kept, the rest recomputed, the same numbers
    store = next((tmp_path / "a" / "evaluate").iterdir())
    for f in store.glob("*cross3d*"):
        f.unlink()
    resumed = evaluate_design(design("v7"), opts(eval_root, cache=str(tmp_path / "a"), **kw), quiet,
                              bench=small_bench())
    assert resumed["instances"] == first["instances"]
    assert resumed["timing"]["cached_episodes"] > 0  # the sphere's, from the cache
    assert resumed["timing"]["grasp_segments"] == 3 < first["timing"]["grasp_segments"]  # cross3d's search again
    other_seed = evaluate_design(design("v7"), opts(eval_root, cache=str(tmp_path / "a"), **{**kw, "seeds": (6,)}),
                                 quiet, bench=small_bench())
    assert other_seed["instances"][0]["chosen_candidate"] == first["instances"][0]["chosen_candidate"]
    # damaged entries (an edited number, a wrong shape, garbage) are said, deleted and recomputed: the same numbers
    entries = sorted(store.glob("*.json"))
    search_entry = next(f for f in entries if f.name.startswith("search-sphere"))
    search_entry.write_text(search_entry.read_text().replace('"chosen": ', '"chosen": 1', 1))
    eval_entry = next(f for f in entries if f.name.startswith("eval-cross3d"))
    eval_entry.write_text('[[{"result": "teleported"}]]')
    next(f for f in entries if f.name.startswith("eval-sphere")).write_bytes(b"\xff\x00")
    healed = evaluate_design(design("v7"), opts(eval_root, cache=str(tmp_path / "a"), **kw), quiet,
                             bench=small_bench())
    assert healed["instances"] == first["instances"]
    assert len(healed["warnings"]) == 3 and all("damaged: deleted and recomputed" in w for w in healed["warnings"])


# the command -------------------------------------------------------------------------------

def test_cli_errors_are_clear(eval_root):
    run = CliRunner().invoke
    r = run(cli, ["--params", str(PARAMS), "evaluate", "delta-pp", "--out", str(eval_root)])
    assert r.exit_code == 2 and "no task benchmark" in r.output
    r = run(cli, ["--params", str(PARAMS), "evaluate", "v7", "--objects", "teapot", "--out", str(eval_root)])
    assert r.exit_code == 2 and "unknown object teapot" in r.output and "sphere" in r.output
    r = run(cli, ["--params", str(PARAMS), "evaluate", "v3", "v7", "--out", str(eval_root)])
    assert r.exit_code == 2 and "--compare" in r.output
    r = run(cli, ["--params", str(PARAMS), "evaluate", "v7", "--png", str(eval_root / "x.jpg")])
    assert r.exit_code == 2 and ".png" in r.output


def test_cli_prints_table_7_4_and_writes_json_and_png(eval_root):
    js, png = eval_root / "r.json", eval_root / "r.png"
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "evaluate", "v7", "--objects", "sphere", "--scales", "1",
                                 "--forces", "3", "--trials", "2", "--collision", "hull", "--out", str(eval_root),
                                 "--cache", str(eval_root / "cache"), "--json", str(js), "--png", str(png), "-q"])
    assert r.exit_code == 0, r.output
    assert "(0.60)" in r.output  # Table 7.4's v7 sphere beside dashcad's
    assert "learned policy" in r.output and "episodes" in r.output
    rep = json.loads(js.read_text())
    assert rep["design"] == "v7" and rep["thesis_table_7_4"]["sphere"] == 0.6
    assert len(rep["instances"][0]["success_rate"]) == 3
    from PIL import Image
    assert Image.open(png).size[0] > 500


@pytest.mark.slow
def test_the_default_evaluation_of_one_design(eval_root, tmp_path):
    """The default benchmark (18 instances) on v7: every object, a score, a cached rerun."""
    o = EvalOptions(out_dir=eval_root, cache_dir=tmp_path, collision="hull")
    r = evaluate_design(design("v7"), o, quiet)
    assert {i["object"] for i in r["instances"]} == set(OBJECT_NAMES) and len(r["instances"]) == 18
    assert 0.0 < r["score"] <= 1.0
    again = evaluate_design(design("v7"), o, quiet)
    assert again["instances"] == r["instances"] and again["timing"]["episodes"] == 0


def test_scene_rejects_a_model_that_is_not_a_hand(tmp_path):
    (tmp_path / "m.xml").write_text("<mujoco><worldbody><body name='x'><geom size='0.1'/></body></worldbody></mujoco>")
    with pytest.raises(ExportError, match="not a hand model"):
        Scene(SceneRecipe(str(tmp_path / "m.xml"), "sphere", 1.0, BENCH))
