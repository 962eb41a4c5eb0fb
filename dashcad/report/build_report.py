"""``out/<design>/report.html``: one design's build on one page.

The parameters that differ from the design it extends (with the file, line and comment
each comes from), the parts (quantity, material, mass, filament, print time, printer and
plate) as the manifest records them, the family's design metrics (through its
:class:`~dashcad.family.Metrics`), the simulation summary (links, joints, masses, the
collision method and its error per link) from the manifest's sim section, the preview
picture, and the assembled model in 3D with a slider per joint and per motor and the named
poses as buttons. Everything comes from the design, its session and the manifest: the
page names no family.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad import __version__
from dashcad.analysis.diff import param_changes, unit_of
from dashcad.errors import DashcadError
from dashcad.fabrication.printed import part_estimate
from dashcad.fabrication.printmodel import filament_length_m
from dashcad.params import load_design
from dashcad.render import choose_view, three_direction
from dashcad.report.glb import model_glb
from dashcad.report.page import BACKGROUND, Col, esc, fmt, page, png_img, table, value, viewer
from dashcad.report.scene import bounds_mm, model_scene

REPORT = "report.html"
FILE_KEYS = ("model", "scene", "urdf", "actuation", "loops", "gripper", "cartesian")
SUMMARY_KEYS = {"links", "joints", "total_mass_kg", "link_masses_g", "joint_derivations", "collision", "coacd",
                "key", "params_hash", "loops_closed", "tendon_source", *FILE_KEYS}


@dataclass(frozen=True)
class Draft:
    """A report with everything but what it reads from the build folder (the pictures and
    the file list): the slow part, made while the preview is still being drawn."""

    design: object
    manifest: dict
    head: tuple[tuple[str, str, str], ...]  # (anchor, title, html) before the pictures
    viewer: str


def draft_report(design, session, manifest: dict) -> Draft:
    sim = manifest.get("targets", {}).get("sim")
    viewer_html = viewer(viewer_scene(design, session), model_glb(session.model())) if sim is not None else ""
    head = (("parameters", "Parameters", parameters_section(design)),
            ("parts", "Parts", parts_section(design, session, manifest)),
            ("metrics", "Metrics", metrics_section(design, session)),
            ("simulation", "Simulation", sim_section(session, sim)))
    return Draft(design, manifest, head, viewer_html)


def finish_report(draft: Draft, folder: Path) -> str:
    """Write ``folder/report.html`` from ``draft`` and the folder's files; returns its name."""
    design, manifest = draft.design, draft.manifest
    body, nav = [], []
    if draft.viewer:
        body.append(draft.viewer)
        nav.append(("view", "3D view"))
    for anchor, title, html in (*draft.head, ("pictures", "Pictures", pictures_section(folder, design.name)),
                                ("files", "Files", files_section(folder, manifest))):
        if html:
            nav.append((anchor, title))
            body.append(f'<section id="{anchor}"><h2>{esc(title)}</h2>{html}</section>')
    chain = " → ".join(esc(Path(p).stem) for p in design.resolved.chain)
    warn = "".join(f'<p class="warn">warning: {esc(w)}</p>' for w in manifest.get("warnings", []))
    subtitle = (f"{esc(design.family.name)} · resolved from {chain} · params {esc(design.params_hash[:16])}"
                f" · dashcad {esc(__version__)}")
    if warn:
        body.insert(1 if draft.viewer else 0, f'<section id="warnings">{warn}</section>')
    html = page(f"dashcad report: {design.name}", subtitle, nav, "\n".join(body), bool(draft.viewer))
    (folder / REPORT).write_text(html, encoding="utf-8")
    return REPORT


def write_report(design, session, manifest: dict, folder: Path) -> str:
    """Write ``folder/report.html`` for the build in ``folder``; returns its name."""
    return finish_report(draft_report(design, session, manifest), folder)


def memo(design, what: str, compute):
    """A value that follows from the design's parameters alone (its metrics, the camera),
    computed once per process: one process that builds a design again (a rebuild, a
    test suite) does not measure it again."""
    key = (design.family.name, design.params_hash, what)
    if key not in _MEMO:
        if len(_MEMO) >= 64:
            _MEMO.pop(next(iter(_MEMO)))
        _MEMO[key] = compute()
    return _MEMO[key]


_MEMO: dict[tuple[str, str, str], object] = {}


def viewer_scene(design, session) -> dict:
    model = session.model()
    poses = [(p, session.pose_qpos(p)) for p in design.family.poses]
    azimuth, elevation = memo(design, "view", lambda: choose_view(model, dict(poses).get("home")))
    return {"models": [model_scene(model, poses)], "diff": None, "view": view_settings(model, azimuth, elevation)}


