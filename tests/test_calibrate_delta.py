"""Delta calibration: vectorised kinematics, geometric calibration (acceptance: 3 mm
perturbations recovered within 0.2 mm, held-out error cut >= 10x), the written design used
by `delta ik / fk` and the MJCF, the learned correction, bad data through the CLI."""

from __future__ import annotations

import dataclasses
import json
import time

import mujoco
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, design

from dashcad.calibration.data import CalibrationDataError
from dashcad.cli import cli
from dashcad.errors import ParamsError
from dashcad.families import load_design
from dashcad.families.delta import kinematics as kin
from dashcad.families.delta.calibration import fit as dfit
from dashcad.families.delta.calibration import vkin
from dashcad.families.delta.calibration.robot import Robot, nominal_delta, robot_of
from dashcad.families.delta.calibration.synth import delta_rows


def run(*args, params=PARAMS):
    return CliRunner().invoke(cli, ["--params", str(params), *args], catch_exceptions=False)


NOMINAL = nominal_delta(design("delta-pp").params)


def param_errors(cal, truth) -> dict[str, float]:
    t = truth.delta
    e = {"L": cal.values["L"] - t.L, "k": cal.values["k"] - t.k, "s_b-s_p": cal.values["s_b-s_p"] - (t.s_b - t.s_p)}
    return e | {f"o{i + 1}": cal.offsets[i] - truth.offsets[i] for i in range(3)}


def test_vectorised_kinematics_match_the_familys():
    H = np.random.default_rng(0).uniform(0, 40, (40, 3))
    for d in (NOMINAL, NOMINAL.with_k(0.0), dataclasses.replace(NOMINAL, L=46.0, s_b=44.5, s_p=14.0, k=7.5)):
        P, ok = vkin.fk(d, H)
        assert ok.mean() > 0.9
        for h, p in zip(H[ok], P[ok], strict=True):
            assert np.max(np.abs(kin.fk(d, h) - p)) < 1e-9
            assert np.max(np.abs(kin.ik(d, p, check_limits=False) - vkin.ik(d, p)[0])) < 1e-9


def test_s_b_and_s_p_are_not_separately_identifiable():
    P, _ = vkin.fk(NOMINAL, np.random.default_rng(1).uniform(0, 40, (50, 3)))
    moved = dataclasses.replace(NOMINAL, s_b=NOMINAL.s_b + 2.5, s_p=NOMINAL.s_p + 2.5)
    assert np.nanmax(np.abs(vkin.ik(moved, P) - vkin.ik(NOMINAL, P))) < 1e-12


CORNER = (dataclasses.replace(NOMINAL, L=NOMINAL.L - 3, s_b=NOMINAL.s_b + 3, s_p=NOMINAL.s_p - 3, k=NOMINAL.k + 3),
          np.array([2.0, -2.0, 2.0]))


@pytest.mark.parametrize("seed,truth", [(0, None), (1, None), (2, None), (9, CORNER)])
def test_calibration_recovers_3_mm_perturbations_within_0_2_mm(seed, truth):
    """400 rows, 0.05 mm tracker noise, lengths perturbed by up to 3 mm (the last: every
    length at its 3 mm corner) and offsets by up to 2 mm: every identifiable length within
    0.2 mm, an honest uncertainty, the held-out (5-fold) error cut at least 10x."""
    rows, tr = delta_rows(NOMINAL, 400, 0.05, seed=seed, truth=truth)
    t0 = time.perf_counter()
    cal = dfit.calibrate(NOMINAL, rows)
    dt = time.perf_counter() - t0
    err = param_errors(cal, tr)
    assert max(abs(v) for v in err.values()) < 0.2, err
    assert all(abs(v) < 5 * cal.std[k] + 1e-3 for k, v in err.items()), (err, cal.std)
    ho = dfit.kfold(NOMINAL, rows, folds=5)
    assert ho.improvement >= 10 and ho.after_unsolved == 0
    print(f"\ndelta seed {seed}: fit {dt * 1000:.0f} ms, max length error {max(abs(v) for v in err.values()):.4f} mm, "
          f"held-out rms {ho.before_rms:.3f} -> {ho.after_rms:.4f} mm (x{ho.improvement:.1f})")


