"""A package that installs anywhere and a first day that works: the wheel ships every
subpackage, the templates and the thesis designs; the user's params folder is searched
first, then the shipped designs; manifests name their sources the same from any folder;
pictures survive a rebuild; a user's own design passes the suite's design checks."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import PARAMS, ROOT, TEMPLATES

from dashcad.cli import cli
from dashcad.designs import SHIPPED, SHIPPED_SPACES
from dashcad.params.resolve import list_designs, params_dir, shipped

FAST_BUILD = ["--only", "print", "-q", "--no-preview"]


def run(*args, env=None):
    return CliRunner(env=env).invoke(cli, list(args), catch_exceptions=False)


def test_the_wheel_lists_every_package():
    """pyproject.toml names every package (a new subpackage is otherwise left out of the
    wheel silently) and maps params/ and templates/ to dashcad.designs / dashcad.templates."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    folders = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "dashcad").rglob("*.py")}
    assert set(cfg["packages"]) == folders | {"dashcad.designs", "dashcad.templates"}
    assert cfg["package-dir"] == {"dashcad.designs": "params", "dashcad.templates": "templates"}
    assert cfg["package-data"]["dashcad.templates"] == ["*.yaml"]
    # the designs: exactly the shipped ones, never a user's own file in params/
    assert sorted(cfg["package-data"]["dashcad.designs"]) == sorted(f"{n}.yaml" for n in SHIPPED + SHIPPED_SPACES)


def test_the_constraints_pin_every_dependency_inside_its_range():
    """constraints.txt (the versions CI and the README install) pins each dependency and
    test extra of pyproject.toml to one version its range admits, and the installed version
    is that one: a release outside the range (manifold3d 4.0 broke every build) cannot
    reach CI, and the range cannot drift away from what CI tests."""
    tomllib = pytest.importorskip("tomllib")
    from importlib.metadata import version

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = [Requirement(r) for r in project["dependencies"] + project["optional-dependencies"]["test"]]
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, v = line.partition("==")
            pins[canonicalize_name(name)] = v.strip()
    for req in wanted:
        if req.marker is not None and not req.marker.evaluate():
            continue
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not pinned in constraints.txt"
        assert req.specifier.contains(pins[name], prereleases=True), f"{req.name}=={pins[name]} is outside {req}"
        have = version(req.name)
        assert have == pins[name], (f"installed {req.name} {have} is not the pinned {pins[name]}: "
                                    "reinstall with pip install -c constraints.txt -e '.[test]'")


def test_shipped_designs_and_templates_are_package_data():
    assert {p.stem for p in shipped("designs").glob("*.yaml")} >= set(SHIPPED)
    assert {p.stem for p in shipped("templates").glob("*.yaml")} == {p.stem for p in TEMPLATES.glob("*.yaml")}
    assert set(SHIPPED) <= {p.stem for p in PARAMS.glob("*.yaml")}


def test_the_users_folder_is_searched_first_then_the_shipped_designs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DASHCAD_PARAMS", raising=False)
    assert params_dir().resolve() == shipped("designs").resolve()  # no ./params: the shipped designs
    r = run("list")
    assert r.exit_code == 0 and all(n in r.output for n in SHIPPED) and "shipped" in r.output
    r = run("new", "v8", "--from", "v7")  # into ./params, extending the shipped v7 by name
    assert r.exit_code == 0, r.output
    assert "extends: v7\n" in (tmp_path / "params/v8.yaml").read_text()
    (tmp_path / "params/v7.yaml").write_text("schema_version: 1\nextends: v7\npalm: {width_mm: 90}\n")
    names = {p.stem: p for p in list_designs(params_dir())}
    assert set(SHIPPED) | {"v8"} <= set(names) and names["v7"].parent.resolve() == (tmp_path / "params").resolve()
    r = run("list")
    assert "v8" in r.output and "shadows the shipped v7" in r.output
    r = run("build", "v7", "--out", "out", *FAST_BUILD)  # the user's v7, which extends the shipped one
    assert r.exit_code == 0, r.output
    m = json.loads((tmp_path / "out/v7/manifest.json").read_text())
    assert m["sources"][-2:] == ["<dashcad>/designs/v7.yaml", "<params>/v7.yaml"]


def test_manifest_sources_do_not_depend_on_the_working_folder(tmp_path, monkeypatch):
    manifests = []
    for cwd in (tmp_path / "a", tmp_path / "b" / "deeper"):
        cwd.mkdir(parents=True)
        monkeypatch.chdir(cwd)
        r = run("--params", str(PARAMS), "build", "v7", "--out", str(tmp_path / cwd.name), *FAST_BUILD)
        assert r.exit_code == 0
        manifests.append((tmp_path / cwd.name / "v7/manifest.json").read_text())
    assert manifests[0] == manifests[1]
    sources = json.loads(manifests[0])["sources"]
    assert sources[0] == "<dashcad>/templates/dash-hand.yaml" and sources[-1] == "<dashcad>/designs/v7.yaml"


