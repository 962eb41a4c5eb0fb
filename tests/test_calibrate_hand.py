"""Hand calibration (thesis eq. 5.1, 5.2, Table 5.1): fit, apply, inverse, units, ticks,
teleoperation, write-back, the simulator following it, and bad data through the CLI."""

from __future__ import annotations

import json
import math
import time

import mujoco
import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import PARAMS, design

from dashcad.build import BuildOptions, build
from dashcad.calibration.data import CalibrationDataError, ClampWarning, read_table
from dashcad.cli import cli
from dashcad.export.mjcf import read_command_map
from dashcad.families import load_design
from dashcad.families.hand.calibration import apply as ap
from dashcad.families.hand.calibration.fit import fit
from dashcad.families.hand.calibration.rows import COLUMNS, HandRows, MotorDrive, denormalise_joints, rows_from_table
from dashcad.families.hand.calibration.setup import setup_of
from dashcad.families.hand.calibration.synth import hand_rows
from dashcad.families.hand.calibration.weights import JOINTS, POOLED, Weights, design_weights
from dashcad.families.hand.schema import ALL_FINGERS

V1_V5 = ("v1", "v2", "v3", "v4", "v5")
TABLE_5_1 = ("w1", "w2", "w3", "w4", "w5", "w6", "b1", "b2", "b3", "b4")


def run(*args, params=PARAMS, input=None):
    return CliRunner().invoke(cli, ["--params", str(params), *args], input=input, catch_exceptions=False)


def weights_of(name: str) -> Weights:
    return Weights.of(design(name).params.calibration)


def eq_5_1_5_2(c, q):
    """The thesis's equations written out, from a design's stored calibration block."""
    s, f, p, d = q.T
    return np.column_stack([c.w1 * s + c.w3 * f + c.b1, c.w2 * s + c.w4 * f + c.b2,
                            (c.w5 * p + c.b3) / 2 + (c.w6 * d + c.b4) / 2])


def cells(values) -> list[str]:
    return [repr(float(v)) for v in values]


def table(rows: HandRows, name="data.csv"):
    return read_table(rows.to_csv().encode(), name)


# ----------------------------------------------------------------------------- fit


@pytest.mark.parametrize("per_finger", [False, True])
def test_fit_recovers_table_5_1_v5_weights_within_0_03(per_finger):
    truth = weights_of("v5")
    rows = rows_from_table(table(hand_rows(truth, 1000, 0.02, seed=11)), fingers=ALL_FINGERS)
    t0 = time.perf_counter()
    res = fit(rows, per_finger=per_finger, prior=truth)
    dt = time.perf_counter() - t0
    worst = max(abs(getattr(w, k) - getattr(truth, k)) for w in res.weights.values() for k in TABLE_5_1)
    assert worst < 0.03
    assert all(abs(w.b34 - truth.b34) < 0.03 for w in res.weights.values())
    assert len(res.weights) == (4 if per_finger else 1) and res.n == 4000
    assert all(s.r2 > 0.95 and s.cond < 20 for st in res.stats.values() for s in st)
    # the thesis's convention b3 = b4 meets 0.03 too for v5 (its b3 - b4 is only -0.02)
    eq = fit(rows, per_finger=per_finger)
    assert all(w.b3 == w.b4 and abs(w.b3 - truth.b3) < 0.03 for w in eq.weights.values())
    print(f"\nv5, 4 x 1000 rows, 2 % noise, {'per finger' if per_finger else 'pooled'}: max weight error "
          f"{worst:.4f}, fit {dt * 1000:.1f} ms, R^2 {[round(v, 4) for v in res.overall()[0]]}")


def test_b3_and_b4_are_identified_only_as_their_sum():
    truth = weights_of("v4")  # b3 = -0.05, b4 = -0.30
    rows = hand_rows(truth, 300, 0.0, seed=1)
    other = Weights(**{**truth.as_dict(), "b3": truth.b3 + 0.2, "b4": truth.b4 - 0.2})
    assert np.array_equal(ap.apply(truth, rows, clamp_to_range=False).raw,
                          ap.apply(other, rows, clamp_to_range=False).raw)
    kept = fit(rows, prior=truth).weights[POOLED]
    assert kept.b3 == pytest.approx(truth.b3, abs=1e-9) and kept.b4 == pytest.approx(truth.b4, abs=1e-9)


