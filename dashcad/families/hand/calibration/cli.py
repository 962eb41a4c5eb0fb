"""``dashcad calibrate fit / apply``: the hand's joint -> motor model from the command line.
The CLI adds these to its ``calibrate`` group and passes ``load`` in the context object."""

from __future__ import annotations

import json
import math
import time
import warnings
from pathlib import Path

import click
import numpy as np

from dashcad.argtypes import Number
from dashcad.calibration.data import CalibrationDataError, ClampWarning, columns, range_problems, read_table, to_csv
from dashcad.calibration.parity import Panel, parity_png
from dashcad.calibration.writeback import check_target, write_design
from dashcad.errors import DashcadError
from dashcad.families.hand.calibration import apply as ap
from dashcad.families.hand.calibration.fit import fit, report
from dashcad.families.hand.calibration.rows import (
    INPUT_COLUMNS,
    JOINT_UNITS,
    UNITS,
    HandRows,
    finger_check,
    ranges_in,
    rows_from_table,
    split_units,
)
from dashcad.families.hand.calibration.setup import HandSetup, setup_of
from dashcad.families.hand.calibration.store import calibration_block
from dashcad.families.hand.calibration.weights import JOINTS, MOTORS
from dashcad.render import checked_png_path

FAMILY = "dash_hand"
TICK_COLUMNS = ("goal0", "goal1", "goal2")


def hand_design(obj, name: str, command: str):
    d = obj["load"](name)
    if d.family.name != FAMILY:
        cal = d.family.calibration
        offer = ", ".join(f"'dashcad calibrate {c.name}'" for c in cal.commands) if cal else "none"
        raise DashcadError(f"{d.name} is a {d.family.name} design: 'calibrate {command}' is the hand's joint -> motor "
                           f"model\n  fix:  calibrate it with {offer}")
    return d


def _echo_warnings(caught) -> None:
    for w in caught:
        if issubclass(w.category, ClampWarning):
            click.echo(f"warning: {w.message}", err=True)


@click.command("fit", short_help="Fit the hand's joint -> motor model (eq. 5.1, 5.2) to tracked data.")
@click.argument("design")
@click.argument("data")
@click.option("--write", "write", metavar="FILE", help="Store the fit in a new design file FILE that extends DESIGN.")
@click.option("--per-finger", is_flag=True, help="Fit each finger's own weights (default: one set for all).")
@click.option("--model", type=click.Choice(["thesis", "rich"]), default="thesis", show_default=True,
              help="rich: motor 2 also depends on mcp_side, mcp_fwd (w7, w8).")
@click.option("--units", type=click.Choice(UNITS), default="norm", show_default=True,
              help="Units of the data: norm ([0, 1]), deg or rad (joints and motors), ticks (motors in servo "
                   "ticks, joints in deg).")
@click.option("--joint-units", type=click.Choice(JOINT_UNITS), default=None, help="Override the joints' unit.")
@click.option("--png", "png", metavar="FILE", help="Parity plot (model against data) per motor.")
@click.option("--json", "as_json", is_flag=True)
@click.pass_obj
def fit_cmd(obj, design, data, write, per_finger, model, units, joint_units, png, as_json) -> None:
    """Fit the hand's joint -> motor model (thesis eq. 5.1, 5.2) to DATA.

    DATA has the columns finger,mcp_side,mcp_fwd,pip,dip,motor0,motor1,motor2 ('-' reads
    stdin). Prints the weights with standard errors and, per motor, residuals, R^2 and the
    condition number; --write stores them in a new design file."""
    d = hand_design(obj, design, "fit")
    target = check_target(write) if write else None
    picture = checked_png_path(png) if png else None
    s = setup_of(d.params)
    ju, mu = split_units(units, joint_units)
    table = read_table(data)
    rows = _read(table, s, ju, mu, True)
    t0 = time.perf_counter()
    pooled = fit(rows, model=model, prior=s.weights, source=table.label)
    own = fit(rows, per_finger=True, model=model, prior=s.weights, source=table.label) if per_finger else None
    dt = time.perf_counter() - t0
    used = own or pooled
    written = None
    if target:
        block = calibration_block(pooled, own, table, ju if ju == mu else f"joints {ju}, motors {mu}")
        written = write_design(d, target, {"calibration": block}, _comments(d, table, used), _description(d, used),
                               obj["load"])
    if picture:
        _parity(used, rows, picture)
    _fit_output(d, used, s, dt, as_json, picture, target, written)