def view_settings(model, azimuth: float, elevation: float) -> dict:
    """Background, edge colour, first pose, the camera presets (three.js axes, toward the
    eye; the first is the pictures' own view, see dashcad.render.choose_view) and how far a
    point may be dragged (a quarter of the model's size)."""
    def d(az, el):
        return [round(x, 6) + 0.0 for x in three_direction(az, el)]
    lo, hi = bounds_mm(model)
    return {"background": BACKGROUND, "edges": "#2b3440", "pose": "home",
            "point_range_mm": round(float(np.linalg.norm(hi - lo)) / 4, 1),
            "cameras": [["default", d(azimuth, elevation)], ["front", d(90.0, -10.0)], ["side", d(0.0, -10.0)],
                        ["back", d(-90.0, -10.0)], ["top", d(90.0, -89.0)]]}


# --- parameters ---------------------------------------------------------------------------------

def parent_design(design):
    """The design ``design`` extends (validated as the same family), or None. Kept per
    process while every file the parent was resolved from is unchanged (a rebuild under
    ``--watch`` does not load it again)."""
    chain = design.resolved.chain
    if len(chain) < 2:
        return None
    key = (str(chain[-2]), str(design.path.parent), design.family.name)
    kept = _PARENTS.get(key)
    if kept is not None and kept[1] is not None and _contents(kept[0].resolved.chain) == kept[1]:
        return kept[0]
    try:
        parent = load_design(chain[-2], design.path.parent, {design.family.name: design.family})
    except DashcadError:
        return None
    _PARENTS.clear()  # the last one only: a watch session edits one design
    _PARENTS[key] = (parent, _contents(parent.resolved.chain))
    return parent


def _contents(files) -> tuple | None:
    try:
        return tuple(Path(f).read_bytes() for f in files)
    except OSError:
        return None


_PARENTS: dict[tuple, tuple] = {}


def _comment(text: str, line: int | None) -> str:
    lines = text.splitlines()
    if line is None or not 0 < line <= len(lines):
        return ""
    m = re.search(r"(?<!['\"\w])#\s?(.*)$", lines[line - 1])
    return m.group(1).strip() if m else ""


def parameters_section(design) -> str:
    parent = parent_design(design)
    if parent is None:
        return '<p class="note">This design extends no other design: every parameter is its own.</p>'
    rows = []
    for c in param_changes(parent, design):
        file, line = design.resolved.origins.get(tuple(c["key"].split(".")), ("", None))
        note = _comment(design.resolved.sources.get(file, ""), line)
        src = f"{esc(Path(file).name)}:{line}" if file else "default"
        rows.append([esc(c["key"]), value(c["a"]), value(c["b"]), esc(c["unit"]), src, esc(note)])
    intro = (f'<p class="note">{len(rows)} parameter{"s" if len(rows) != 1 else ""} differ from '
             f'<b>{esc(parent.name)}</b>, the design {esc(design.name)} extends (resolved values).</p>')
    cols = [Col("parameter"), Col(parent.name, True), Col(design.name, True), Col("unit"), Col("set in"),
            Col("comment")]
    return intro + table(cols, rows, "params")


# --- parts --------------------------------------------------------------------------------------

def parts_section(design, session, manifest: dict) -> str:
    pr = manifest.get("targets", {}).get("print")
    if pr is None:
        return ""
    parts = session.parts()
    beds_of: dict[str, list[str]] = {}  # part -> the 3MF beds holding its copies
    for pl in pr["plates"]:
        for b in pl["beds"]:
            for name in b["parts"]:
                beds_of.setdefault(name, []).append(b["file"])
    rows = []
    for e in pr["parts"]:
        _, est = part_estimate(parts[e["name"]], design.params)
        fil = filament_length_m(est.extruded_mm3)
        bed = esc(", ".join(beds_of[e["name"]])) if e["name"] in beds_of else "-"
        rows.append([esc(e["name"]), fmt(e["quantity"]), esc(e["material"]), fmt(e["mass_g"], 2),
                     fmt(e["mass_g"] * e["quantity"], 1), fmt(fil * e["quantity"], 2), fmt(e["print_time_h"], 2),
                     fmt(e["print_time_h"] * e["quantity"], 2), esc(" x ".join(f"{x:.1f}" for x in e["bbox_mm"])),
                     bed])
    cols = [Col("part"), Col("qty", True), Col("material"), Col("mass g (each)", True), Col("mass g (all)", True),
            Col("filament m (all)", True), Col("print h (each)", True), Col("print h (all)", True),
            Col("size mm as printed"), Col("beds")]
    totals = [[esc(mat), fmt(t["pieces"]), fmt(t["mass_g"], 1), fmt(t["print_time_h"], 2)]
              for mat, t in sorted(pr["totals"].items())]
    p = pr["printer"]
    head = (f'<p class="note">Printer: {esc(p["name"])} ({" x ".join(f"{x:g}" for x in p["build_volume_mm"])} mm, '
            f'{p["nozzle_mm"]:g} mm nozzle). Masses and times from the print-time model with the design\'s '
            "print settings; each bed is one slicer-ready 3MF.</p>")
    return (head + table(cols, rows, "parts") + "<h3>Per material</h3>"
            + table([Col("material"), Col("pieces", True), Col("mass g", True), Col("print h", True)], totals,
                    "totals"))


# --- metrics ------------------------------------------------------------------------------------

