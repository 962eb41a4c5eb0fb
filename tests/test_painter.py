"""The preview's helper process: the same picture as drawing it here, whatever happens to
the helper, and the same error messages."""

from __future__ import annotations

import os
import signal
import time

import pytest
from conftest import design

from dashcad import families
from dashcad.errors import DashcadError
from dashcad.export import painter
from dashcad.export.preview import write_preview


@pytest.fixture(scope="module")
def coupon_parts():
    d = design("parallelogram-coupons")
    return dict(sorted(families.session(d).parts().items())[:3]), d.params


def test_the_helper_draws_the_picture_drawn_here(tmp_path, coupon_parts):
    parts, params = coupon_parts
    assert write_preview(parts, params, tmp_path / "here.png", "c", tmp_path / "c1") == []
    assert painter.Drawing(parts, params, tmp_path / "helper.png", "c", tmp_path / "c2").join() == []
    assert (tmp_path / "here.png").read_bytes() == (tmp_path / "helper.png").read_bytes()
    pid = painter.helper_pid()
    assert pid is not None and pid != os.getpid()
    painter.Drawing(parts, params, tmp_path / "again.png", "c", tmp_path / "c2").join()  # from the cache
    assert painter.helper_pid() == pid  # one helper, kept
    assert (tmp_path / "again.png").read_bytes() == (tmp_path / "here.png").read_bytes()


def test_a_killed_helper_costs_only_time(tmp_path, coupon_parts):
    parts, params = coupon_parts
    painter.start()
    os.kill(painter.helper_pid(), signal.SIGKILL)
    time.sleep(0.2)
    job = painter.Drawing(parts, params, tmp_path / "a.png", "c", tmp_path / "c")  # a new helper starts
    os.kill(painter.helper_pid(), signal.SIGKILL)  # and dies while drawing: drawn here instead
    assert job.join() == []
    write_preview(parts, params, tmp_path / "b.png", "c", tmp_path / "c")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_the_helpers_errors_are_the_builds_messages(tmp_path, coupon_parts):
    parts, params = coupon_parts
    with pytest.raises(DashcadError, match="cannot write"):
        painter.Drawing(parts, params, tmp_path / "no-such-folder" / "a.png", "c", tmp_path / "c").join()
    assert painter.Drawing(parts, params, tmp_path / "a.png", "c", tmp_path / "c").join() == []  # still serving


def test_a_ctrl_c_while_waiting_leaves_no_stale_answer(tmp_path, coupon_parts):
    """Interrupted while the helper draws: the next drawing gets its own picture, not the
    interrupted one's answer, and the interrupted one is no longer being written."""
    parts, params = coupon_parts
    job = painter.Drawing(parts, params, tmp_path / "a.png", "c", tmp_path / "cold-cache")
    drawing_pid = painter.helper_pid()
    signal.setitimer(signal.ITIMER_REAL, 0.05)
    old = signal.signal(signal.SIGALRM, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            job.join()
    finally:
        signal.signal(signal.SIGALRM, old)
    assert not os.path.exists(f"/proc/{drawing_pid}")  # its helper was stopped (and reaped), not left drawing
    time.sleep(0.5)
    assert not (tmp_path / "a.png").exists()
    assert painter.Drawing(parts, params, tmp_path / "b.png", "c", tmp_path / "c").join() == []
    write_preview(parts, params, tmp_path / "here.png", "c", tmp_path / "c2")
    assert (tmp_path / "b.png").read_bytes() == (tmp_path / "here.png").read_bytes()