def test_rich_model_recovers_the_mcp_terms_on_motor_2():
    truth = Weights(**{**weights_of("v5").as_dict(), "w7": 0.12, "w8": -0.08})
    rows = hand_rows(truth, 1000, 0.02, seed=5)
    rich, thesis = fit(rows, model="rich", prior=truth), fit(rows, prior=truth)
    w = rich.weights[POOLED]
    assert abs(w.w7 - 0.12) < 0.03 and abs(w.w8 + 0.08) < 0.03
    assert rich.stats[POOLED][2].r2 > thesis.stats[POOLED][2].r2 + 0.02
    assert thesis.weights[POOLED].w7 == 0.0


# ----------------------------------------------------------------------------- apply, inverse


@pytest.mark.parametrize("name", V1_V5)
def test_apply_reproduces_eq_5_1_and_5_2(name):
    cal = design(name).params.calibration
    q = np.random.default_rng(0).uniform(0, 1, (2000, 4))
    out = ap.apply(Weights.of(cal), q, clamp_to_range=False)
    assert np.max(np.abs(out.raw - eq_5_1_5_2(cal, q))) < 1e-9
    text = "finger,mcp_side,mcp_fwd,pip,dip\n" + "".join(f"if,{','.join(repr(float(v)) for v in r)}\n" for r in q[:50])
    r = run("calibrate", "apply", name, "-", "--json", input=text)
    got = np.array([[row[m] for m in ("motor0", "motor1", "motor2")] for row in json.loads(r.stdout)["rows"]])
    assert np.max(np.abs(got - np.clip(eq_5_1_5_2(cal, q[:50]), 0, 1))) < 1e-9


def test_apply_clamps_with_a_warning_naming_the_line():
    w = weights_of("v5")
    text = "finger,mcp_side,mcp_fwd,pip,dip\nif,0.5,0.5,0.5,0.5\nif,1,1,0,0\n"
    r = run("calibrate", "apply", "v5", "-", input=text)
    assert r.exit_code == 0
    assert "warning:" in r.stderr and "line 3 motor0" in r.stderr and "line 2" not in r.stderr
    values = [list(map(float, line.split(",")[1:])) for line in r.stdout.splitlines()[1:]]
    assert min(min(v) for v in values) == 0.0 and values[0] == pytest.approx(eq_5_1_5_2(w, np.full((1, 4), 0.5))[0])


def test_inverse_is_exact_for_the_mcp_and_least_norm_or_coupled_for_pip_dip():
    w = weights_of("v5")
    q = np.random.default_rng(4).uniform(0, 1, (500, 4))
    m = ap.apply(w, q, clamp_to_range=False).raw
    inv = ap.inverse(w, m)
    assert np.max(np.abs(inv.joints[:, :2] - q[:, :2])) < 1e-12 and inv.exact == (True, True, False, False)
    assert np.max(np.abs(ap.apply(w, inv.joints, clamp_to_range=False).raw - m)) < 1e-12  # on eq. 5.2's line
    qc = q.copy()
    qc[:, 3] = 0.8 * qc[:, 2]
    inv = ap.inverse(w, ap.apply(w, qc, clamp_to_range=False).raw, coupling=0.8)
    assert np.max(np.abs(inv.joints - qc)) < 1e-12
    singular = Weights(**{**w.as_dict(), "w1": 0.5, "w3": 0.25, "w2": 1.0, "w4": 0.5})
    inv = ap.inverse({"th": singular, "if": w}, np.full((2, 3), 0.3), ["th", "if"])
    assert np.all(np.isnan(inv.joints[0])) and np.all(np.isfinite(inv.joints[1]))
    assert any("finger th" in n and "not invertible" in n for n in inv.notes)
    r = run("calibrate", "apply", "v5", "--inverse", "-", input="finger,motor0,motor1,motor2\nif,0.3,0.4,0.3\n")
    assert r.exit_code == 0 and "not separately invertible" in r.stderr
    assert r.stdout.splitlines()[0] == "finger,mcp_side,mcp_fwd,pip,dip"


# ----------------------------------------------------------------------------- units, ticks, teleop


