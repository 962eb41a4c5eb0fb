"""Design spaces and their operators: the file format, every operator keeping designs
inside the bounds and on the resolution grid (property tests), seeds, and the commands
that write design files."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import ALL_DESIGNS, PARAMS, design
from hypothesis import given, settings
from hypothesis import strategies as st

from dashcad.cli import cli
from dashcad.errors import ParamsError
from dashcad.families import load_design
from dashcad.families.hand.rules import TABLE_7_1, TABLE_7_1_ORI, TABLE_7_1_POS
from dashcad.params import problems_with, validate
from dashcad.params.resolve import Resolved, merge
from dashcad.params.schema import Ctx, rebuilt
from dashcad.search import designs as dz
from dashcad.search import operators as op
from dashcad.search.space import load_space

SPACE = load_space("space-table7.1", PARAMS)
TIPS = load_space("space-fingertips", PARAMS)
CONTINUOUS = dataclasses.replace(SPACE, params=tuple(dataclasses.replace(p, resolution=None) for p in SPACE.params))
SPACES = st.sampled_from([SPACE, TIPS, CONTINUOUS])
SEEDS = st.integers(0, 2**32 - 1)


def run(*args):
    return CliRunner().invoke(cli, ["--params", str(PARAMS), *args], catch_exceptions=False)


def on_grid(space, x) -> bool:
    for p, v in zip(space.params, x, strict=True):
        if not p.numeric:
            if v != int(v):
                return False
        elif p.resolution and v not in (p.lo, p.hi):
            k = (v - p.lo) / p.resolution
            if abs(k - round(k)) > 1e-6:
                return False
    return True


def points(space, seed, n):
    """Arbitrary points, some outside the bounds (as v1 is)."""
    rng = np.random.default_rng(seed)
    lo, hi = space.lower, space.upper
    return lo - 0.3 * (hi - lo) + rng.random((n, space.dim)) * 1.6 * (hi - lo)


def test_the_table_7_1_space_has_table_7_1s_bounds():
    bounds = {p.path: (p.lo, p.hi) for p in SPACE.params}
    assert SPACE.dim == 14 and SPACE.base == "v5"
    for keys, (lo, hi) in TABLE_7_1.items():
        assert bounds[".".join(keys)] == (lo, hi)
    for fid, ((x0, y0), (x1, y1)) in TABLE_7_1_POS.items():
        assert bounds[f"fingers.{fid}.position_mm[0]"] == (x0, x1)
        assert bounds[f"fingers.{fid}.position_mm[1]"] == (y0, y1)
    for fid, (lo, hi) in TABLE_7_1_ORI.items():
        assert bounds[f"fingers.{fid}.orientation_deg"] == (lo, hi)
    for name in ("v3", "v5", "v6", "v7"):  # the thesis's designs lie inside it
        assert op.inside(SPACE, SPACE.point_of(design(name).resolved.data, name))


@settings(max_examples=40, deadline=None)
@given(space=SPACES, seed=SEEDS, n=st.integers(1, 40), method=st.sampled_from(op.METHODS))
def test_samples_lie_inside_the_bounds_on_the_grid(space, seed, n, method):
    xs = op.sample(space, n, np.random.default_rng(seed), method)
    assert xs.shape == (n, space.dim)
    assert all(op.inside(space, x) and on_grid(space, x) for x in xs)


@settings(max_examples=60, deadline=None)
@given(space=SPACES, seed=SEEDS)
def test_crossover_mutation_and_offspring_stay_inside(space, seed):
    a, b = points(space, seed, 2)
    rng = np.random.default_rng(seed)
    for x in (op.crossover(space, a, b, rng), op.mutate(space, a, rng), op.offspring(space, a, b, rng)):
        assert op.inside(space, x) and on_grid(space, x)
    sa, sb = op.snap(space, a), op.snap(space, b)
    child = op.crossover(space, sa, sb, rng)  # each parameter from one parent
    assert all(c in (u, v) for c, u, v in zip(child, sa, sb, strict=True))


@settings(max_examples=60, deadline=None)
@given(space=SPACES, seed=SEEDS, step=st.floats(0.02, 1.0))
def test_paths_stay_inside_and_step_toward_the_target(space, seed, step):
    a, b = (op.snap(space, x) for x in points(space, seed, 2))
    stones = op.path(space, a, b, step)
    if np.array_equal(a, b):  # already there: no stone (two draws can coincide in a small space)
        assert stones == []
        return
    assert stones and np.array_equal(stones[-1], b)
    num = np.array([p.numeric for p in space.params])
    d = float(np.linalg.norm((op.normalised(space, b) - op.normalised(space, a))[num]))
    assert len(stones) <= max(1, math.ceil(d / step - 1e-9))
    grid = math.sqrt(sum((p.resolution / p.span / 2) ** 2 for p in space.params if p.numeric and p.resolution))
    prev = a
    for x in stones:
        assert op.inside(space, x) and on_grid(space, x)
        gap = float(np.linalg.norm((op.normalised(space, x) - op.normalised(space, prev))[num]))
        assert gap <= step + 2 * grid + 1e-9
        prev = x


def test_seeds_reproduce_and_differ():
    one = op.sample(SPACE, 20, np.random.default_rng(5))
    assert np.array_equal(one, op.sample(SPACE, 20, np.random.default_rng(5)))
    assert not np.array_equal(one, op.sample(SPACE, 20, np.random.default_rng(6)))
    a = SPACE.point_of(design("v3").resolved.data, "v3")
    b = SPACE.point_of(design("v7").resolved.data, "v7")
    assert np.array_equal(op.offspring(SPACE, a, b, np.random.default_rng(1)),
                          op.offspring(SPACE, a, b, np.random.default_rng(1)))


def test_latin_hypercube_puts_one_sample_in_each_stratum():
    n = 25
    xs = op.sample(CONTINUOUS, n, np.random.default_rng(0), "lhs")
    for i, p in enumerate(CONTINUOUS.params):
        strata = np.floor((xs[:, i] - p.lo) / (p.hi - p.lo) * n).astype(int)
        assert sorted(strata) == list(range(n)), p.path


def test_a_choice_mutates_with_its_probability():
    rng = np.random.default_rng(0)
    x = TIPS.point_of(design("v7").resolved.data, "v7")
    shapes = [op.mutate(TIPS, x, rng)[0] for _ in range(2000)]
    switched = np.mean([s != x[0] for s in shapes])
    assert abs(switched - TIPS.params[0].mutation) < 0.03
    assert set(shapes) <= {0.0, 1.0, 2.0}


def test_space_files_are_not_designs():
    assert not any(n.startswith("space-") for n in ALL_DESIGNS)
    r = run("list")
    assert r.exit_code == 0 and "space-table7.1" not in r.output
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "space-table7.1", "--only", "sim"])
    assert r.exit_code == 2 and "not a design" in r.output and "Traceback" not in r.output


def test_a_bad_space_file_reports_every_problem(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("schema_version: 1\nkind: design_space\nbase: v5\nparameters:\n"
                   "  palm.width_mm: {min: 99, max: 69, mutation: 3}\n"
                   "  palm..height: {min: 1, max: 2, mutation: 1}\n"
                   "  finger.fingertip.shape: {choices: [round], mutation: 2}\n"
                   "  finger.distal_length_mm: {min: 25, max: 45, mutaton: 2}\n"
                   "search: {step: 0}\n")
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "sample", "--space", str(bad), "--out", str(tmp_path)])
    assert r.exit_code == 2 and "Traceback" not in r.output
    for text in ("max must be above min", "a key path like", "at least two different values", "unknown key",
                 "needs mutation", "the step size xi", "bad.yaml:5"):
        assert text in r.output, text
    assert [p.name for p in tmp_path.rglob("*.yaml")] == [bad.name]  # nothing written beside the bad space


def test_a_design_of_another_family_is_not_a_point_of_the_hand_space():
    with pytest.raises(ParamsError) as e:
        SPACE.point_of(design("delta-pp").resolved.data, "delta-pp")
    assert "palm.width_mm" in str(e.value) and len(e.value.problems) == SPACE.dim


def test_sampled_designs_are_valid_reproducible_and_say_where_they_come_from(tmp_path):
    base = design("v5")
    res = dz.sample_designs(SPACE, 4, 11, "lhs", base, tmp_path / "a", PARAMS)
    again = dz.sample_designs(SPACE, 4, 11, "lhs", base, tmp_path / "b", PARAMS)
    assert len(res.designs) == 4 and res.draws == 4 + len(res.rejected)
    assert [m.name for m in res.designs] == [m.name for m in again.designs]
    for m, n in zip(res.designs, again.designs, strict=True):
        assert m.path.read_bytes() == n.path.read_bytes()
        d = load_design(m.path, PARAMS)
        assert d.resolved.provenance["operation"] == "sample" and d.resolved.provenance["seed"] == 11
        assert d.resolved.chain[-2].stem == "v5"
        assert np.array_equal(SPACE.point_of(d.resolved.data, m.name), m.point)
    assert {p.name for p in (tmp_path / "a").glob("*.yaml")} == {f"{m.name}.yaml" for m in res.designs}
    assert dz.rejection_reasons(res.rejected)  # rejected draws are reported, never written


@pytest.mark.parametrize("method", ["lhs", "uniform"])
def test_samples_of_another_size_never_replace_a_design_with_other_parameters(tmp_path, method):
    """A Latin hypercube's draws depend on n, so its names carry n; uniform draws do not
    (draw k is the same point whatever n), so a larger run extends a smaller one. Either
    way a second run into the same folder leaves every file of the first as it was."""
    base = design("v5")
    first = dz.sample_designs(SPACE, 4, 0, method, base, tmp_path, PARAMS)  # lhs: draw 40 of n = 4 and 6 differ
    kept = {m.path: m.path.read_bytes() for m in first.designs}
    second = dz.sample_designs(SPACE, 6, 0, method, base, tmp_path, PARAMS)
    assert all(path.read_bytes() == data for path, data in kept.items())
    shared = {m.path for m in first.designs} & {m.path for m in second.designs}
    assert shared == (set() if method == "lhs" else {m.path for m in first.designs})


def test_the_commands_write_designs_that_build(tmp_path):
    out = str(tmp_path / "d")
    r = run("mutate", "v7", "-n", "4", "--seed", "2", "--out", out)
    assert r.exit_code == 0 and "mutate:" in r.output
    r = run("crossover", "v3", "v7", "--seed", "1", "--out", out)
    assert r.exit_code == 0, r.output
    child = load_design(tmp_path / "d" / "v3-x-v7-s1.yaml", PARAMS)
    assert child.resolved.provenance["parents"] == ["v3", "v7"]
    r = run("interpolate", "v5", "v7", "--step", "0.1", "--out", out)
    assert r.exit_code == 0, r.output
    stones = sorted((tmp_path / "d").glob("v5-to-v7-*.yaml"))
    last = load_design(stones[-1], PARAMS)
    v7 = SPACE.point_of(design("v7").resolved.data, "v7")
    assert np.array_equal(SPACE.point_of(last.resolved.data, "last"), v7)
    assert yaml.safe_load(stones[0].read_text())["extends"] == "v5"
    r = run("build", str(stones[0]), "--only", "sim", "--collision", "hull", "--out", str(tmp_path / "out"), "-q")
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "interpolate", "v3", "v5", "--out", out])
    assert r.exit_code == 2 and "same point" in r.output


@pytest.mark.parametrize("space", [SPACE, TIPS], ids=lambda s: s.name)
def test_checking_a_point_finds_what_validating_its_design_finds(space):
    """A sampled point is checked by converting only the values it changes; the problems,
    and the params when there are none, are those of validating the whole merged design."""
    base = load_design(space.base, PARAMS)
    kinds = set()
    for x in op.sample(space, 300, np.random.default_rng(7), "uniform"):
        changes = space.overrides(x, base.resolved.data)
        data = merge(base.resolved.data, changes)
        try:
            _, full = validate(Resolved(data, base.resolved.origins, base.resolved.chain), "p",
                               {base.family.name: base.family})
            want = []
        except ParamsError as e:
            full, want = None, [p.render() for p in e.problems]
        assert [p.render() for p in problems_with(base, changes, "p")] == want
        fast = rebuilt(base.params, changes, (), Ctx(base.resolved.origins, "p"))
        assert fast is not None  # a point's values are checked in place
        assert full is None or fast == full
        kinds.add(bool(want))
    assert False in kinds and (True in kinds or space is TIPS)  # every fingertip is a valid design


def test_mutate_and_crossover_draw_until_every_design_they_write_is_valid(tmp_path):
    """v7 sits at the edge of Table 7.1's space (most of its mutants are rejected): -n 5
    still writes 5 valid, reproducible mutants, and reports the rejected draws."""
    outs = []
    for k in ("a", "b"):
        r = run("mutate", "v7", "-n", "5", "--seed", "1", "--out", str(tmp_path / k))
        assert r.exit_code == 0, r.output
        outs.append({p.name: p.read_bytes() for p in (tmp_path / k).rglob("*.yaml")})
    assert outs[0] == outs[1] and sorted(outs[0]) == [f"v7-m1-{i:02d}.yaml" for i in range(1, 6)]
    draws = []
    for name in sorted(outs[0]):
        d = load_design(tmp_path / "a" / name, PARAMS)  # each one validates
        draws.append(d.resolved.provenance["draw"])
    assert draws == sorted(draws) and draws[-1] > 5 and f"{draws[-1]} draws" in r.output
    r = run("crossover", "v3", "v7", "--seed", "2", "--mutate", "-n", "2", "--out", str(tmp_path / "c"))
    assert r.exit_code == 0, r.output
    r = run("crossover", "v3", "v7", "--seed", "2", "--out", str(tmp_path / "c"))
    assert sorted(p.name for p in (tmp_path / "c").glob("*.yaml")) == [
        "v3-x-v7-s2.yaml", "v3-xm-v7-s2-01.yaml", "v3-xm-v7-s2-02.yaml"]
