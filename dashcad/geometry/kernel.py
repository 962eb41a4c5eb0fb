"""The geometry kernel runs on one thread, so the same parameters give the same bytes.

manifold3d runs some of its steps in parallel (oneTBB, statically linked). With more than
one thread, the order of equal keys in its parallel sorts depends on the schedule, and a
flat face can come out triangulated along another diagonal: the same vertices, other
triangles, other bytes (seen about once in a thousand builds, in the sweep byte-identity
test). oneTBB fixes its thread count when it first runs, from the CPUs the process may use,
so :func:`serial` lets the process use one CPU for the kernel's first operation and then
gives the others back: the kernel stays on one thread, everything else (MuJoCo, CoACD's
subprocesses, the worker pool) is untouched. A single-threaded kernel costs about 5 % on a
v7 build; a sweep runs one build per core anyway.

It must run before any other manifold3d operation in the process, which is why the package
calls it on import. If something else used manifold3d first, the kernel keeps the thread
count it chose then.
"""

from __future__ import annotations

import contextlib
import os

_STATE: dict[str, int] = {}  # "done" once the kernel has started


def serial() -> None:
    """Fix the kernel to one thread (once per process; a no-op where CPU affinity cannot
    be set, e.g. macOS or a sandbox that forbids it, whose builds then are not guaranteed
    byte-identical). Both the calling thread and the process's main thread are pinned
    while the kernel starts, so an import from another thread works too."""
    if _STATE or not hasattr(os, "sched_setaffinity"):
        return
    _STATE["done"] = 1
    from manifold3d import Manifold
    threads = sorted({0, os.getpid()})
    try:
        saved = {t: os.sched_getaffinity(t) for t in threads}
        for t, cpus in saved.items():
            os.sched_setaffinity(t, {min(cpus)})
    except OSError:
        return
    try:
        cube = Manifold.cube((1.0, 1.0, 1.0))
        (cube - cube.translate((0.5, 0.5, 0.5))).num_tri()
    finally:
        for t, cpus in saved.items():
            with contextlib.suppress(OSError):  # nothing better to do: it stays on one CPU
                os.sched_setaffinity(t, cpus)