def _read(table, s: HandSetup, ju: str, mu: str, with_motors: bool) -> HandRows:
    drive = s.drive(mu)
    if mu == "ticks" and drive is None:
        raise DashcadError("the design has no drive block or motor ticks_per_rev, so ticks cannot be read\n"
                           "  fix:  add them (templates/dash-hand.yaml: drive, rigid.motor.ticks_per_rev)")
    return rows_from_table(table, with_motors=with_motors, joint_units=ju, motor_units=mu, ranges_deg=s.ranges_deg,
                           drive=drive, fingers=s.fingers)


def _comments(d, table, res) -> list[str]:
    return [f"Calibration of {d.name} fitted by 'dashcad calibrate fit' ({res.model} model, "
            f"{'per finger' if res.per_finger else 'pooled'}) from {Path(table.label).name}",
            f"({res.n} rows, sha256 {table.sha256}). Only the calibration differs from {d.name}:",
            f"'dashcad diff {d.name} <this file>' shows it (nothing to reprint)."]


def _description(d, res) -> str:
    return f"{d.params.description} (calibrated: {res.model} model, {res.n} rows)"


def _parity(res, rows: HandRows, path) -> None:
    measured = res.predicted + res.residuals
    panels = [Panel(f"{m} (normalised)", measured[:, k], res.predicted[:, k], rows.finger,
                    f"R^2 {r2:.4f}, rmse {e:.4f}, {res.n} rows")
              for k, (m, r2, e) in enumerate(zip(MOTORS, *res.overall(), strict=True))]
    parity_png(panels, path)


def _fit_output(d, res, s, dt, as_json, picture, target, written) -> None:
    r2, rmse = res.overall()
    if as_json:
        out = {"design": d.name, "model": res.model, "per_finger": res.per_finger, "rows": res.n,
               "fit_time_s": round(dt, 6), "b_split": res.b_split,
               "weights": {g: w.as_dict() for g, w in res.weights.items()},
               "stats": {g: [{"motor": m.motor, "n": m.n, "r2": m.r2, "rmse": m.rmse, "max_abs": m.max_abs,
                              "cond": m.cond} for m in st] for g, st in res.stats.items()},
               "r2": r2, "rmse": rmse, "png": str(picture) if picture else None,
               "written": str(target) if target else None}
        click.echo(json.dumps(out, indent=1))
        return
    click.echo(report(res, s.weights))
    click.echo(f"R^2 over all rows: {', '.join(f'{m} {v:.4f}' for m, v in zip(MOTORS, r2, strict=True))}; "
               f"fit {dt * 1000:.1f} ms")
    if picture:
        click.echo(f"parity plot: {picture}")
    if written is not None:
        click.echo(f"wrote {target} (extends {d.name}); build it with 'dashcad build {target}', compare with "
                   f"'dashcad diff {d.name} {target}'")


@click.command("apply", short_help="Joint angles (or a glove's) -> motor commands and goal ticks.")
@click.argument("design")
@click.argument("data", default="-", required=False)
@click.option("--ticks", is_flag=True, help="Also give servo goal positions (with --inverse: read ticks).")
@click.option("--json", "as_json", is_flag=True)
@click.option("--inverse", is_flag=True, help="Motors -> joints (rows finger,motor0,motor1,motor2).")
@click.option("--from-glove", is_flag=True, help="Rows are glove angles: the design's teleop mapping first.")
@click.option("--units", type=click.Choice(("norm", "deg", "rad")), default=None,
              help="Unit of the joint angles (default norm; deg with --from-glove).")