def test_a_same_named_design_from_elsewhere_warns_and_names_its_source(tmp_path):
    out = tmp_path / "out"
    assert run("--params", str(PARAMS), "build", "v7", "--out", str(out), *FAST_BUILD).exit_code == 0
    mine = tmp_path / "mine" / "v7.yaml"
    mine.parent.mkdir()
    mine.write_text("schema_version: 1\nextends: v7\npalm: {width_mm: 90}\n")  # extends the shipped v7
    r = run("--params", str(PARAMS), "build", str(mine), "--out", str(out), *FAST_BUILD)
    assert r.exit_code == 0, r.output
    assert "<dashcad>/designs/v7.yaml" in r.stderr and str(mine.resolve()) in r.stderr and "--out" in r.stderr
    m = json.loads((out / "v7/manifest.json").read_text())
    assert m["sources"][-1] == "<out>/../mine/v7.yaml" and "held" not in json.dumps(m["warnings"])


def test_render_default_is_beside_the_build_and_survives_a_rebuild(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("--params", str(PARAMS), "render", "delta-pp", "--size", "64")
    assert r.exit_code == 0, r.output
    pic = tmp_path / "out/delta-pp-home.png"
    assert pic.is_file() and not (tmp_path / "out/delta-pp").exists()
    assert run("--params", str(PARAMS), "build", "delta-pp", *FAST_BUILD).exit_code == 0
    assert run("--params", str(PARAMS), "build", "delta-pp", "--force", *FAST_BUILD).exit_code == 0
    assert pic.is_file()


@pytest.mark.slow
def test_new_design_then_the_suites_design_checks_pass(tmp_path):
    """`dashcad new v8 --from v7` in a checkout, then the design checks of the suite: the
    strict thesis checks skip v8, the checks every design must pass include it."""
    for d in ("params", "templates"):
        shutil.copytree(ROOT / d, tmp_path / d)
    shutil.copytree(ROOT / "tests", tmp_path / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k != "DASHCAD_PARAMS"}
    dashcad = Path(sys.executable).with_name("dashcad")
    r = subprocess.run([str(dashcad), "new", "v8", "--from", "v7"], cwd=tmp_path, env=env, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_params.py",
                        "tests/test_meshes.py", "tests/test_sim.py", "-k", "v8 or every or names", "-m", "not slow"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=1200)
    tail = r.stdout[-3000:]
    assert r.returncode == 0, tail
    assert "failed" not in tail and "passed" in tail
    assert "v8" in subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "tests/test_meshes.py"],
                                  cwd=tmp_path, env=env, capture_output=True, text=True).stdout


@pytest.mark.slow
def test_a_wheel_installed_outside_the_checkout_builds_v7(tmp_path):
    """Build a wheel, install it in a fresh venv in a temporary folder, then from another
    folder: `dashcad list` shows the shipped designs, `dashcad build v7` builds them. The
    venv takes the newest releases pyproject's ranges admit (not constraints.txt): what a
    `pip install` gives a user today (manifold3d 4.x while the suite pins 3.5.5)."""
    dist = tmp_path / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(ROOT)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    wheel = next(dist.glob("dashcad-*.whl"))
    import zipfile
    names = zipfile.ZipFile(wheel).namelist()
    assert "dashcad/designs/v7.yaml" in names and "dashcad/templates/dash-hand.yaml" in names
    designs = {n.split("/")[-1] for n in names if n.startswith("dashcad/designs/") and n.endswith(".yaml")}
    assert designs == {f"{n}.yaml" for n in SHIPPED + SHIPPED_SPACES}  # a user's own params/ files stay out
    assert "dashcad/analysis/diff.py" in names and "dashcad/families/hand/fingertips/wedge.py" in names
    assert "dashcad/report/viewer.js" in names
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    r = subprocess.run([str(venv / "bin/pip"), "install", "-q", str(wheel)], capture_output=True, text=True,
                       timeout=1500)
    assert r.returncode == 0, r.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("DASHCAD_PARAMS", "PYTHONPATH")}
    r = subprocess.run([str(venv / "bin/dashcad"), "list"], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert r.returncode == 0 and all(n in r.stdout for n in SHIPPED), r.stdout + r.stderr
    out = elsewhere / "out"
    r = subprocess.run([str(venv / "bin/dashcad"), "build", "v7", "--out", str(out), "--collision", "hull",
                        "--no-preview", "-q"], cwd=elsewhere, env=env, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    m = json.loads((out / "v7/manifest.json").read_text())
    assert m["sources"][-1] == "<dashcad>/designs/v7.yaml" and (out / "v7/sim/dash_v7.urdf").is_file()
    assert sorted(m["targets"]) == ["print", "sim"] and (out / "v7/print/pla-1.3mf").is_file()