def test_units_deg_rad_and_ticks_read_back_the_same_rows():
    d = design("v5")
    s = setup_of(d.params)
    rows = hand_rows(weights_of("v5"), 40, 0.01, seed=6)
    drive = MotorDrive(s.spans_rad, zero_tick=(100.0, 5000.0, -300.0), direction=(1, -1, 1), tick_limits=(-9999, 9999))
    jd = denormalise_joints(rows.joints, "deg", s.ranges_deg)
    text = "\n".join([",".join(COLUMNS)] + [",".join([f, *cells(a), *cells(b)]) for f, a, b in
                                            zip(rows.finger, jd, drive.ticks(rows.motors), strict=True)]) + "\n"
    back = rows_from_table(read_table(text.encode()), joint_units="deg", motor_units="ticks",
                           ranges_deg=s.ranges_deg, drive=drive)
    assert np.allclose(back.joints, rows.joints, atol=1e-12) and np.allclose(back.motors, rows.motors, atol=1e-12)
    jr = np.radians(jd)
    mr = rows.motors * np.asarray(s.spans_rad)
    text = "\n".join([",".join(COLUMNS)] + [",".join([f, *cells(a), *cells(b)]) for f, a, b in
                                            zip(rows.finger, jr, mr, strict=True)]) + "\n"
    back = rows_from_table(read_table(text.encode()), joint_units="rad", motor_units="rad",
                           ranges_deg=s.ranges_deg, drive=MotorDrive(s.spans_rad))
    assert np.allclose(back.joints, rows.joints, atol=1e-12) and np.allclose(back.motors, rows.motors, atol=1e-12)


def test_goal_ticks_follow_the_servo_resolution_and_clamp():
    drive = MotorDrive((math.pi, math.pi / 2, 2 * math.pi), zero_tick=(2048, 1024, 0))
    t = ap.goal_ticks(np.array([[0.0, 0.0, 0.0], [0.5, 1.0, 0.25]]), drive)
    assert t.ticks.tolist() == [[2048, 1024, 0], [2048 + 1024, 1024 + 1024, 1024]]  # 4096 ticks per turn
    with pytest.warns(ClampWarning, match="line 3"):
        t = ap.goal_ticks(np.array([[0.1, 0.1, 0.1], [1.0, 0.5, 1.0]]), drive)
    assert t.ticks[1, 0] == 4095 and {(c.line, c.column) for c in t.clamped} == {(3, "motor0"), (3, "motor2")}
    # the design's drive through the CLI: zero ticks, 4096 per turn, the spans of the model
    s = setup_of(design("v5").params)
    r = run("calibrate", "apply", "v5", "--ticks", "-", input="finger,mcp_side,mcp_fwd,pip,dip\nif,0.5,0.5,0.5,0.5\n")
    m = np.array([float(v) for v in r.stdout.splitlines()[1].split(",")[1:4]])
    goals = [int(v) for v in r.stdout.splitlines()[1].split(",")[4:]]
    assert goals == [round(x) for x in m * np.asarray(s.spans_rad) * 4096 / (2 * math.pi)]


def test_teleop_maps_the_glove_before_the_model(params_copy):
    (params_copy / "tel.yaml").write_text(
        "schema_version: 1\nextends: v5\nteleop:\n  mcp_side: {scale: 2.0, offset_deg: 0}\n"
        "  fingers: {th: {pip: {scale: 1.0, offset_deg: 10}}}\n")
    d = load_design("tel", params_copy)
    rng = setup_of(d.params).ranges_deg
    glove = "finger,mcp_side,mcp_fwd,pip,dip\nif,10,0,20,20\nth,10,0,20,20\nif,40,0,20,20\n"
    r = run("calibrate", "apply", "tel", "--from-glove", "--json", "-", params=params_copy, input=glove)
    out = json.loads(r.stdout)
    q = [[t[j] for j in JOINTS] for t in out["joint_targets"]]

    def norm(j, deg):
        return (deg - rng[j][0]) / (rng[j][1] - rng[j][0])

    assert q[0] == pytest.approx([norm("mcp_side", 20), norm("mcp_fwd", 0), norm("pip", 20), norm("dip", 20)])
    assert q[1][2] == pytest.approx(norm("pip", 30))  # the thumb's own offset
    assert q[2][0] == 1.0 and "line 4 mcp_side" in r.stderr  # 80 deg exaggerated beyond the joint: clamped
    assert out["rows"][0]["motor0"] == pytest.approx(max(0.0, eq_5_1_5_2(weights_of("v5"), np.array([q[0]]))[0, 0]))