@click.option("--coupling", type=Number(-100.0, 100.0), default=None, help="With --inverse: dip = COUPLING * pip.")
@click.pass_obj
def apply_cmd(obj, design, data, ticks, as_json, inverse, from_glove, units, coupling) -> None:
    """Map joint angles to motor commands with the design's calibration.

    Rows finger,mcp_side,mcp_fwd,pip,dip from FILE or stdin (normalised unless --units)
    give rows finger,motor0,motor1,motor2 (normalised, clamped to [0, 1] with a warning
    naming the line), and the servos' goal ticks with --ticks."""
    d = hand_design(obj, design, "apply")
    s = setup_of(d.params)
    if s.weights is None:
        raise DashcadError(f"{d.name} has no calibration block\n  fix:  fit one with 'dashcad calibrate fit "
                           f"{d.name} DATA.csv --write FILE'")
    if ticks and s.drives is None:
        raise DashcadError(f"{d.name} has no drive block or motor ticks_per_rev: no goal ticks\n"
                           "  fix:  add them (see templates/dash-hand.yaml)")
    if inverse and from_glove:
        raise DashcadError("--inverse maps motors to joints; --from-glove maps a glove to motors\n"
                           "  fix:  use one of them")
    table = read_table(data)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ClampWarning)
        if inverse:
            header, rows, extra = _inverse(table, s, ticks, coupling)
        else:
            header, rows, extra = _forward(table, s, ticks, from_glove, units)
    _echo_warnings(caught)
    for note in extra.get("notes", ()):
        click.echo(f"note: {note}", err=True)
    if as_json:
        plain = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in zip(header, r, strict=True)}
                 for r in rows]  # JSON has no NaN: a joint the motors do not determine is null
        click.echo(json.dumps({"design": d.name, "rows": plain, **extra,
                               "warnings": [str(w.message) for w in caught]}, indent=1))
        return
    click.echo(to_csv(header, rows), nl=False)


def _forward(table, s: HandSetup, ticks: bool, from_glove: bool, units: str | None):
    if from_glove:
        units = units or "deg"
        if units == "norm":
            raise DashcadError("glove angles are in deg or rad\n  fix:  --units deg (default) or --units rad")
        finger, G, lines = _plain(table, JOINTS, s)  # glove angles: any value, the mapping clamps
        q, _ = ap.teleop_joints(G, finger, s.teleop, ranges_in(s.ranges_deg, units), units=units, lines=lines)
        rows = HandRows(finger, q, None, lines)
    else:
        rows = _read(table, s, units or "norm", "norm", False)
    out = ap.apply(s.weights, rows)
    header = ("finger",) + MOTORS
    vals = [[f, *map(float, m)] for f, m in zip(out.finger, out.values, strict=True)]
    if ticks:
        t = ap.goal_ticks(out.values, s.drives, out.finger, lines=rows.line)
        header += TICK_COLUMNS
        vals = [v + [int(x) for x in tk] for v, tk in zip(vals, t.ticks, strict=True)]
    extra = {"joint_targets": [dict(zip(JOINTS, map(float, q), strict=True)) for q in rows.joints]} \
        if from_glove else {}
    return header, vals, extra


def _plain(table, names, s: HandSetup) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(finger, numbers, lines) of a table with a finger column and ``names``, checked."""
    cols = columns(table, names, ("finger",), finger_check(s.fingers))
    return np.array(cols.text["finger"], dtype=str), cols.numbers, cols.lines


def _inverse(table, s: HandSetup, ticks: bool, coupling: float | None):
    finger, raw, lines = _plain(table, MOTORS, s)
    M = raw
    if ticks:
        M = np.vstack([s.drives[f].from_ticks(m) for f, m in zip(finger, raw, strict=True)])
    what = "[0, 1]" + (" once read from ticks" if ticks else "")
    problems = range_problems(M, lines, MOTORS, 0.0, 1.0, what, shown=raw)
    if problems:
        raise CalibrationDataError(problems, table.label)
    inv = ap.inverse(s.weights, M, finger, coupling=coupling, lines=lines)
    vals = [[f, *map(float, q)] for f, q in zip(finger, inv.joints, strict=True)]
    return INPUT_COLUMNS, vals, {"notes": list(inv.notes), "exact": dict(zip(JOINTS, inv.exact, strict=True))}