def metrics_section(design, session) -> str:
    spec = design.family.metrics
    if spec is None:
        return ""
    row = memo(design, "metrics", lambda: spec.measure(design, session))
    if spec.cells is None:
        return f"<pre>{esc(spec.table([row]))}</pre>"
    cells = spec.cells([row])
    rows = [[esc(label), esc(c[0])] for label, c in cells]
    note = f'<p class="note">{esc(spec.note)}</p>' if spec.note else ""
    return table([Col("metric"), Col(design.name, True)], rows, "metrics") + note


# --- simulation ---------------------------------------------------------------------------------

def sim_section(session, sim: dict | None) -> str:
    if sim is None:
        return ""
    model = session.model()
    col = sim.get("collision", {})
    head = (f'<p>{sim["links"]} links, {sim["joints"]} joints, total mass {sim["total_mass_kg"] * 1000:.1f} g'
            + (f', {sim["loops_closed"]} loop closures' if "loops_closed" in sim else "")
            + (f'; tendons from {esc(sim["tendon_source"])}' if "tendon_source" in sim else "") + ".</p>")
    rows = []
    for lk in model.links:
        meshes = [m for m in (lk.collision_mesh, *lk.extra_hulls) if m]
        entries = [(m, col[m]) for m in meshes if m in col]
        method = "; ".join(f'{esc(m)}: {esc(c["method"])}, {c["hulls"]} hull{"s" if c["hulls"] != 1 else ""}'
                           for m, c in entries) or "none"
        error = ", ".join(f'{c["excess_volume_pct"]:.2f}' for _, c in entries) or "-"
        j = lk.joint
        joint = "-" if j is None else f"{esc(j.name)} ({esc(j.kind)}, {j.range[0]:.1f} .. {j.range[1]:.1f} " \
                                      f"{'deg' if j.kind == 'hinge' else 'mm'})"
        rows.append([esc(lk.name), esc(lk.parent or "-"), joint, fmt(sim["link_masses_g"].get(lk.name), 2),
                     method, error])
    cols = [Col("link"), Col("parent"), Col("joint"), Col("mass g", True), Col("collision"),
            Col("excess volume %", True)]
    out = head + table(cols, rows, "links")
    out += ('<p class="note">Collision error: the volume the collision hulls add to the link\'s mesh, in per cent '
            "of its volume.</p>")
    jrows = [[esc(j.name), esc(j.kind), fmt(j.range[0], 2), fmt(j.range[1], 2), fmt(j.stiffness, 2),
              esc(j.cls)] for j in model.joints]
    out += "<h3>Joints</h3>" + table([Col("joint"), Col("kind"), Col("min", True), Col("max", True),
                                      Col("stiffness N mm/rad or N/mm", True), Col("class")], jrows, "joints")
    der = sim.get("joint_derivations", {})
    if der:
        out += "<h3>How the joints are derived</h3>" + table(
            [Col("class"), Col("derivation")], [[esc(k), esc(v)] for k, v in sorted(der.items())], "derivations")
    extra = {k: v for k, v in sim.items() if k not in SUMMARY_KEYS}
    if extra:
        out += "<h3>Family numbers</h3>" + table([Col("key"), Col("value"), Col("unit")],
                                                 [[esc(k), value(_round(v)), esc(unit_of(k))]
                                                  for k, v in _flatten(extra)], "family")
    files = [[esc(k), esc(sim[k])] for k in FILE_KEYS if k in sim]
    return out + "<h3>Simulation files</h3>" + table([Col("role"), Col("file")], files, "simfiles")


def _flatten(node, prefix=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _flatten(v, f"{prefix}.{k}" if prefix else k)
    else:
        yield prefix, node


def _round(v):
    if isinstance(v, float):
        return round(v, 6)
    if isinstance(v, list):
        return [_round(x) for x in v]
    return v


# --- pictures and files ---------------------------------------------------------------------------

def pictures_section(folder: Path, name: str) -> str:
    shots = [(p, f"{name}: {p.stem}") for p in [folder / "preview.png"] if p.is_file()]
    return "".join(f"<figure>{png_img(p.read_bytes(), alt)}<figcaption class=note>{esc(alt)}: every part as "
                   "it lies on the bed, all at one scale</figcaption></figure>" for p, alt in shots)


def files_section(folder: Path, manifest: dict) -> str:
    """Every file of the build (as the manifest will record it), linked relative to the page."""
    targets = manifest.get("file_targets", {})
    rows = []
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder).as_posix()
        if not p.is_file() or rel in (REPORT, "manifest.json"):
            continue
        digest = hashlib.sha256(p.read_bytes()).hexdigest()
        target = targets.get(rel, rel.split("/", 1)[0] if "/" in rel else "print")
        rows.append([f'<a href="{esc(rel)}">{esc(rel)}</a>', esc(target), fmt(p.stat().st_size),
                     f"<code>{esc(digest[:16])}</code>"])
    return table([Col("file"), Col("target"), Col("bytes", True), Col("sha256 (first 16)")], rows, "files")
