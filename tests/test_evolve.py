"""dashcad evolve (Algorithm 2): reproducible for its seed, every stone built and scored
and recorded, elites above the threshold, the policy plug-in threaded along each path,
and the outputs (genealogy, elite pool, picture, top designs) usable."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, design
from PIL import Image

from dashcad.cli import cli
from dashcad.errors import DashcadError
from dashcad.families import load_design
from dashcad.search import evolve as evo
from dashcad.search import operators as op
from dashcad.search import scores
from dashcad.search.executors import InlineExecutor
from dashcad.search.space import load_space
from dashcad.search.sweep import Runner
from dashcad.search.worker import SweepConfig

SPACE = load_space("space-table7.1", PARAMS)
TOY = "plugins.toy_scores:near_v7"


def evolve(out, seed=3, iterations=20):
    return CliRunner().invoke(cli, ["--params", str(PARAMS), "evolve", "--init", "v3", "v5", "--iterations",
                                    str(iterations), "--seed", str(seed), "--step", "0.3", "--score", TOY,
                                    "--collision", "hull", "-j", "1", "--out", str(out), "-q"],
                              catch_exceptions=False)


def genealogy(folder):
    doc = json.loads((folder / "genealogy.json").read_text())
    for e in doc["entries"]:
        e.pop("file")
    return doc


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    a, b = tmp_path_factory.mktemp("evo-a"), tmp_path_factory.mktemp("evo-b")
    for folder in (a, b):
        r = evolve(folder)
        assert r.exit_code == 0, r.output
    return a, b


def test_a_short_run_is_reproducible_for_its_seed(runs):
    a, b = runs
    ga, gb = genealogy(a), genealogy(b)
    assert ga == gb and len(ga["history"]) == 21
    assert (a / "elite.csv").read_text().replace(str(a), "") == (b / "elite.csv").read_text().replace(str(b), "")
    idx = json.loads((a / "index.json").read_text())  # the sweep's index of every design it built
    built = {e["name"] for e in ga["entries"] if e["status"] in ("built", "up to date") and e["role"] != "init"}
    assert idx["sweep"]["search"] == "evolve" and built <= {d["name"] for d in idx["designs"]}
    assert (a / "index.csv").read_text().count("\n") == len(idx["designs"]) + 1


def test_every_stone_is_recorded_and_only_good_ones_join_the_pool(runs):
    doc = genealogy(runs[0])
    q, entries = doc["search"]["threshold"], doc["entries"]
    assert q == min(e["score"] for e in entries if e["role"] == "init")
    names = {e["name"]: e for e in entries}
    for e in entries:
        if e["role"] == "init":
            assert e["elite"]
            continue
        assert op.inside(SPACE, np.array(e["point"]))
        assert names[e["source"]]["elite"] and names[e["previous"]]["iteration"] <= e["iteration"]
        assert e["elite"] == (e["status"] in ("built", "up to date") and e["score"] > q
                              and not _earlier_elite(entries, e))
    assert sum(e["role"] == "candidate" for e in entries) >= 15  # most paths reach theta_new
    best = [h["best"] for h in doc["history"]]
    assert best == sorted(best) and best[-1] > best[0]  # the toy score pulls toward v7


def _earlier_elite(entries, e):
    return any(o["elite"] and o["point"] == e["point"] and o["base"] == e["base"]
               for o in entries[:entries.index(e)])


def test_the_outputs_can_be_read_looked_at_and_built(runs, tmp_path):
    a = runs[0]
    elite = json.loads((a / "elite.json").read_text())["elite"]
    assert [e["score"] for e in elite] == sorted((e["score"] for e in elite), reverse=True)
    with Image.open(a / "scores.png") as img:
        assert img.size == (1000, 560)
    tops = sorted((a / "top").glob("*.yaml"))
    assert len(tops) == 5 and tops[0].name.startswith("01-")
    best = load_design(tops[0], PARAMS)
    assert best.resolved.provenance["rank"] == 1
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", str(tops[0]), "--only", "sim",
                                 "--collision", "hull", "--out", str(tmp_path), "-q"])
    assert r.exit_code == 0, r.output


class CountingPolicy:
    """A toy policy: its state counts the transfers since an initial design."""

    def initial(self, design):
        return 0

    def transfer(self, state, design):
        return state + 1

    def score(self, state, design):
        return float(design.params.palm.width_mm) - 0.01 * state


def test_the_policy_plug_in_is_transferred_along_each_path(tmp_path):
    cfg = SweepConfig(out=tmp_path, params_dir=str(PARAMS), collision="hull", score=None)
    runner = Runner(cfg, InlineExecutor(), load_design)
    settings = evo.Settings(iterations=3, seed=1, step=0.1, threshold=None)
    search = evo.Search(SPACE, [design("v5")], settings, runner, CountingPolicy())
    q = search.start()
    rng = np.random.default_rng(1)
    for it in (1, 2, 3):
        search.iteration(it, rng, q)
    by = {e.name: e for e in search.entries}
    fresh = [e for e in search.entries if e.role != "init" and e.same_as is None and e.status == "built"]
    assert fresh
    for e in fresh:
        depth = search.states[e.name]
        prev = e.previous
        assert depth == search.states.get(prev, search.states.get(e.source)) + 1
        assert e.score == pytest.approx(by[e.name].values["palm.width_mm"] - 0.01 * depth)


def test_scores_resolve_to_the_evaluator_when_a_family_has_one():
    from dashcad.family import Evaluator
    d = design("v7")
    assert scores.resolve("auto", d)[0] == "evaluate"  # the hand has the thesis's benchmark
    assert scores.resolve("proxy", d)[0] == "proxy:opposability_proxy"
    seen = []

    def run(design, opts, progress):
        seen.append(opts)
        progress("episodes", 1, 1)
        return {"score": 0.5}

    class Evaluated:
        name, proxy_score = "x", None
        evaluator = Evaluator(run, str, lambda reports, path: None)

    class D:
        family = Evaluated()

    name, fn = scores.resolve("auto", D())
    assert name == "evaluate" and fn(D()) == 0.5
    assert seen[0].jobs == 1 and not seen[0].out_dir.exists()  # one process per worker, scratch models removed
    with pytest.raises(DashcadError):
        scores.resolve("evaluate", design("delta-pp"))  # the delta has no benchmark
    with pytest.raises(DashcadError):
        scores.resolve("no.such:thing", d)


def test_the_proxy_score_is_deterministic_and_rewards_the_turned_thumb():
    from dashcad.families.hand.proxy import opposability_proxy
    v3, v5 = opposability_proxy(design("v3")), opposability_proxy(design("v5"))
    assert v3 == opposability_proxy(design("v3")) and 0 < v3 < v5  # v5's thumb turns 22.5 deg toward the fingers
