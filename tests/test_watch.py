"""build --watch: one process that rebuilds a design whenever its files change."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import PARAMS, TEMPLATES

from dashcad.errors import DashcadError
from dashcad.watch import changed_files, stamp, watch


class Script:
    """A fake clock for :func:`watch`: each sleep runs the next edit; the first sleep after
    the last edit ends the loop."""

    def __init__(self, edits):
        self.edits, self.done = [e for edit in edits for e in (edit, lambda: None)], False  # each then settles

    def sleep(self, _s):
        if self.edits:
            self.edits.pop(0)()
        else:
            self.done = True


def _run(tmp_path, edits, fail_when=None):
    main, base = tmp_path / "d.yaml", tmp_path / "base.yaml"
    main.write_text("a: 1\n")
    base.write_text("b: 1\n")
    built = []

    def load():
        text = main.read_text() + base.read_text()
        if fail_when and fail_when in text:
            raise DashcadError(f"bad value: {fail_when}\n  fix:  change it")
        return text

    script = Script(edits)
    events = []
    for ev in watch(main, load, lambda d: built.append(d) or len(built), lambda d: [base, main], 0.0,
                    keep_going=lambda: not script.done, sleep=script.sleep):
        events.append(ev)
    return events, built, main, base


def test_the_first_pass_builds_and_each_change_of_any_source_rebuilds(tmp_path):
    def edit(name, text):
        return lambda: (tmp_path / name).write_text(text)
    events, built, main, base = _run(tmp_path, [edit("d.yaml", "a: 2\n"), edit("base.yaml", "b: 2\n")])
    assert [e.kind for e in events] == ["built", "built", "built"]
    assert built == ["a: 1\nb: 1\n", "a: 2\nb: 1\n", "a: 2\nb: 2\n"]
    assert [tuple(p.name for p in e.changed) for e in events] == [(), ("d.yaml",), ("base.yaml",)]


def test_a_burst_of_writes_is_built_once(tmp_path):
    p = tmp_path / "d.yaml"
    script = Script([])
    script.edits = [lambda: p.write_text("a: "), lambda: p.write_text("a: 5\n"), lambda: None]
    built = []
    p.write_text("a: 1\n")
    events = list(watch(p, p.read_text, built.append, lambda d: [p], 0.0, keep_going=lambda: not script.done,
                        sleep=script.sleep))
    assert built == ["a: 1\n", "a: 5\n"] and len(events) == 2


def test_rewriting_the_same_bytes_rebuilds_nothing(tmp_path):
    def touch():
        p = tmp_path / "d.yaml"
        p.write_text(p.read_text())
        os.utime(p, ns=(time.time_ns() + 10**9, time.time_ns() + 10**9))
    events, built, *_ = _run(tmp_path, [touch, touch])
    assert [e.kind for e in events] == ["built"] and len(built) == 1


def test_a_bad_edit_is_reported_and_watched_until_fixed(tmp_path):
    def edit(text):
        return lambda: (tmp_path / "d.yaml").write_text(text)
    events, built, *_ = _run(tmp_path, [edit("a: oops\n"), edit("a: 3\n")], fail_when="oops")
    assert [e.kind for e in events] == ["built", "failed", "built"]
    assert "bad value: oops" in events[1].error and "fix:" in events[1].error
    assert built[-1] == "a: 3\nb: 1\n"


def test_a_deleted_source_counts_as_a_change(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("x")
    stamps = {p: stamp(p)}
    p.unlink()
    new, changed = changed_files(stamps)
    assert changed == (p,) and new[p] is None


@pytest.mark.slow
def test_build_watch_rebuilds_a_design_when_its_file_changes_and_stops_on_ctrl_c(tmp_path):
    """A design with a simulation model and a preview, up to date when the watch starts (so
    the watcher warms up first): a comment changes nothing, a parameter rebuilds it with its
    preview, Ctrl-C ends it cleanly."""
    params = tmp_path / "params"
    params.mkdir()
    (params / "w.yaml").write_text((PARAMS / "delta-pp.yaml").read_text())
    env = dict(os.environ, DASHCAD_CACHE=str(tmp_path / "cache"))
    base = [sys.executable, "-m", "dashcad", "--params", str(params), "build", "w", "--out", str(tmp_path / "out"),
            "-q"]
    subprocess.run(base, env=env, check=True, capture_output=True, cwd=tmp_path)
    proc = subprocess.Popen([*base, "--watch", "--interval", "0.05"], env=env, stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, cwd=tmp_path)
    lines = []
    try:
        lines.append(_until(proc, " in "))
        assert "ready for changes after" in lines[0]  # it rehearsed the build, and tidied up after
        assert sorted(p.name for p in (tmp_path / "out").iterdir() if not p.name.endswith(".lock")) == ["w"]
        preview = (tmp_path / "out" / "w" / "preview.png").read_bytes()
        text = (params / "w.yaml").read_text()
        _save(params / "w.yaml", text + "\n# a comment changes nothing built\n")
        lines.append(_until(proc, " in "))
        _save(params / "w.yaml", text.replace("beam_spacing_mm: 6 ", "beam_spacing_mm: 7 "))
        lines.append(_until(proc, " in "))
        assert (tmp_path / "out" / "w" / "preview.png").read_bytes() != preview
    finally:
        proc.send_signal(signal.SIGINT)
        rest = proc.communicate(timeout=60)[1]
    assert proc.returncode == 0 and "stopped watching" in rest and "Traceback" not in rest
    assert [line.split(" in ")[0] for line in lines] == ["w: up to date", "w: up to date", "w: built"]


def _save(path: Path, text: str) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _until(proc, needle: str) -> str:
    for line in proc.stderr:
        if needle in line and line.startswith("w: "):
            return line
    raise AssertionError("the watcher stopped")


def test_a_users_design_is_watched_through_every_file_it_extends(tmp_path):
    """What --watch watches: the user's file, the shipped design it extends and the
    templates under that, root first; an edit of the parent rebuilds the child."""
    import shutil

    from dashcad.families import load_design
    params = tmp_path / "params"
    shutil.copytree(PARAMS, params)
    shutil.copytree(TEMPLATES, tmp_path / "templates")
    (params / "mine.yaml").write_text("schema_version: 1\nextends: v7\nfinger:\n  fingertip:\n    thickness_mm: 6.5\n")
    d = load_design("mine", params)
    chain = [Path(p) for p in d.resolved.chain]
    assert chain[-2:] == [params / "v7.yaml", params / "mine.yaml"] and len(chain) > 2
    assert all(p.is_file() and tmp_path in p.parents for p in chain)
    parent = params / "v7.yaml"
    script = Script([lambda: parent.write_text(parent.read_text() + "\n# edited\n")])
    built = []
    events = list(watch(params / "mine.yaml", lambda: load_design("mine", params), built.append,
                        lambda d: [Path(p) for p in d.resolved.chain], 0.0, keep_going=lambda: not script.done,
                        sleep=script.sleep))
    assert [(e.kind, tuple(p.name for p in e.changed)) for e in events] == [("built", ()),
                                                                           ("built", ("v7.yaml",))]


def test_a_rehearsal_leaves_the_output_folder_as_it_was_and_a_killed_ones_folder_is_tidied(tmp_path):
    """warm() builds the design in full into a scratch folder of the output folder and
    deletes it; a scratch folder left by a killed watcher is removed by the next build."""
    from dashcad.build import BuildOptions, build, warm
    from dashcad.families import load_design
    params = tmp_path / "params"
    params.mkdir()
    (params / "w.yaml").write_text((PARAMS / "delta-pp.yaml").read_text())
    d = load_design("w", params)
    opts = BuildOptions(out_dir=tmp_path / "out", cache_dir=tmp_path / "cache", preview=False, report=False)
    build(d, opts)
    before = {p.relative_to(tmp_path / "out"): p.read_bytes() for p in (tmp_path / "out").rglob("*") if p.is_file()}
    warm(d, opts)
    after = {p.relative_to(tmp_path / "out"): p.read_bytes() for p in (tmp_path / "out").rglob("*") if p.is_file()}
    assert after == before and sorted(p.name for p in (tmp_path / "out").iterdir()) == ["w"]
    stale = tmp_path / "out" / ".w.warm-999999"
    (stale / "w").mkdir(parents=True)
    with open(params / "w.yaml", "a") as f:
        f.write("\n# a comment\n")
    res = build(load_design("w", params), opts)
    assert res.up_to_date and not stale.exists()
    live = subprocess.Popen(["sleep", "60"])  # a running watcher's rehearsal is left alone
    try:
        busy = tmp_path / "out" / f".w.warm-{live.pid}"
        (busy / "w").mkdir(parents=True)
        assert build(load_design("w", params), opts).up_to_date and busy.exists()
    finally:
        live.kill()
        live.wait()
    assert build(load_design("w", params), opts).up_to_date and not busy.exists()


@pytest.mark.slow
def test_ctrl_c_while_the_watcher_builds_exits_130(tmp_path):
    """Ctrl-C during a pass (here the rehearsal of an up-to-date design) is an interrupted
    build: exit 130, no scratch folder left; while idle it is the normal end (exit 0)."""
    params = tmp_path / "params"
    params.mkdir()
    (params / "w.yaml").write_text((PARAMS / "v7.yaml").read_text())
    shutil.copytree(TEMPLATES, tmp_path / "templates")
    env = dict(os.environ, DASHCAD_CACHE=str(tmp_path / "cache"))
    base = [sys.executable, "-m", "dashcad", "--params", str(params), "build", "w", "--out", str(tmp_path / "out"),
            "--collision", "hull", "-q"]
    subprocess.run(base, env=env, check=True, capture_output=True, cwd=tmp_path)
    proc = subprocess.Popen([*base, "--watch", "--interval", "0.05"], env=env, stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, cwd=tmp_path)
    try:
        assert "watching" in proc.stderr.readline()
        time.sleep(0.3)  # the first pass finds it up to date and rehearses it (about a second)
    finally:
        proc.send_signal(signal.SIGINT)
        rest = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, rest
    assert "Traceback" not in rest and not list((tmp_path / "out").glob(".w.warm-*"))
