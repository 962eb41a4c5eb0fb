"""dashcad diff / metrics / render."""

from __future__ import annotations

import json

import click

from dashcad.analysis.diff import diff, diff_png, format_text
from dashcad.argtypes import Number
from dashcad.errors import DashcadError
from dashcad.paths import safe_join
from dashcad.render import checked_path, checked_png_path, render_model, save_png
from dashcad.report import write_diff_html


@click.command("diff")
@click.argument("a")
@click.argument("b")
@click.option("--json", "as_json", is_flag=True, help="The same content as JSON.")
@click.option("--png", "png", help="Write a picture of A and B with the changed parts highlighted.")
@click.option("--html", "html", help="Write a page with A and B in one 3D view, the changed geometry as a colour "
                                     "map, the reprint list and the parameter changes (opens offline).")
@click.pass_obj
def diff_cmd(obj, a, b, as_json, png, html) -> None:
    """What changed from design A to B: parameters, parts (and what to reprint), simulation."""
    out = checked_png_path(png) if png else None
    page = checked_path(html, ".html") if html else None
    da, db = obj["load"](a), obj["load"](b)
    sessions = (da.family.session(da), db.family.session(db))
    d = diff(da, db, sessions)
    if out:
        diff_png(da, db, d, out)
    if page:
        write_diff_html(da, db, d, sessions, page)
    click.echo(json.dumps(d, indent=1) if as_json else format_text(d))
    if not as_json:
        for what, p in (("picture", out), ("page", page)):
            if p:
                click.echo(f"{what}: {p}")


@click.command("metrics")
@click.argument("designs", nargs=-1, required=True)
@click.option("--compare", is_flag=True, help="One column per design, as the thesis's Table 9.1.")
@click.option("--json", "as_json", is_flag=True)
@click.pass_obj
def metrics_cmd(obj, designs, compare, as_json) -> None:
    """Palm width, hand length and index, phalanges, mass, print time, workspace, opposability.

    `dashcad metrics v7`, or `dashcad metrics --compare v1 v2 ... v7`."""
    loaded = [obj["load"](d) for d in designs]
    for d in loaded:
        if d.family.metrics is None:
            raise DashcadError(f"{d.name} is a {d.family.name} design: it has no design metrics\n"
                               f"  fix:  see 'dashcad --help' for the commands of its family")
    kinds = {d.family.name for d in loaded}
    if len(kinds) > 1:
        raise DashcadError(f"cannot compare designs of different families ({', '.join(sorted(kinds))})\n"
                           "  fix:  compare designs of one family")
    spec = loaded[0].family.metrics
    rows = [spec.measure(d) for d in loaded]
    if as_json:
        click.echo(json.dumps(rows if compare or len(rows) > 1 else rows[0], indent=1))
        return
    click.echo(spec.table(rows))
    if compare or len(rows) > 1:
        if spec.note:
            click.echo(spec.note)
        return
    click.echo(spec.details(rows[0]))


@click.command("render")
@click.argument("design")
@click.option("-o", "--output", help="PNG to write (default out/<design>-<pose>.png: beside the build, which a "
                                    "rebuild replaces whole).")
@click.option("--pose", default="home", show_default=True,
              help="hand: home, curl, fist, spread, pinch; delta: home, reach, side, low, high.")
@click.option("--size", default=900, show_default=True, type=click.IntRange(64, 4096),
              help="The picture's longer side, px (the other follows the model's shape in the view).")
@click.option("--azimuth", type=Number(-360, 360, "deg"),
              help="Camera azimuth, deg (default: the view that shows the fingers apart).")
@click.option("--elevation", type=Number(-90, 90, "deg"),
              help="Camera elevation, deg; negative looks down (default: as azimuth).")
@click.pass_obj
def render_cmd(obj, design, output, pose, size, azimuth, elevation) -> None:
    """A shaded picture of the assembled design, posed with the simulation model's joints."""
    d = obj["load"](design)
    if not d.family.has_sim:
        raise DashcadError(f"{d.name} is a {d.family.name} design: it has no assembled model to render\n"
                           f"  fix:  see out/{d.name}/preview.png after 'dashcad build {d.name}'")
    if pose not in d.family.poses:
        raise DashcadError(f"unknown pose '{pose}'\n  fix:  use one of: {', '.join(d.family.poses)}")
    if output:
        path = checked_png_path(output)
    else:  # beside the build folders, which a rebuild replaces whole
        path = safe_join("out", f"{d.name}-{pose}.png")
        path.parent.mkdir(parents=True, exist_ok=True)
        checked_png_path(str(path))
    session = d.family.session(d)
    save_png(render_model(session.model(), session.pose_qpos(pose), size, size, azimuth, elevation, shaped=True), path)
    click.echo(f"{d.name} ({pose}): {path}")