def test_written_calibration_drives_delta_ik_fk_and_the_mjcf(params_copy, tmp_path):
    data = tmp_path / "track.csv"
    r = run("calibrate", "synth", "delta-pp", "--rows", "300", "--noise", "0.05", "--seed", "4", "-o", str(data))
    assert r.exit_code == 0, r.output
    target = params_copy / "delta-pp-cal.yaml"
    r = run("calibrate", "delta", "delta-pp", str(data), "--write", str(target), "--json", params=params_copy)
    assert r.exit_code == 0, r.output
    report = json.loads(r.stdout)
    assert report["heldout"]["improvement"] >= 10
    d = load_design("delta-pp-cal", params_copy)
    cal = d.params.calibration
    assert cal.rows == 300 and len(cal.data_sha256) == 64 and cal.heldout_after_mm < 0.2
    rows, tr = delta_rows(NOMINAL, 300, 0.05, seed=4)  # the same truth the synth command drew
    assert abs(cal.leg_length_mm - tr.delta.L) < 0.2 and abs(cal.joint_offset_mm - tr.delta.k) < 0.2
    target_xyz = (4.0, -3.0, 56.0)
    out = json.loads(run("delta", "ik", "--json", "delta-pp-cal", "--", *map(str, target_xyz),
                         params=params_copy).stdout)
    h = np.array(out["actuators_mm"])
    true_h = kin.ik(tr.delta, target_xyz, check_limits=False) - tr.offsets  # what the real delta needs
    nominal_h = kin.ik(NOMINAL, target_xyz)
    assert np.max(np.abs(h - true_h)) < 0.1 < np.max(np.abs(nominal_h - true_h))
    assert "calibrated geometry" in out["model"]
    back = json.loads(run("delta", "fk", "delta-pp-cal", *map(str, h), "--json", params=params_copy).stdout)
    assert np.allclose(back["platform_mm"], target_xyz, atol=1e-6)
    # the MJCF is the delta as built: commanded to the calibrated IK, its platform reaches the target
    s = d.family.session(d)
    from dashcad.render import compile_visual
    m = compile_visual(s.model(), look=False)
    md = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, md, 0)
    md.ctrl[:] = h / 1000.0
    for _ in range(int(0.75 / m.opt.timestep)):
        mujoco.mj_step(m, md)
    base = m.body("base").id
    R = md.xmat[base].reshape(3, 3)
    got = R.T @ (md.site("ee").xpos - md.xpos[base]) * 1000.0
    assert np.linalg.norm(got - target_xyz) < 0.5
    # the printed parts are the design's own: nothing to reprint
    diff = json.loads(run("diff", "delta-pp", "delta-pp-cal", "--json", params=params_copy).stdout)
    assert diff["reprint"] == [] and {p["verdict"] for p in diff["parts"]} == {"identical"}
    assert diff["simulation"] and all(c["key"].startswith("calibration") or c["key"] == "description"
                                      for c in diff["parameters"])


def test_learned_correction_is_stored_checked_and_used(params_copy, tmp_path):
    pytest.importorskip("sklearn", reason="the learned correction's training needs scikit-learn (extra 'learn')")
    from dashcad.families.delta.calibration import learned
    rows, _ = delta_rows(NOMINAL, 600, 0.05, seed=7, compliance_mm=1.0)
    train, test = rows.subset(np.arange(400)), rows.subset(np.arange(400, 600))
    cal = dfit.calibrate(NOMINAL, train)
    net = learned.fit_correction(cal.delta, cal.offsets, train, hidden=(64, 64), max_iter=200)
    geo, both = Robot(cal.delta, cal.offsets, None, ""), Robot(cal.delta, cal.offsets, net, "")

    def rms(robot):
        P, ok = robot.positions(test.H)
        return float(np.sqrt(np.mean(np.sum((P[ok] - test.X[ok]) ** 2, axis=1))))

    assert rms(both) < 0.3 * rms(geo)  # the compliance the rigid geometry cannot represent
    h = both.commands(test.X[:40])
    ok = np.isfinite(h).all(axis=1)  # NaN: a target at the edge the calibrated geometry cannot reach
    P, solved = both.positions(h[ok])
    err = np.linalg.norm(P[solved] - test.X[:40][ok][solved], axis=1)
    assert ok.mean() > 0.8 and solved.mean() > 0.9 and err.max() < 1e-6  # the exact inverse
    assert np.array_equal(learned.MLP.from_bytes(net.to_bytes())(test.H), net(test.H))
    print(f"\nlearned correction 64x64: held-out rms {rms(geo):.3f} mm (geometry) -> {rms(both):.3f} mm")
    # through the CLI: stored beside the design with its hash, used by delta ik, refused when edited
    data = tmp_path / "c.csv"
    data.write_text(train.subset(np.arange(200)).to_csv())
    target = params_copy / "delta-learned.yaml"
    r = run("calibrate", "delta", "delta-pp", str(data), "--learned", "--hidden", "16,16", "--epochs", "50",
            "--folds", "2", "--write", str(target), params=params_copy)
    assert r.exit_code == 0, r.output
    npz = params_copy / "delta-learned.correction.npz"
    d = load_design("delta-learned", params_copy)
    assert d.params.calibration.learned.file == npz.name and npz.is_file()
    robot = robot_of(d)
    assert robot.net is not None
    out = json.loads(run("delta", "ik", "delta-learned", "0", "0", "56", "--json", params=params_copy).stdout)
    assert "learned correction" in out["model"]
    assert np.allclose(out["actuators_mm"], robot.command((0.0, 0.0, 56.0)), atol=1e-9)
    npz.write_bytes(npz.read_bytes() + b"edited")
    with pytest.raises(ParamsError, match="calibration.learned.file"):
        load_design("delta-learned", params_copy)


