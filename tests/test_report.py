"""The HTML report and diff page: what they hold (read back from the HTML), the GLB inside,
byte-identical rebuilds, the vendored three.js, and - in a real headless Chromium, with the
network off - that the pages draw the model, that sliders, motors and pose buttons move
it as the simulation model would, and that nothing is fetched.

Screenshots go to the test's tmp folder, and to $DASHCAD_ARTEFACTS when it is set.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import math
import os
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from browser import Browser, chromium
from click.testing import CliRunner
from conftest import PARAMS, design

from dashcad.build import BuildOptions, build
from dashcad.cli import cli
from dashcad.report import REPORT
from dashcad.report.glb import Paint, feature_edges, model_glb, models_glb
from dashcad.report.scene import bounds_mm, model_scene

VENDOR = Path(__file__).resolve().parents[1] / "dashcad" / "report" / "vendor" / "three"
BUDGET_BYTES = 5_000_000
FIRST_FRAME_MS = 2000


def run(*args):
    return CliRunner().invoke(cli, ["--params", str(PARAMS), *args])


# --- reading a page back ---------------------------------------------------------------------

class Tables(HTMLParser):
    """Every <table id=...> of a page as rows of cell texts, and the embedded blocks."""

    def __init__(self):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.scripts: dict[str, str] = {}
        self._table = self._cell = self._script = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table" and "id" in a:
            self._table = self.tables.setdefault(a["id"], [])
        elif tag == "tr" and self._table is not None:
            self._table.append([])
        elif tag in ("td", "th") and self._table is not None:
            self._cell = []
        elif tag == "script" and "id" in a:
            self._script = (a["id"], [])

    def handle_endtag(self, tag):
        if tag == "table":
            self._table = None
        elif tag in ("td", "th") and self._cell is not None:
            self._table[-1].append("".join(self._cell).strip())
            self._cell = None
        elif tag == "script" and self._script:
            self.scripts[self._script[0]] = "".join(self._script[1])
            self._script = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)
        if self._script:
            self._script[1].append(data)


def read_page(path: Path) -> Tables:
    t = Tables()
    t.feed(path.read_text(encoding="utf-8"))
    return t


def num(cell: str) -> float:
    return float(cell.replace(",", ""))


@pytest.fixture(scope="module")
def built(tmp_path_factory, coacd_cache):
    """v7 and delta-pp built once (hull collisions: the report reads whatever the build has)."""
    root = tmp_path_factory.mktemp("report")
    out = {}
    for name in ("v7", "delta-pp"):
        build(design(name), BuildOptions(out_dir=root, collision="hull", cache_dir=coacd_cache))
        out[name] = root / name
    return out


@pytest.fixture(scope="module")
def diff_page(tmp_path_factory):
    path = tmp_path_factory.mktemp("diff") / "v6-v7.html"
    r = run("diff", "v6", "v7", "--html", str(path), "--json")
    assert r.exit_code == 0, r.output
    return path, json.loads(r.output)


# --- the pages' content ----------------------------------------------------------------------

@pytest.mark.parametrize("name", ["v7", "delta-pp"])
def test_report_tables_hold_the_manifest_numbers(built, name):
    folder = built[name]
    man = json.loads((folder / "manifest.json").read_text())
    assert REPORT in man["files"] and man["file_targets"][REPORT] == "report"
    page = read_page(folder / REPORT)
    parts = {r[0]: r for r in page.tables["parts"][1:]}
    for e in man["targets"]["print"]["parts"]:
        row = parts[e["name"]]
        assert int(num(row[1])) == e["quantity"] and row[2] == e["material"]
        assert num(row[3]) == pytest.approx(e["mass_g"], abs=0.006)
        assert num(row[6]) == pytest.approx(e["print_time_h"], abs=0.006)
        beds = [b["file"] for pl in man["targets"]["print"]["plates"] for b in pl["beds"] if e["name"] in b["parts"]]
        assert beds and row[9] == ", ".join(beds)
    sim = man["targets"]["sim"]
    links = {r[0]: r for r in page.tables["links"][1:]}
    assert set(links) == set(sim["link_masses_g"])
    for link, mass in sim["link_masses_g"].items():
        assert num(links[link][3]) == pytest.approx(mass, abs=0.006)
    methods = " ".join(r[4] for r in links.values())
    for env, c in sim["collision"].items():
        assert f"{env}: {c['method']}" in methods
    assert len(page.tables["joints"]) - 1 == sim["joints"]
    files = {r[0] for r in page.tables["files"][1:]}
    assert files == set(man["files"]) - {REPORT}


def test_report_parameters_come_with_their_sources(built):
    page = read_page(built["v7"] / REPORT)
    rows = {r[0]: r for r in page.tables["params"][1:]}
    from dashcad.analysis.diff import param_changes
    want = {c["key"] for c in param_changes(design("v6"), design("v7"))}
    assert set(rows) == want and want
    assert all(r[4].startswith("v7.yaml:") for r in rows.values())


def test_report_metrics_come_from_the_family(built):
    page = read_page(built["v7"] / REPORT)
    m = design("v7").family.metrics
    cells = m.cells([m.measure(design("v7"))])
    assert [r[0] for r in page.tables["metrics"][1:]] == [label for label, _ in cells]
    assert "metrics" not in read_page(built["delta-pp"] / REPORT).tables  # the delta declares none


def test_report_is_self_contained_and_under_budget(built):
    text = (built["v7"] / REPORT).read_text(encoding="utf-8")
    assert len(text.encode()) < BUDGET_BYTES
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", text)  # nothing to fetch
    assert "data:image/png;base64," in text  # the preview picture is inside


def test_report_is_byte_identical_on_rebuild(built, tmp_path, coacd_cache):
    build(design("v7"), BuildOptions(out_dir=tmp_path, collision="hull", cache_dir=coacd_cache, force=True))
    assert (tmp_path / "v7" / REPORT).read_bytes() == (built["v7"] / REPORT).read_bytes()


def test_no_report_and_a_missing_report_is_rebuilt(tmp_path, coacd_cache):
    base = ["build", "v5", "--out", str(tmp_path), "--collision", "hull", "--cache", str(coacd_cache), "-q"]
    assert run(*base, "--no-report").exit_code == 0
    assert not (tmp_path / "v5" / REPORT).exists()
    r = run("report", "v5", "--out", str(tmp_path), "--collision", "hull", "--cache", str(coacd_cache), "-q")
    assert r.exit_code == 0 and "report" in r.output and (tmp_path / "v5" / REPORT).is_file()
    assert "up to date" in run(*base).output


def test_diff_page_holds_the_diff(diff_page):
    path, d = diff_page
    page = read_page(path)
    assert [r[0] for r in page.tables["reprint"][1:-1]] == [r["part"] for r in d["reprint"]]
    verdicts = {r[0]: r[1] for r in page.tables["verdicts"][1:]}
    assert verdicts == {p["part"]: p["verdict"] for p in d["parts"]}
    assert [r[0] for r in page.tables["params"][1:]] == [c["key"] for c in d["parameters"]]
    assert path.stat().st_size < BUDGET_BYTES


def test_diff_html_bad_path_exits_2(tmp_path):
    r = run("diff", "v6", "v7", "--html", str(tmp_path / "nowhere" / "x.html"))
    assert r.exit_code == 2 and "does not exist" in r.stderr
    r = run("diff", "v6", "v7", "--html", str(tmp_path / "x.png"))
    assert r.exit_code == 2 and "must be a .html" in r.stderr


# --- the GLB, the scene and the vendored library ------------------------------------------

def _glb_json(glb: bytes) -> dict:
    n = int.from_bytes(glb[12:16], "little")
    return json.loads(glb[20:20 + n])


def test_glb_is_valid_deterministic_and_to_scale():
    import trimesh
    model = design("v7").family.session(design("v7")).model()
    glb = model_glb(model)
    assert glb == model_glb(model)
    assert glb[:4] == b"glTF" and int.from_bytes(glb[8:12], "little") == len(glb) and len(glb) % 4 == 0
    g = _glb_json(glb)
    names = {n["name"] for n in g["nodes"]}
    assert {lk.name for lk in model.links} <= names
    for acc in g["accessors"]:
        view = g["bufferViews"][acc["bufferView"]]
        assert view["byteOffset"] % 4 == 0
    scene = trimesh.load(io.BytesIO(glb), file_type="glb")
    lo, hi = bounds_mm(model)
    # glTF is metres and y up: dashcad (x, y, z) mm -> (x, z, -y) m
    want = np.array([[lo[0], lo[2], -hi[1]], [hi[0], hi[2], -lo[1]]]) / 1000
    assert np.allclose(scene.bounds, want, atol=1e-6)


def test_feature_edges_of_a_cube_are_its_twelve_edges():
    import trimesh
    box = trimesh.creation.box((1, 1, 1))
    assert len(feature_edges(box.vertices, box.faces, 30.0)) == 12


def test_painted_glb_carries_vertex_colours():
    model = design("v7").family.session(design("v7")).model()
    lk = model.links[0]
    v = model.meshes[lk.visuals[0].mesh][0]
    node = f"a@{lk.name}_visual_0"
    glb = models_glb([("a@", model)], {node: Paint("dev", np.tile([1.0, 0.5, 0.0, 1.0], (len(v), 1)))},
                     {"dev": (1, 1, 1, 1)})
    g = _glb_json(glb)
    mesh = g["meshes"][next(n["mesh"] for n in g["nodes"] if n["name"] == node)]
    col = g["accessors"][mesh["primitives"][0]["attributes"]["COLOR_0"]]
    assert col["count"] == len(v) and col["normalized"]


def test_scene_roles_follow_the_loops():
    hand = model_scene(design("v7").family.session(design("v7")).model(), [])
    assert {j["role"] for j in hand["joints"]} == {"free"} and len(hand["motors"]) == 12
    delta = model_scene(design("delta-pp").family.session(design("delta-pp")).model(), [])
    roles = {j["name"]: j["role"] for j in delta["joints"]}
    assert {n for n, r in roles.items() if r == "driven"} == {"act0", "act1", "act2"}
    assert delta["closed"] and len(delta["connects"]) == 7


def test_vendored_three_matches_its_source_record():
    src = json.loads((VENDOR / "SOURCE.json").read_text())
    data = (VENDOR / "three.min.js").read_bytes()
    assert hashlib.sha256(data).hexdigest() == src["sha256"] and src["version"] == "0.187.0"
    assert src["npm_integrity"].startswith("sha512-")
    assert len(data) < 2_000_000 and b"</script" not in data.lower()
    assert "MIT License" in (VENDOR / "LICENSE").read_text()
    build_sh = (VENDOR.parents[3] / "scripts" / "three" / "build.sh").read_text()
    assert src["npm_integrity"] in build_sh and "three@0.187.0" in build_sh


# --- in the browser --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def browser():
    binary = chromium()
    if binary is None:
        message = "Chromium is not installed (Debian: apt-get install chromium); the browser tests need it"
        if os.environ.get("DASHCAD_REQUIRE_BROWSER"):
            pytest.fail(message)
        pytest.skip(message)
    b = Browser(binary, (1280, 900))
    yield b
    b.close()


@pytest.fixture
def shots(tmp_path):
    """Save a screenshot under the test's tmp folder (and $DASHCAD_ARTEFACTS)."""
    def save(b, name):
        path = tmp_path / f"{name}.png"
        b.screenshot(path)
        if os.environ.get("DASHCAD_ARTEFACTS"):
            dest = Path(os.environ["DASHCAD_ARTEFACTS"])
            dest.mkdir(parents=True, exist_ok=True)
            shutil.copy(path, dest / path.name)
        return path
    return save


