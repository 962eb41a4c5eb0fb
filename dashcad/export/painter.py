"""A helper process that draws a build's ``preview.png`` while the build goes on.

Drawing the sheet is about a second of MuJoCo rendering and image work that holds the GIL
for much of that time: in a thread of the build it slowed the simulation export nearly as
much as it overlapped it. A process of its own draws on the other core. One helper serves
a dashcad process: started (``python -m dashcad.export.painter``, so that a user's script
needs no ``if __name__ == "__main__"`` guard) for the first preview and kept for the next
ones (``build --watch``, a sweep worker that builds print files). It dies with the process
that started it (PR_SET_PDEATHSIG) and ignores Ctrl-C, which is for the build.

Requests and answers are pickles on two pipes of their own: the parts travel as plain
arrays (:class:`~dashcad.export.preview.Tile`), errors come back as the messages a build in
this process would give. One drawing at a time: a second thread that asks while the helper
is busy draws in its own process.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import subprocess
import sys
import threading
import traceback
from pathlib import Path

from dashcad.errors import DashcadError, MachineError
from dashcad.export.collision import default_cache_dir
from dashcad.export.preview import draw_tiles, tiles_of


class _Helper:
    def __init__(self):
        req_r, req_w = os.pipe()
        res_r, res_w = os.pipe()
        # Mesa's software rasteriser on one core: the build has the other (with all of them, a
        # drawing that overlaps the build slowed it by a third); dashcad importable as here
        path = os.pathsep.join([str(Path(__file__).resolve().parents[2]), os.environ.get("PYTHONPATH", "")])
        env = dict(os.environ, DASHCAD_PARENT_PID=str(os.getpid()), LP_NUM_THREADS="1", PYTHONPATH=path)
        try:
            self.proc = subprocess.Popen([sys.executable, "-m", "dashcad.export.painter", str(req_r), str(res_w)],
                                         pass_fds=(req_r, res_w), env=env, stdin=subprocess.DEVNULL)
        except BaseException:
            for fd in (req_r, req_w, res_r, res_w):
                os.close(fd)
            raise
        os.close(req_r)
        os.close(res_w)
        self.send = os.fdopen(req_w, "wb")
        self.recv = os.fdopen(res_r, "rb")
        self.busy = threading.Lock()

    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        for f in (self.send, self.recv):
            with contextlib.suppress(OSError, ValueError):
                f.close()
        if self.alive():
            self.proc.kill()
        self.proc.wait()


_lock = threading.Lock()
_helper: _Helper | None = None
_failed = False  # the helper could not start, or died before its first answer: draw here from now on


def _get() -> _Helper | None:
    """The running helper (started if needed), or None where none can run."""
    global _helper, _failed
    with _lock:
        if _failed:
            return None
        if _helper is None or not _helper.alive():
            if _helper is not None:
                _helper.close()
            try:
                _helper = _Helper()
            except OSError:  # no process to spare (EAGAIN, EMFILE...): drawing here only costs time
                _helper, _failed = None, True
        return _helper


def _drop(h: _Helper, crashed_means_failed: bool = False) -> None:
    """Stop using ``h`` (its pipes may hold half a message). With ``crashed_means_failed``,
    a helper that exited by itself with an error (it cannot import, say) is not started
    again in this process; one that was killed is."""
    global _helper, _failed
    with _lock:
        if _helper is h:
            _helper = None
    h.close()
    if crashed_means_failed and h.proc.returncode not in (0, -signal.SIGKILL):
        with _lock:
            _failed = True


def start() -> None:
    """Start the helper now (a process that stays running draws its first preview sooner)."""
    _get()


def helper_pid() -> int | None:
    """The helper's process id, if one is running."""
    with _lock:
        return _helper.proc.pid if _helper is not None and _helper.alive() else None


class Drawing:
    """``preview.png`` of ``parts`` being drawn by the helper; :meth:`join` waits for it and
    returns the cache warnings, or raises what drawing raised. Wherever the helper cannot
    draw (busy with another thread's drawing, gone, never started) the picture is drawn in
    this process at :meth:`join`."""

    def __init__(self, parts: dict, params, path: Path, title: str, cache_dir: Path | None = None):
        self._args = (tiles_of(parts, params), Path(path), title, Path(cache_dir or default_cache_dir()))
        self._helper: _Helper | None = None
        h = _get()
        if h is None or not h.busy.acquire(blocking=False):
            return
        try:
            pickle.dump(self._args, h.send, protocol=pickle.HIGHEST_PROTOCOL)
            h.send.flush()
            self._helper = h
        except BaseException as e:  # half a request may be in the pipe: that helper is done
            h.busy.release()
            _drop(h)
            if not isinstance(e, OSError | ValueError):
                raise

    def _answer(self) -> tuple[bool | None, object]:
        """The helper's answer; (None, None) if it died first. Always frees the helper."""
        h, self._helper = self._helper, None
        try:
            ok, value = pickle.load(h.recv)
        except BaseException as e:  # died, or a Ctrl-C while waiting: its answer is lost, so is it
            h.busy.release()
            _drop(h, crashed_means_failed=isinstance(e, Exception))
            if not isinstance(e, Exception):
                raise
            return None, None
        h.busy.release()
        return ok, value

    def join(self) -> list[str]:
        if self._helper is None:
            return draw_tiles(*self._args)
        ok, value = self._answer()
        if ok is None:  # the helper died while drawing: once more, here
            return draw_tiles(*self._args)
        if not ok:
            raise value
        return value

    def abandon(self) -> None:
        """The build failed: make sure the helper no longer writes into its folder (wait for
        its answer, or stop it)."""
        if self._helper is not None:
            with contextlib.suppress(Exception):
                self._answer()


def _serve(req_fd: int, res_fd: int) -> None:
    """The helper's loop: draw every request, answer (True, warnings) or (False, error)."""
    from dashcad.export.coacd_worker import die_with_parent
    from dashcad.mujoco_env import load_mujoco
    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(Exception):  # no OpenGL: the first drawing says so, in the build's words
        load_mujoco()
    with os.fdopen(req_fd, "rb") as req, os.fdopen(res_fd, "wb") as res:
        while True:
            try:
                args = pickle.load(req)
            except EOFError:  # the dashcad process is done: leave without the interpreter's teardown
                os._exit(0)
            try:
                answer = (True, draw_tiles(*args))
            except Exception as e:  # noqa: BLE001 - sent to the build, which raises it
                if not isinstance(e, DashcadError):  # a bug: keep where it happened
                    e.add_note(traceback.format_exc())
                answer = (False, e)
            try:
                data = pickle.dumps(answer, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception as e:  # noqa: BLE001 - an error that does not pickle: its words do
                data = pickle.dumps((False, MachineError(f"drawing preview.png failed: {type(e).__name__}: {e}")))
            res.write(data)
            res.flush()


if __name__ == "__main__":
    _serve(int(sys.argv[1]), int(sys.argv[2]))