# ----------------------------------------------------------------------------- write-back, simulator


def _mjcf_command_map(folder, name):
    """What a controller reads from the built MJCF: actuator -> (offset, coefficients)."""
    m = mujoco.MjModel.from_xml_path(str(folder / f"sim/dash_{name}.xml"))
    cm = read_command_map(m)
    return {mc.actuator: (mc.offset_rad, mc.coefs) for mc in cm.motors}, cm, m


def _expected(w: Weights, s, finger: str, k: int) -> tuple[float, dict[str, float]]:
    """motor_rad = span * (eq. 5.1 / 5.2 of the normalised joints), un-normalised by hand."""
    A, c = w.matrix()
    rr, span = s.ranges_rad, s.spans_rad[k]
    coefs = {f"{finger}_{j}": span * A[k, i] / (rr[j][1] - rr[j][0]) for i, j in enumerate(JOINTS) if A[k, i]}
    offset = span * (c[k] - sum(A[k, i] * rr[j][0] / (rr[j][1] - rr[j][0]) for i, j in enumerate(JOINTS)))
    return offset, coefs


def test_fit_write_then_rebuild_uses_the_new_coefficients(params_copy, tmp_path):
    truth = Weights(**{**weights_of("v5").as_dict(), "w1": -0.5, "w4": 0.8, "w7": 0.1})
    data = tmp_path / "run.csv"
    data.write_text(hand_rows(truth, 400, 0.01, seed=3).to_csv())
    target = params_copy / "v5-cal.yaml"
    r = run("calibrate", "fit", "v5", str(data), "--model", "rich", "--write", str(target), params=params_copy)
    assert r.exit_code == 0, r.output
    d = load_design("v5-cal", params_copy)
    cal = d.params.calibration
    assert cal.data_sha256 == read_table(data).sha256 and cal.rows == 1600 and cal.model.value == "rich"
    assert abs(cal.w7 - 0.1) < 0.03 and abs(cal.w1 + 0.5) < 0.03 and cal.b34 == pytest.approx(cal.b3 + cal.b4, abs=2e-6)
    res = build(d, BuildOptions(out_dir=tmp_path / "out", only="sim", collision="hull", preview=False))
    s = setup_of(d.params)
    w = design_weights(cal)[POOLED]
    read, cm, m = _mjcf_command_map(res.out, "v5-cal")
    model = d.family.session(d).model()
    model_cm = model.command_map
    tendons_follow = model.transmission is not None and model.transmission.source.startswith("calibration")
    assert [mc.actuator for mc in cm.motors] == [mc.actuator for mc in model_cm.motors]
    assert cm.ticks_per_rev == 4096 and [t.joint for t in cm.joints] == [t.joint for t in model_cm.joints]
    for f in ALL_FINGERS:
        for k in range(3):
            offset, coefs = read[f"{f}_m{k}"][:2]
            want_offset, want = _expected(w, s, f, k)
            assert offset == pytest.approx(want_offset, rel=1e-6, abs=1e-9)
            assert coefs == pytest.approx(want, rel=1e-6)
            if tendons_follow:  # the force transmission, while it is the calibration's own linear map
                tid = m.tendon(f"{f}_t{k}").id
                adr, n = m.tendon_adr[tid], m.tendon_num[tid]
                got = {m.joint(m.wrap_objid[i]).name: m.wrap_prm[i] for i in range(adr, adr + n)}
                assert got == pytest.approx(want)
    assert "mcp_side" in "".join(read["if_m2"][1])  # the rich model's MCP term reached motor 2
    act = yaml.safe_load((res.out / "sim/actuation.yaml").read_text())["command_map"]
    if_m2 = next(mo for mo in act["motors"] if mo["actuator"] == "if_m2")
    yaml_coefs = dict(zip(if_m2["joints"], if_m2["coefficients"], strict=True))
    assert yaml_coefs == pytest.approx(read["if_m2"][1], rel=1e-8, abs=1e-9)
    # the parent's diff: the calibration and the simulation's command map changed, nothing to reprint
    r = run("diff", "v5", "v5-cal", "--json", params=params_copy)
    diff = json.loads(r.stdout)
    assert diff["reprint"] == [] and {p["verdict"] for p in diff["parts"]} == {"identical"}
    assert {c["key"].split(".")[0] for c in diff["parameters"]} == {"calibration", "description"}
    assert any(c["key"].startswith("command if_m2 if_mcp_side") for c in diff["simulation"])
    # never overwritten: the same target again is refused, and the file is unchanged
    before = target.read_bytes()
    r = run("calibrate", "fit", "v5", str(data), "--write", str(target), params=params_copy)
    assert r.exit_code == 2 and "already exists" in r.stderr and target.read_bytes() == before


