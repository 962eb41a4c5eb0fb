"""``dashcad delta ik / fk / workspace / kstudy / track``: the delta's own commands. The
CLI adds them and passes ``load`` (design name -> Design) in the click context object."""

from __future__ import annotations

import json
import math

import click
import numpy as np

from dashcad.argtypes import CommandGroup, Number, NumbersCommand
from dashcad.errors import DashcadError
from dashcad.families.delta.calibration.robot import robot_of
from dashcad.families.delta.kinematics import (
    Unreachable,
    k_study,
    widest_z,
    workspace_points,
    z_range,
)
from dashcad.families.delta.layout import delta_of
from dashcad.families.delta.plot import workspace_png
from dashcad.families.delta.track import track
from dashcad.render import checked_png_path

FRAME = ("base frame, mm: origin at the centre of the actuator triangle at carriage height 0 "
         "(the bottom of the usable travel), z up along the actuators, actuator i at angle "
         "90 + 120 i deg (actuator 0 on +y); the platform is above the carriages (z > h) and the "
         "point is the platform centre on the legs' hinge plane; h = carriage height above 0")


MAX_GRID_POINTS = 300_000  # workspace grid points tested (about 10 s on one core)


def max_offset(p) -> float:
    """The largest U-joint offset k the legs allow: the beams keep a rigid length between
    their hinges (the rule a design's own k obeys)."""
    return (p.kinematics.leg_length_mm - 3 * p.leg.hinge_length_mm) / 2


def _delta(obj, design, k):
    d = obj["load"](design)
    if d.family.name != "delta":
        raise DashcadError(f"{d.name} is a {d.family.name} design, not a delta\n  fix:  use delta-pp or delta-tpu")
    if k is not None:
        _check_k(d, k)
    return d, delta_of(d.params, k)


def _check_k(d, k: float) -> None:
    kmax = max_offset(d.params)
    if not 0 <= k <= kmax:
        L, hinge = d.params.kinematics.leg_length_mm, d.params.leg.hinge_length_mm
        raise DashcadError(f"--k {k:g} mm does not fit {d.name}'s legs (L = {L:g} mm, hinges {hinge:g} mm): the beams "
                           f"must keep a rigid length between their hinges, so k is at most (L - 3 hinge) / 2 = "
                           f"{kmax:g} mm\n  fix:  give --k between 0 and {kmax:g}")


def grid_points(dk, step: float) -> int:
    """How many points workspace_points(dk, step) tests."""
    z0, z1 = z_range(dk)
    r = dk.L + dk.R_b
    return len(np.arange(-r, r + step, step)) ** 2 * len(np.arange(z0, z1 + step, step))


def _check_grid(dk, step: float) -> None:
    n = grid_points(dk, step)
    if n > MAX_GRID_POINTS:
        finest = math.floor(step * (n / MAX_GRID_POINTS) ** (1 / 3) * 10) / 10
        while grid_points(dk, finest) > MAX_GRID_POINTS:
            finest = round(finest + 0.1, 1)
        raise DashcadError(f"a {step:g} mm grid tests {n:,} points (at most {MAX_GRID_POINTS:,}, about 10 s, "
                           f"are allowed)\n  fix:  use --step {finest:g} or more")


def _unreachable(e) -> DashcadError:
    return DashcadError(f"unreachable: {e}\n  fix:  pick a point inside the workspace "
                        "('dashcad delta workspace DESIGN' prints its extent)")


@click.group("delta", cls=CommandGroup)
def delta_group() -> None:
    """Kinematics of the compliant prismatic delta (mm)."""


_k = click.option("--k", "k", type=Number(0, 1000, "mm"), default=None,
                  help="Override the U-joint offset k in mm (0 = the standard delta; at most (L - 3 hinge) / 2).")
_mm = Number(-10_000, 10_000, "mm")
_json = click.option("--json", "as_json", is_flag=True)


