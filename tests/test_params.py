"""The parameter system: resolution, thesis values, validation and its messages."""

from __future__ import annotations

import dataclasses
import textwrap

import pytest
from conftest import ALL_DESIGNS, HAND_DESIGNS, PARAMS, SHIPPED_HAND_DESIGNS, design

from dashcad.errors import DesignNotFound, ParamsError
from dashcad.families import load_design
from dashcad.families.hand.schema import ThumbPlacement
from dashcad.params import problems_with, validate
from dashcad.params.resolve import Resolved, merge
from dashcad.params.schema import Ctx, rebuilt


def test_every_design_loads_and_is_frozen():
    assert {"v1", "v2", "v3", "v4", "v5", "v6", "v7", "v7-wedge"} <= set(ALL_DESIGNS)
    for name in ALL_DESIGNS:
        d = design(name)
        assert d.family.name in ("dash_hand", "delta", "coupon_study")
        with pytest.raises(dataclasses.FrozenInstanceError):
            d.params.description = "x"


def test_versions_extend_the_previous_one():
    chain = [p.stem for p in design("v7-wedge").resolved.chain]
    assert chain == ["dash-hand", "v1", "v2", "v3", "v4", "v5", "v6", "v7", "v7-wedge"]


@pytest.mark.parametrize("name", SHIPPED_HAND_DESIGNS)
def test_every_number_names_its_source(name):
    """Each number in a version file carries a comment (on its line or its block's line)
    naming the table it comes from or marking it as an assumption."""
    from dashcad.params.yamlio import load_yaml
    path = PARAMS / f"{name}.yaml"
    data, lines, _ = load_yaml(path, name)
    text = path.read_text().splitlines()
    assert data["schema_version"] == 1 and "extends" in data

    def leaves(node, path=()):
        if isinstance(node, dict):
            for k, v in node.items():
                yield from leaves(v, path + (k,))
        elif isinstance(node, list):
            if any(isinstance(x, int | float) for x in node):
                yield path
        elif isinstance(node, int | float) and not isinstance(node, bool):
            yield path

    for leaf in leaves(data):
        if leaf == ("schema_version",):
            continue
        commented = any("#" in text[lines[leaf[:i]] - 1] for i in range(len(leaf), 0, -1))
        assert commented, f"{name}.yaml: {'.'.join(leaf)} has no source comment"


TABLE_5_3 = {  # palm (w, h), MCP (d, h), DIP width, thumb angle, tip edge, tip thickness
    "v1": ((102, 94), (6, 6), 10.3, 45, 3.5, 13.21),
    "v2": ((84, 84), (6, 8), 10.3, 45, 3.5, 13.22),
    "v3": ((84, 84), (6, 8), 8.9, 0, 1.73, 7.98),
    "v4": ((84, 84), (10, 8), 10.3, 22.5, 3.5, 11.22),
    "v5": ((84, 84), (8, 8), 13.0, 22.5, 3.5, 8.75),
}


@pytest.mark.parametrize("name", sorted(TABLE_5_3))
def test_table_5_3_values(name):
    p = design(name).params
    (w, h), (md, mh), dip, thumb, edge, tip = TABLE_5_3[name]
    assert (p.palm.width_mm, p.palm.height_mm) == (w, h)
    assert (p.finger.mcp.diameter_mm, p.finger.mcp.height_mm) == (md, mh)
    assert p.finger.dip_crease.width_mm == dip
    assert p.thumb.angle_deg == thumb
    assert (p.finger.fingertip.edge_mm, p.finger.fingertip.thickness_mm) == (edge, tip)


TABLE_7_1 = {  # palm (w, h), (if, mf, rf) positions, orientations, phalanges
    "v3": ((84, 84), ((28, 84), (0, 84), (-28, 84)), (0, 0, 0), (45, 20, 35)),
    "v5": ((84, 84), ((28, 84), (0, 84), (-28, 84)), (0, 0, 0), (45, 20, 35)),
    "v6": ((92, 74), ((28, 84), (0, 84), (-36, 84)), (0, 0, 0), (45, 18, 35)),
    "v7": ((92, 74), ((29, 83), (0, 84), (-36, 83)), (2.9, 0, -2.9), (45, 18, 35)),
}