def open_page(b, path: Path) -> dict:
    b.goto(path)
    b.wait("document.body.dataset.ready === '1' && document.body.dataset.presented === '1'", 30)
    assert b.console_errors() == []
    assert b.foreign_requests() == []
    return b.eval("window.__dashcad_t")


def next_frame(b, before: int) -> None:
    b.wait(f"window.__dashcad_frames > {before}")


def flat_fractions(b, colours: dict) -> dict[str, float]:
    b.eval("__dashcad.setFlat(true)")
    st = b.eval(f"__dashcad.pixelStats({json.dumps(colours)})")
    b.eval("__dashcad.setFlat(false)")
    return {k: n / (st["width"] * st["height"]) for k, n in st["near"].items()}


def picture(b) -> int:
    return b.eval("__dashcad.pixelStats().hash")


def first_frame_ms(b, path: Path) -> float:
    """Navigation start to the first frame on screen, best of up to three loads (other
    work on a shared machine only ever adds time)."""
    times = []
    while len(times) < 3 and (not times or min(times) >= FIRST_FRAME_MS):
        times.append(open_page(b, path)["presented"])
    return min(times)


def test_v7_report_in_the_browser(browser, built, shots):
    b = browser
    assert first_frame_ms(b, built["v7"] / REPORT) < FIRST_FRAME_MS
    # the tables as the browser shows them hold the manifest's numbers
    man = json.loads((built["v7"] / "manifest.json").read_text())
    rows = b.eval("Object.fromEntries([...document.querySelectorAll('#parts tbody tr')]"
                  ".map(r => [r.cells[0].textContent, [...r.cells].map(c => c.textContent)]))")
    for e in man["targets"]["print"]["parts"]:
        assert num(rows[e["name"]][3]) == pytest.approx(e["mass_g"], abs=0.006)
    masses = b.eval("Object.fromEntries([...document.querySelectorAll('#links tbody tr')]"
                    ".map(r => [r.cells[0].textContent, r.cells[3].textContent]))")
    assert {k: num(v) for k, v in masses.items()} == pytest.approx(man["targets"]["sim"]["link_masses_g"], abs=0.006)
    shots(b, "v7-report")
    lit = b.eval("__dashcad.pixelStats()")
    assert lit["foreground"] > 0.15, lit  # the model fills the view
    mats = b.eval("__dashcad.D.models[0].materials")
    seen = flat_fractions(b, mats)
    assert sum(v > 0.005 for v in seen.values()) >= 2, seen  # drawn in its own colours

    # a joint slider moved with the keyboard: the joint goes to its limit, the picture changes
    h0, f0 = picture(b), b.eval("__dashcad_frames")
    b.eval("document.querySelector('input[data-joint=\"if_pip\"]').focus()")
    b.key("End", 35)
    next_frame(b, f0)
    top = b.eval("__dashcad.D.models[0].joints.find(j => j.name === 'if_pip').range[1]")
    assert b.eval("__dashcad.joints().if_pip") == pytest.approx(top, abs=1e-3)
    assert picture(b) != h0
    shots(b, "v7-slider-if_pip")

    # the curl motor through the model's calibration: PIP and DIP move (and the MCP, which the curl
    # cable crosses), the finger's other motors stay, no other finger moves
    b.eval("__dashcad.setPose('home')")
    q0 = b.eval("__dashcad.joints()")
    others = {m: b.eval(f"__dashcad.motorValue('{m}')") for m in ("mf_m0", "mf_m1")}
    target = b.eval("__dashcad.motorValue('mf_m2')") + 15
    b.eval(f"(() => {{ const s = document.querySelector('input[data-motor=\"mf_m2\"]'); s.value = {target};"
           " s.dispatchEvent(new Event('input', {bubbles: true})); })()")
    q1 = b.eval("__dashcad.joints()")
    assert b.eval("__dashcad.motorValue('mf_m2')") == pytest.approx(target, abs=0.01)
    for m, v in others.items():
        assert b.eval(f"__dashcad.motorValue('{m}')") == pytest.approx(v, abs=1e-6)
    moved = {j for j in q1 if abs(q1[j] - q0[j]) > 1e-6}
    assert {"mf_pip", "mf_dip"} <= moved <= {"mf_mcp_side", "mf_mcp_fwd", "mf_pip", "mf_dip"}

    # pose buttons clicked with the mouse set every joint to the family's pose
    s = design("v7").family.session(design("v7"))
    for pose in ("curl", "pinch"):
        f0 = b.eval("__dashcad_frames")
        b.click(f"button[data-pose='{pose}']")
        next_frame(b, f0)
        q, want = b.eval("__dashcad.joints()"), s.pose_qpos(pose)
        assert all(abs(q[j] - want[j]) < 1e-6 for j in want)
        shots(b, f"v7-pose-{pose}")

    # the drawn model where the simulator puts it (MuJoCo forward kinematics, same pose)
    import mujoco

    from dashcad.render import compile_visual
    m = compile_visual(s.model(), look=False)
    d = mujoco.MjData(m)
    for j in want:  # the rotors (MJCF only) are not drawn
        d.qpos[m.joint(j).qposadr[0]] = math.radians(want[j])
    mujoco.mj_kinematics(m, d)
    err = max(math.dist(b.eval(f"__dashcad.drawnPosition('{lk.name}')"), d.xpos[m.body(lk.name).id] * 1000)
              for lk in s.model().links if not lk.sim_only)
    assert err < 1e-3, err

    # an orbit drag turns the view
    h0, f0 = picture(b), b.eval("__dashcad_frames")
    x, y = b.centre("#view")
    b.drag(x, y, 160, 40)
    next_frame(b, f0)
    assert picture(b) != h0
    shots(b, "v7-orbit")
    assert b.console_errors() == []