@delta_group.command("ik", cls=NumbersCommand)
@click.argument("design")
@click.argument("x", type=_mm)
@click.argument("y", type=_mm)
@click.argument("z", type=_mm)
@_k
@_json
@click.pass_obj
def ik_cmd(obj, design, x, y, z, k, as_json) -> None:
    """Actuator positions H1 H2 H3 that put the platform at X Y Z (the calibrated delta's
    commands when the design has a calibration)."""
    d, dk = _delta(obj, design, k)
    robot = robot_of(d, k)
    try:
        h = robot.command((x, y, z))
    except Unreachable as e:
        raise _unreachable(e) from e
    angles = robot.leg_angles((x, y, z), h)
    if as_json:
        click.echo(json.dumps({"design": d.name, "k_mm": dk.k, "frame": FRAME, "model": robot.source,
                               "target_mm": [x, y, z], "actuators_mm": [round(float(v), 9) for v in h],
                               "legs": [{"alpha_deg": round(float(np.degrees(a)), 6),
                                         "shear_deg": round(float(np.degrees(b)), 6)} for a, b in angles]}, indent=1))
        return
    click.echo(" ".join(f"{v:.6f}" for v in h))


@delta_group.command("fk", cls=NumbersCommand)
@click.argument("design")
@click.argument("h1", type=_mm)
@click.argument("h2", type=_mm)
@click.argument("h3", type=_mm)
@_k
@_json
@click.pass_obj
def fk_cmd(obj, design, h1, h2, h3, k, as_json) -> None:
    """Platform position X Y Z for actuator positions H1 H2 H3 (commands)."""
    d, dk = _delta(obj, design, k)
    robot = robot_of(d, k)
    for i, h in enumerate((h1, h2, h3)):
        if not dk.h_min <= h <= dk.h_max:
            raise DashcadError(f"actuator {i} at {h} mm is outside its usable travel [{dk.h_min:g}, {dk.h_max:g}] mm"
                               "\n  fix:  give positions within the travel")
    try:
        p = robot.position((h1, h2, h3))  # and the legs' shear limit
    except Unreachable as e:
        raise _unreachable(e) from e
    if as_json:
        click.echo(json.dumps({"design": d.name, "k_mm": dk.k, "frame": FRAME, "model": robot.source,
                               "actuators_mm": [h1, h2, h3],
                               "platform_mm": [round(float(v), 9) for v in p]}, indent=1))
        return
    click.echo(" ".join(f"{v:.6f}" for v in p))


@delta_group.command("workspace")
@click.argument("design")
@_k
@_json
@click.option("--png", "png", help="Picture of the dome, coloured by height.")
@click.option("--step", default=2.0, show_default=True, type=Number(0.05, 50, "mm"),
              help="Grid step, mm (finer grids take longer: at most 300,000 points are tested).")
@click.pass_obj
def workspace_cmd(obj, design, k, as_json, png, step) -> None:
    """The reachable platform positions (dome) under the actuator limits."""
    out = checked_png_path(png) if png else None
    d, dk = _delta(obj, design, k)
    _check_grid(dk, step)
    pts = workspace_points(dk, step)
    if len(pts) == 0:
        raise DashcadError(f"no grid point of a {step:g} mm grid is reachable\n  fix:  use a finer --step")
    z0, z1 = z_range(dk)
    zw, rw = widest_z(dk)
    info = {"design": d.name, "k_mm": dk.k, "frame": FRAME, "z_range_mm": [round(z0, 4), round(z1, 4)],
            "widest_disc": {"z_mm": round(zw, 4), "radius_mm": round(rw, 4)}, "grid_step_mm": step,
            "points": int(len(pts)), "volume_cm3": round(len(pts) * step ** 3 / 1000, 2),
            "extent_mm": {"x": [float(pts[:, 0].min()), float(pts[:, 0].max())],
                          "y": [float(pts[:, 1].min()), float(pts[:, 1].max())]}}
    if out:
        workspace_png(dk, pts, step, out)
        info["png"] = str(out)
    if as_json:
        click.echo(json.dumps(info, indent=1))
        return
    click.echo(f"{d.name} (k = {dk.k:g} mm): platform z from {z0:.1f} to {z1:.1f} mm on the axis; widest at "
               f"z = {zw:.1f} mm, radius {rw:.1f} mm; {info['volume_cm3']:.1f} cm^3 ({len(pts)} points, "
               f"{step:g} mm grid)")
    if out:
        click.echo(f"picture: {out}")