@pytest.mark.parametrize("name", sorted(TABLE_7_1))
def test_table_7_1_values(name):
    p = design(name).params
    palm, pos, ori, ph = TABLE_7_1[name]
    assert (p.palm.width_mm, p.palm.height_mm) == palm
    assert tuple(p.fingers[f].position_mm for f in ("if", "mf", "rf")) == pos
    assert tuple(p.fingers[f].orientation_deg for f in ("if", "mf", "rf")) == ori
    assert (p.finger.proximal_length_mm, p.finger.middle_length_mm, p.finger.distal_length_mm) == ph


def test_fingertips_and_thumbs_follow_the_thesis():
    shapes = {n: design(n).params.finger.fingertip.shape for n in HAND_DESIGNS}
    assert shapes["v1"] == shapes["v2"] == "round"
    assert shapes["v3"] == shapes["v7-wedge"] == "wedge"
    assert shapes["v4"] == shapes["v5"] == "flat_pad"
    assert shapes["v6"] == shapes["v7"] == "round"
    for n in ("v1", "v2", "v3", "v4", "v5"):
        assert design(n).params.thumb.placement is ThumbPlacement.BOTTOM_CORNER
    for n in ("v6", "v7"):
        assert design(n).params.thumb.placement is ThumbPlacement.BOTTOM_CENTRE


def test_calibration_from_table_5_1_is_inherited():
    assert design("v1").params.calibration.w1 == -1.05
    assert design("v4").params.calibration.w6 == 1.69
    v5 = design("v5").params.calibration
    assert design("v7").params.calibration == v5 and v5.w3 == -0.32


def _write(folder, name, body):
    path = folder / f"{name}.yaml"
    path.write_text(textwrap.dedent(body))
    return path


def _problems(exc):
    return [p for p in exc.value.problems]


def test_unknown_key_is_reported_with_a_suggestion(params_copy):
    _write(params_copy, "typo", """\
        schema_version: 1
        extends: v7
        palm:
          widht_mm: 90
        """)
    with pytest.raises(ParamsError) as exc:
        load_design("typo", params_copy)
    [p] = _problems(exc)
    assert p.file.endswith("typo.yaml") and p.line == 4 and p.key == "palm.widht_mm" and p.value == 90
    assert "unknown key" in p.rule and "did you mean 'width_mm'" in p.fix


def test_all_problems_are_collected(params_copy):
    _write(params_copy, "bad", """\
        schema_version: 1
        extends: v7
        palm:
          width_mm: wide
          height_mm: 120
        finger:
          dip_crease: {width_mm: 25}
          fingertip: {shape: pointy}
        """)
    with pytest.raises(ParamsError) as exc:
        load_design("bad", params_copy)
    keys = {p.key: p for p in _problems(exc)}
    assert set(keys) >= {"palm.width_mm", "palm.height_mm", "finger.fingertip.shape"}
    assert "must be a number" in keys["palm.width_mm"].rule
    assert "Table 7.1" in keys["palm.height_mm"].rule
    assert "one of" in keys["finger.fingertip.shape"].rule


def test_crease_wider_than_its_phalanx(params_copy):
    _write(params_copy, "crease", """\
        schema_version: 1
        extends: v7
        finger:
          dip_crease: {width_mm: 19.0}
        """)
    with pytest.raises(ParamsError) as exc:
        load_design("crease", params_copy)
    p = next(p for p in _problems(exc) if p.key == "finger.dip_crease.width_mm")
    assert p.value == 19.0 and p.line == 4 and "narrower than the phalanges" in p.rule
    assert "smaller than 18" in p.fix


@pytest.mark.parametrize("body, rule", [
    ("finger:\n  tendons: {channel_diameter_mm: 3.5}\n", "wall of at least one nozzle"),
    ("finger:\n  mcp: {diameter_mm: 16}\n", "MCP cylinder must fit"),
    ("fingers:\n  mf: {position_mm: [20, 84]}\n", "must not overlap"),
    ("finger:\n  pip_crease: {depth_mm: 15.8}\n", "hinge web"),
])
def test_cross_field_rules(params_copy, body, rule):
    (params_copy / "rule.yaml").write_text("schema_version: 1\nextends: v7\n" + body)
    with pytest.raises(ParamsError) as exc:
        load_design("rule", params_copy)
    assert any(rule in p.rule for p in exc.value.problems), [p.rule for p in exc.value.problems]


