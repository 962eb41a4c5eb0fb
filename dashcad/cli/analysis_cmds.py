"""dashcad diff / metrics / render."""

from __future__ import annotations

import json
import os
from pathlib import Path

import click

from dashcad.cli import cli
from dashcad.errors import DashcadError


def _writable(path: str) -> Path:
    """Fail early (before any work) if a picture cannot be written there."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.suffix.lower() != ".png":
        raise DashcadError(f"'{path}' must be a .png file\n  fix:  give a path ending in .png")
    if not parent.is_dir():
        raise DashcadError(f"cannot write '{path}': folder '{parent}' does not exist\n  fix:  create it first")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise DashcadError(f"cannot write '{path}': permission denied\n  fix:  choose a writable location")
    return p


@cli.command("diff")
@click.argument("a")
@click.argument("b")
@click.option("--json", "as_json", is_flag=True, help="The same content as JSON.")
@click.option("--png", "png", help="Write a picture of A and B with the changed parts highlighted.")
@click.pass_obj
def diff_cmd(obj, a, b, as_json, png) -> None:
    """What changed from design A to B: parameters, parts (and what to reprint), simulation."""
    from dashcad.analysis.diff import diff, diff_png, format_text
    from dashcad.params import load_design
    out = _writable(png) if png else None
    da, db = load_design(a, obj["params_dir"]), load_design(b, obj["params_dir"])
    d = diff(da, db)
    if out:
        diff_png(da, db, d, out)
    click.echo(json.dumps(d, indent=1) if as_json else format_text(d))
    if out and not as_json:
        click.echo(f"picture: {out}")


@cli.command("metrics")
@click.argument("designs", nargs=-1, required=True)
@click.option("--compare", is_flag=True, help="One column per design, as the thesis's Table 9.1.")
@click.option("--json", "as_json", is_flag=True)
@click.pass_obj
def metrics_cmd(obj, designs, compare, as_json) -> None:
    """Palm width, hand length and index, phalanges, mass, print time, workspace, opposability.

    `dashcad metrics v7`, or `dashcad metrics --compare v1 v2 ... v7`."""
    from dashcad.analysis.metrics import compare_table, hand_metrics
    from dashcad.params import load_design
    loaded = [load_design(d, obj["params_dir"]) for d in designs]
    for d in loaded:
        if d.family != "dash_hand":
            raise DashcadError(f"metrics are defined for DASH hands; {d.name} is a {d.family} design\n"
                               f"  fix:  use 'dashcad delta workspace {d.name}' for a delta")
    rows = [hand_metrics(d) for d in loaded]
    if as_json:
        click.echo(json.dumps(rows if compare or len(rows) > 1 else rows[0], indent=1))
        return
    if compare or len(rows) > 1:
        click.echo(compare_table(rows))
        click.echo("(parenthesised: the thesis's values; hand length is measured from the palm's bottom edge)")
        return
    m = rows[0]
    click.echo(compare_table(rows))
    click.echo("\nper part (each copy):")
    for name, p in m["parts"].items():
        click.echo(f"  {name:<16} x{p['quantity']:<3} {p['mass_g']:8.1f} g  ~{p['print_time_h']:5.1f} h"
                   f"  {p['material']}")
    for mat, f in m["filament"].items():
        click.echo(f"  filament {mat}: {f['mass_g']:.0f} g, {f['length_m']:.0f} m of 1.75 mm")
    click.echo(f"  workspace: {m['workspace_method']}")


@cli.command("render")
@click.argument("design")
@click.option("-o", "--output", help="PNG to write (default out/<design>/render_<pose>.png).")
@click.option("--pose", default="home", show_default=True,
              help="hand: home, curl, fist, spread, pinch; delta: home, reach, side, low, high.")
@click.option("--size", default=900, show_default=True, type=click.IntRange(64, 4096))
@click.option("--azimuth", default=135.0, show_default=True)
@click.option("--elevation", default=-15.0, show_default=True)
@click.pass_obj
def render_cmd(obj, design, output, pose, size, azimuth, elevation) -> None:
    """A shaded picture of the assembled design, posed with the simulation model's joints."""
    from dashcad import families
    from dashcad.params import load_design
    from dashcad.posed import render_model
    from dashcad.render import save_png
    d = load_design(design, obj["params_dir"])
    session = families.session(d)
    if not hasattr(session, "model"):
        raise DashcadError(f"{d.name} is a {d.family}: it has no assembled model to render\n"
                           f"  fix:  see out/{d.name}/preview.png after 'dashcad build {d.name}'")
    if pose not in session.poses:
        raise DashcadError(f"unknown pose '{pose}'\n  fix:  use one of: {', '.join(session.poses)}")
    path = _writable(output) if output else Path("out") / d.name / f"render_{pose}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    save_png(render_model(session.model(), session.pose_qpos(pose), size, size, azimuth, elevation), path)
    click.echo(f"{d.name} ({pose}): {path}")