def test_delta_report_in_the_browser(browser, built, shots):
    from dashcad.families.delta.kinematics import fk
    from dashcad.families.delta.layout import delta_of, home_heights
    from dashcad.families.delta.model import joint_values, named_target
    b = browser
    assert first_frame_ms(b, built["delta-pp"] / REPORT) < FIRST_FRAME_MS
    shots(b, "delta-pp-report")
    p = design("delta-pp").params
    # no slider on a passive joint: the loops decide them
    assert b.eval("document.querySelectorAll('input[data-joint]').length") == 3
    # an actuator slider, keyboard to its top: the legs follow as the delta's own kinematics say
    h0, f0 = picture(b), b.eval("__dashcad_frames")
    b.eval("document.querySelector('input[data-joint=\"act0\"]').focus()")
    b.key("End", 35)
    next_frame(b, f0)
    assert picture(b) != h0 and b.eval("__dashcad.loopGap()") < 1e-3
    q = b.eval("__dashcad.joints()")
    h = home_heights(p) + np.array([q["act0"], q["act1"], q["act2"]])
    want = joint_values(p, fk(delta_of(p), h))
    assert max(abs(q[j] - want[j]) for j in want) < 1e-3  # deg / mm
    shots(b, "delta-pp-act0")
    # the platform's point moved in x, y, z: every joint follows (the delta's IK, solved in the page)
    T = design("delta-pp").family.session(design("delta-pp")).model().T_world_root
    for pose in ("reach", "low"):
        goal = (T @ np.r_[named_target(p, pose), 1.0])[:3]
        assert b.eval(f"__dashcad.moveSite('ee', {goal.tolist()})")
        q, want = b.eval("__dashcad.joints()"), joint_values(p, named_target(p, pose))
        assert max(abs(q[j] - want[j]) for j in want) < 1e-3
        shots(b, f"delta-pp-point-{pose}")
    assert not b.eval("__dashcad.moveSite('ee', [0, 0, 900])")  # out of reach: refused
    mats = b.eval("__dashcad.D.models[0].materials")
    assert sum(v > 0.005 for v in flat_fractions(b, mats).values()) >= 2
    assert b.console_errors() == []