def test_per_finger_fit_gives_each_finger_its_command_map(params_copy, tmp_path):
    weights = {f: Weights(**{**weights_of("v5").as_dict(), "w1": -0.4 - 0.1 * i}) for i, f in enumerate(ALL_FINGERS)}
    data = tmp_path / "pf.csv"
    data.write_text(hand_rows(weights, 300, 0.005, seed=2).to_csv())
    png = tmp_path / "parity.png"
    r = run("calibrate", "fit", "v5", str(data), "--per-finger", "--png", str(png), "--write",
            str(params_copy / "pf.yaml"), params=params_copy)
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 5000
    d = load_design("pf", params_copy)
    assert d.params.calibration.per_finger and set(d.params.calibration.fingers) == set(ALL_FINGERS)
    cm = d.family.session(d).model().command_map
    w1 = {m.group: m.coefs[f"{m.group}_mcp_side"] for m in cm.motors if m.index == 0}
    assert w1["th"] > w1["if"] > w1["mf"] > w1["rf"]  # w1 grew more negative finger by finger
    s = setup_of(d.params)
    for i, f in enumerate(ALL_FINGERS):
        assert d.params.calibration.fingers[f].w1 == pytest.approx(-0.4 - 0.1 * i, abs=0.01)
        own = Weights.of(d.params.calibration.fingers[f])
        assert w1[f] == pytest.approx(_expected(own, s, f, 0)[1][f"{f}_mcp_side"])


def test_real_size_run_through_the_cli(tmp_path):
    """The README's run: 1000 synthetic rows per finger of v5, fitted per finger."""
    data = tmp_path / "v5-synth.csv"
    r = run("calibrate", "synth", "v5", "--rows", "1000", "--noise", "0.02", "--seed", "1", "-o", str(data))
    assert r.exit_code == 0 and "4000 rows" in r.stderr
    r = run("calibrate", "fit", "v5", str(data), "--per-finger", "--json")
    out = json.loads(r.stdout)
    assert out["rows"] == 4000 and min(out["r2"]) > 0.95
    truth = weights_of("v5")
    assert max(abs(w[k] - getattr(truth, k)) for w in out["weights"].values() for k in TABLE_5_1) < 0.03
    print(f"\nreal-size run: 4000 rows, fit {out['fit_time_s'] * 1000:.1f} ms, R^2 {out['r2']}")


# ----------------------------------------------------------------------------- bad data


HEADER = ",".join(COLUMNS)
GOOD = ["if,0.1,0.2,0.3,0.4,0.5,0.4,0.3", "if,0.5,0.6,0.7,0.8,0.3,0.5,0.2", "th,0.9,0.1,0.2,0.3,0.1,0.2,0.4"]


def _bad(tmp_path, text, *extra):
    data = tmp_path / "bad.csv"
    data.write_text(text)
    target, png = tmp_path / "never.yaml", tmp_path / "never.png"
    r = run("calibrate", "fit", "v5", str(data), "--write", str(target), "--png", str(png), *extra)
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output and not target.exists() and not png.exists()
    return r.stderr


@pytest.mark.parametrize("header,named", [
    ("finger,mcp_side,mcp_fwd,pip,dip,motor0,motor1", "column motor2: missing"),
    (HEADER + ",temperature", "column temperature: not a column"),
])
def test_missing_or_extra_column(tmp_path, header, named):
    n = header.count(",") + 1
    body = "".join(",".join((r.split(",") + ["20.5"])[:n]) + "\n" for r in GOOD)
    assert named in _bad(tmp_path, header + "\n" + body)


