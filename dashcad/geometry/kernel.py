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
import functools
import os


@functools.cache  # once per process
def serial() -> None:
    """Fix the kernel to one thread (once per process; a no-op where CPU affinity cannot
    be set, e.g. macOS or a sandbox that forbids it, whose builds then are not guaranteed
    byte-identical). Both the calling thread and the process's main thread are pinned
    while the kernel starts, so an import from another thread works too."""
    if not hasattr(os, "sched_setaffinity"):
        return
    from manifold3d import Manifold
    try:
        saved = {t: os.sched_getaffinity(t) for t in sorted({0, os.getpid()})}
    except OSError:
        return
    try:
        for t, cpus in saved.items():
            os.sched_setaffinity(t, {min(cpus)})
        cube = Manifold.cube((1.0, 1.0, 1.0))
        (cube - cube.translate((0.5, 0.5, 0.5))).num_tri()
    except OSError:
        pass  # affinity forbidden: the kernel picks its own thread count
    finally:  # whatever was pinned gets its CPUs back
        for t, cpus in saved.items():
            with contextlib.suppress(OSError):
                os.sched_setaffinity(t, cpus)