def test_diff_page_in_the_browser(browser, diff_page, shots):
    from dashcad.render import COLOURS_BY_VERDICT
    b = browser
    path, d = diff_page
    open_page(b, path)
    shots(b, "diff-v6-v7")
    seen = flat_fractions(b, {v: COLOURS_BY_VERDICT[v] for v in ("moved", "identical")})
    assert seen["moved"] > 0.01 and seen["identical"] > 0.01, seen  # the fingers were moved, the housing kept
    # the palm's changed sockets as a colour map: orange-red pixels of the deviation ramp
    b.eval("__dashcad.setFlat(true)")
    hot = b.eval("__dashcad.pixelStats({hot: [1.0, 0.55, 0.1]}, 60).near.hot")
    b.eval("__dashcad.setFlat(false)")
    assert hot > 50, hot
    h0, f0 = picture(b), b.eval("__dashcad_frames")
    b.click("button[data-layout='side']")
    next_frame(b, f0)
    assert picture(b) != h0
    shots(b, "diff-v6-v7-side")
    assert b.console_errors() == []


def test_a_broken_page_is_caught(browser, built, tmp_path):
    """The checks can fail: a page whose model data is damaged reports a console error."""
    text = (built["v7"] / REPORT).read_text(encoding="utf-8")
    bad = tmp_path / "bad.html"
    start = text.index('id="dashcad-glb">') + len('id="dashcad-glb">')
    bad.write_text(text[:start] + base64.b64encode(b"not a glb").decode() + text[text.index("</script>", start):],
                   encoding="utf-8")
    browser.goto(bad)
    with pytest.raises(AssertionError, match="console errors"):
        browser.wait("document.body.dataset.ready === '1'", 10)