def test_missing_and_circular_extends(params_copy):
    _write(params_copy, "orphan", "schema_version: 1\nextends: v99\n")
    with pytest.raises(ParamsError) as exc:
        load_design("orphan", params_copy)
    [p] = _problems(exc)
    assert p.key == "extends" and p.value == "v99" and "must exist" in p.rule
    _write(params_copy, "a", "schema_version: 1\nextends: b\n")
    _write(params_copy, "b", "schema_version: 1\nextends: a\n")
    with pytest.raises(ParamsError) as exc:
        load_design("a", params_copy)
    assert "circular" in exc.value.problems[0].rule and "a -> b -> a" in exc.value.problems[0].rule


def test_malformed_yaml_and_duplicates(params_copy):
    _write(params_copy, "broken", "schema_version: 1\nextends: v7\npalm:\n  width_mm: [90\n")
    with pytest.raises(ParamsError) as exc:
        load_design("broken", params_copy)
    assert "malformed YAML" in exc.value.problems[0].rule and exc.value.problems[0].line
    _write(params_copy, "dup", "schema_version: 1\nextends: v7\npalm:\n  width_mm: 90\n  width_mm: 91\n")
    with pytest.raises(ParamsError) as exc:
        load_design("dup", params_copy)
    assert "duplicate key" in exc.value.problems[0].rule


def test_unknown_design_name_suggests():
    with pytest.raises(DesignNotFound) as exc:
        load_design("v77", PARAMS)
    assert "v7" in str(exc.value) and "dashcad list" in str(exc.value)


def test_design_outside_the_repo_extends_beside_then_params(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    _write(mine, "base", "schema_version: 1\nextends: v7\ndescription: my base\nfinger: {width_mm: 17}\n")
    path = _write(mine, "tweak", "schema_version: 1\nextends: base\nthumb: {inset_mm: 17}\n")
    d = load_design(str(path), PARAMS)
    assert d.params.finger.width_mm == 17 and d.params.thumb.inset_mm == 17
    assert [p.stem for p in d.resolved.chain][-3:] == ["v7", "base", "tweak"]


def test_params_hash_tracks_values_not_files(params_copy):
    _write(params_copy, "same", "schema_version: 1\nextends: v7\npalm: {width_mm: 92}\n")
    assert load_design("same", params_copy).params_hash == design("v7").params_hash
    _write(params_copy, "other", "schema_version: 1\nextends: v7\npalm: {width_mm: 93}\n")
    assert load_design("other", params_copy).params_hash != design("v7").params_hash


CHANGES = {  # changes of a validated design, checked by converting only what they change
    "label": {"materials": {"ninjaflex_edge_83a": {"name": "bad\u00e9!"}}},
    "unit": {"palm": {"width_mm": "90 cm"}},
    "two entries": {"fingers": {"if": {"position_mm": [1, "x"]}, "mf": {"orientation_deg": "y"}}},
    "schema order": {"palm": {"height_mm": -5, "width_mm": -5}},
    "rules": {"palm": {"width_mm": 41}},
    "valid": {"palm": {"width_mm": 90}, "finger": {"distal_length_mm": 30}},
}
WHOLE = {  # changes only a whole validation can judge
    "new entry": {"fingers": {"xx": {"position_mm": [0, 70], "orientation_deg": 0}}},
    "unknown key": {"palm": {"widht_mm": 90}},
    "family": {"family": "delta"},
}


@pytest.mark.parametrize("case", list(CHANGES) + list(WHOLE))
def test_a_change_is_checked_as_validating_the_merged_design_checks_it(case):
    """problems_with converts only the changed values (schema.rebuilt), and finds the
    problems validate() finds in the merged design, in its order, and its params."""
    base = design("v7")
    changes = {**CHANGES, **WHOLE}[case]
    merged = Resolved(merge(base.resolved.data, changes), base.resolved.origins, base.resolved.chain)
    try:
        params, want = validate(merged, "p", {base.family.name: base.family})[1], []
    except ParamsError as e:
        params, want = None, [p.render() for p in e.problems]
    assert [p.render() for p in problems_with(base, changes, "p")] == want
    assert bool(want) == (case not in ("valid",))
    fast = rebuilt(base.params, changes, (), Ctx(base.resolved.origins, "p"))
    if case in WHOLE:
        assert fast is None or case == "family"
    else:
        assert fast is not None  # the fast path was taken
        assert params is None or fast == params