@delta_group.command("kstudy")
@click.argument("design")
@click.option("--k", "ks", type=Number(0, 1000, "mm"), multiple=True,
              help="Offsets to study, mm (default 0 3 5 7).")
@_json
@click.pass_obj
def kstudy_cmd(obj, design, ks, as_json) -> None:
    """The thesis's study of the U-joint offset k on a centre-to-edge spiral (§4.4.1)."""
    d, dk = _delta(obj, design, None)
    if len(ks) > 20:
        raise DashcadError(f"{len(ks)} offsets to study (at most 20)\n  fix:  give fewer --k values")
    for k in ks:
        _check_k(d, k)
    rows = k_study(dk, ks or (0.0, 3.0, 5.0, 7.0))
    ref = d.params.reference.k_study_mean_deviation_mm
    data = {"design": d.name, "frame": FRAME, "path": {"z_mm": rows[0].z, "radius_mm": rows[0].radius,
                                                       "turns": 3, "points": rows[0].points},
            "method": ("standard-delta actuator inputs along the path, applied to the delta with offset k; "
                       "deviation = distance of its platform from the path"),
            "thesis_k5_mean_mm": ref,
            "rows": [{"k_mm": r.k, "mean_deviation_mm": round(r.mean_deviation_mm, 4),
                      "max_deviation_mm": round(r.max_deviation_mm, 4), "feasible": r.feasible_points,
                      "infeasible": len(r.infeasible),
                      "first_infeasible_fraction": round(r.infeasible[0] / (r.points - 1), 3) if r.infeasible else None}
                     for r in rows]}
    if as_json:
        click.echo(json.dumps(data, indent=1))
        return
    r0 = rows[0]
    click.echo(f"{d.name}: spiral at z = {r0.z:.1f} mm out to r = {r0.radius:.1f} mm, {r0.points} points")
    click.echo(f"{'k mm':>6} {'mean dev mm':>12} {'max dev mm':>11} {'infeasible':>11}")
    for r in data["rows"]:
        flag = f"{r['infeasible']} (from {100 * r['first_infeasible_fraction']:.0f} % of the path)" \
            if r["infeasible"] else "0"
        click.echo(f"{r['k_mm']:>6g} {r['mean_deviation_mm']:>12.3f} {r['max_deviation_mm']:>11.3f} {flag:>11}")
    if ref is not None:
        click.echo(f"thesis (§4.4.1): about {ref} mm at k = 5; some inputs infeasible at k = 7")


@delta_group.command("track")
@click.argument("design")
@_json
@click.pass_obj
def track_cmd(obj, design, as_json) -> None:
    """Simulate the closed-chain MJCF under IK commands over a workspace grid: error and tilt."""
    d, _ = _delta(obj, design, None)
    rows = track(d.family.session(d))
    if as_json:
        click.echo(json.dumps({"design": d.name, "frame": FRAME, "points": rows}, indent=1))
        return
    click.echo(f"{'target x y z (mm)':>26}  {'error mm':>9}  {'tilt deg':>9}")
    for r in rows:
        t = " ".join(f"{v:7.2f}" for v in r["target_mm"])
        click.echo(f"{t:>26}  {r['error_mm']:9.4f}  {r['tilt_deg']:9.4f}")
    worst = max(r["error_mm"] for r in rows)
    tilt = max(r["tilt_deg"] for r in rows)
    click.echo(f"max error {worst:.4f} mm, max tilt {tilt:.4f} deg over {len(rows)} points")