@pytest.mark.parametrize("line,col,value,needle", [
    (3, "pip", "nan", "NaN"),
    (4, "motor0", "abc", "text in a number column"),
    (2, "dip", "", "empty cell"),
    (3, "mcp_fwd", "1.2", "outside [0, 1]"),
    (4, "motor2", "-0.1", "outside [0, 1]"),
])
def test_bad_cells_name_their_line_and_column(tmp_path, line, col, value, needle):
    recs = [r.split(",") for r in GOOD]
    recs[line - 2][COLUMNS.index(col)] = value
    err = _bad(tmp_path, HEADER + "\n" + "\n".join(",".join(r) for r in recs) + "\n")
    assert f"column {col}; line {line}: {needle}" in err


def test_angles_outside_the_declared_units_range(tmp_path):
    rng = setup_of(design("v5").params).ranges_deg
    text = HEADER + f"\nif,10,10,{rng['pip'][1] + 5},10,20,20,20\nif,-70,0,0,0,20,20,20\n"
    err = _bad(tmp_path, text, "--units", "deg")
    assert f"column pip; line 2: outside pip's range [{rng['pip'][0]:.4g}, {rng['pip'][1]:.4g}] deg" in err
    assert "column mcp_side; line 3" in err


def test_too_few_rows_and_rank_deficient_data(tmp_path):
    w = weights_of("v5")
    assert "2 rows for the 3 parameters of motor0" in _bad(tmp_path, hand_rows(w, 2, 0.0, fingers=("if",)).to_csv())
    rows = hand_rows(w, 200, 0.01, seed=0)
    J = rows.joints.copy()
    J[:, 0] = 0.5  # the MCP never moved sideways
    err = _bad(tmp_path, HandRows(rows.finger, J, rows.motors).to_csv())
    assert "column mcp_side: never moves" in err and "motor0, motor1" in err
    J = rows.joints.copy()
    J[rows.finger == "mf", 1] = 0.2  # one finger's MCP never flexed: a per-finger fit names it
    err = _bad(tmp_path, HandRows(rows.finger, J, rows.motors).to_csv(), "--per-finger")
    assert "finger mf; column mcp_fwd: never moves" in err
    J = rows.joints.copy()
    J[:, 3] = J[:, 2]  # PIP and DIP always together
    with pytest.raises(CalibrationDataError) as e:
        fit(HandRows(rows.finger, J, rows.motors))
    assert e.value.columns == {"pip", "dip"} and "moves together" in str(e.value)


def test_every_problem_is_reported_at_once(tmp_path):
    recs = [r.split(",") for r in GOOD] + [["if", "0.1", "0.2"]]
    recs[0][3] = "x"
    recs[1][0] = "pinky"
    recs[2][4] = "1e308"  # a value out of range beside cells that are not numbers: all of them at once
    err = _bad(tmp_path, HEADER + "\n" + "\n".join(",".join(r) for r in recs) + "\n")
    assert "4 problems" in err and "line 5: wrong number of fields" in err and "'pinky'" in err
    assert "column dip; line 4: outside [0, 1] (e.g. 1e+308)" in err


def test_other_families_and_bad_options_exit_2(tmp_path):
    r = run("calibrate", "fit", "delta-pp", str(tmp_path / "x.csv"))
    assert r.exit_code == 2 and "dashcad calibrate delta" in r.stderr
    r = run("calibrate", "synth", "parallelogram-coupons", "--rows", "3", "--noise", "0")
    assert r.exit_code == 2 and "nothing to calibrate" in r.stderr
    r = run("calibrate", "fit", "v5", str(tmp_path / "missing.csv"))
    assert r.exit_code == 2 and "cannot read" in r.stderr


def test_drive_and_teleop_blocks_are_checked(params_copy):
    (params_copy / "bad.yaml").write_text("schema_version: 1\nextends: v5\ndrive:\n  direction: [1, 0, -1]\n"
                                          "  fingers: {pinky: {zero_tick: [0, 0, 0]}}\nteleop:\n"
                                          "  mcp_side: {scale: 20, offset_deg: 0}\n")
    r = run("show", "bad", params=params_copy)
    assert r.exit_code == 2
    for key in ("drive.direction", "drive.fingers.pinky", "teleop.mcp_side.scale"):
        assert key in r.stderr