def test_training_without_scikit_learn_says_how_to_install_it(monkeypatch):
    from dashcad.errors import DashcadError
    from dashcad.families.delta.calibration import learned
    monkeypatch.setitem(__import__("sys").modules, "sklearn.neural_network", None)  # as if not installed
    rows, _ = delta_rows(NOMINAL, 50, 0.05, seed=1)
    with pytest.raises(DashcadError, match=r"dashcad\[learn\]"):
        learned.fit_correction(NOMINAL, np.zeros(3), rows, hidden=(4,), max_iter=1)


def _bad(tmp_path, text, *extra):
    data = tmp_path / "bad.csv"
    data.write_text(text)
    target = tmp_path / "never.yaml"
    r = run("calibrate", "delta", "delta-pp", str(data), "--write", str(target), *extra)
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output and not target.exists()
    return r.stderr


def test_bad_delta_data_exits_2_naming_lines_and_columns(tmp_path):
    assert "column z: missing" in _bad(tmp_path, "h1,h2,h3,x,y\n1,2,3,4,5\n")
    assert "column w: not a column" in _bad(tmp_path, "h1,h2,h3,x,y,z,w\n1,2,3,4,5,6,7\n")
    err = _bad(tmp_path, "h1,h2,h3,x,y,z\n1,2,3,4,5,6\n1,nan,3,4,5,6\n1,2,3,a,5,6\n")
    assert "column h2; line 3: NaN" in err and "column x; line 4: text in a number column" in err
    assert "column h3; line 2: outside the usable travel [0, 40] mm" in _bad(tmp_path, "h1,h2,h3,x,y,z\n1,2,45,4,5,6\n")
    rows, _ = delta_rows(NOMINAL, 5, 0.0, seed=0)
    assert "5 rows for the 6 parameters" in _bad(tmp_path, rows.to_csv())
    # the actuators always moved together: the platform never left the axis, k and L are confounded
    h = np.repeat(np.linspace(2, 38, 40)[:, None], 3, axis=1)
    P, _ = vkin.fk(NOMINAL, h)
    err = _bad(tmp_path, dfit.DeltaRows(h, P).to_csv())
    assert "columns h1, h2, h3: the actuators move along only 1 independent direction" in err
    # never moved at all, the tracker's noise on the positions (the fit would pin an offset at its bound)
    rng = np.random.default_rng(0)
    still = dfit.DeltaRows(np.full((40, 3), 10.0), vkin.fk(NOMINAL, np.full((40, 3), 10.0))[0]
                           + rng.normal(0, 0.5, (40, 3)))
    assert "the actuators never move" in _bad(tmp_path, still.to_csv())
    r = run("calibrate", "delta", "v5", str(tmp_path / "bad.csv"))
    assert r.exit_code == 2 and "dashcad calibrate fit" in r.stderr
    with pytest.raises(CalibrationDataError):
        dfit.kfold(NOMINAL, rows, folds=5)