@pytest.mark.parametrize("seed", range(3))
def test_a_camera_fitted_to_the_hull_vertices_is_fitted_to_every_point(seed):
    """The view chooser fits its cameras to the samples' convex hull only: the fit is a
    maximum of linear functions of the points, so it must come out the same."""
    from dashcad.render import CANDIDATE_VIEWS, fit_camera, hull_vertices
    pts = np.random.default_rng(seed).normal(size=(3000, 3)) * (60.0, 20.0, 90.0)
    ext = hull_vertices(pts)
    assert len(ext) < len(pts) / 5
    for az, el in CANDIDATE_VIEWS:
        (c1, d1), (c2, d2) = fit_camera(pts, az, el), fit_camera(ext, az, el)
        assert np.allclose(c1, c2, atol=1e-9) and d1 == pytest.approx(d2, abs=1e-9)


def test_the_parameters_table_follows_an_edited_parent(tmp_path):
    """The parent a report compares against is kept between rebuilds only while the files
    it was resolved from are unchanged: an edit of the parent shows at once."""
    from dashcad.families import load_design
    from dashcad.report.build_report import parameters_section
    parent, child = tmp_path / "parent.yaml", tmp_path / "child.yaml"
    parent.write_text(f"schema_version: 1\nextends: {PARAMS / 'v7.yaml'}\npalm: {{width_mm: 90}}\n")
    child.write_text("schema_version: 1\nextends: parent\npalm: {height_mm: 76}\n")
    first = parameters_section(load_design(child, PARAMS))
    assert "palm.height_mm" in first and "palm.width_mm" not in first
    parent.write_text(f"schema_version: 1\nextends: {PARAMS / 'v7.yaml'}\npalm: {{width_mm: 94}}\n")
    again = parameters_section(load_design(child, PARAMS))
    assert "palm.height_mm" in again and "palm.width_mm" not in again  # a stale parent would say 90 -> 94
    child.write_text("schema_version: 1\nextends: parent\npalm: {height_mm: 76, width_mm: 96}\n")
    assert "palm.width_mm" in parameters_section(load_design(child, PARAMS))
