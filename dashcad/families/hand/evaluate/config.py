"""The benchmark's definition: templates/hand-benchmark.yaml, validated into frozen data
(every problem reported together, with its file and line)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, replace
from pathlib import Path

from dashcad.errors import MISSING, ParamsError, Problem
from dashcad.params.resolve import shipped, shown_path
from dashcad.params.schema import Ctx, build, fld, to_plain
from dashcad.params.yamlio import load_yaml

DEFAULT_FILE = shipped("templates") / "hand-benchmark.yaml"
OBJECT_NAMES = ("barbell", "board", "cross3d", "pen", "ring", "sphere")  # thesis §7.5.1, in Table 7.4's order below
TABLE_ORDER = ("barbell", "board", "pen", "ring", "cross3d", "sphere")  # the rows of Table 7.4


@dataclass(frozen=True)
class Barbell:
    bar_diameter_mm: float = fld(unit="mm", gt=0)
    bar_length_mm: float = fld(unit="mm", gt=0)
    weight_diameter_mm: float = fld(unit="mm", gt=0)
    weight_length_mm: float = fld(unit="mm", gt=0)


@dataclass(frozen=True)
class Board:
    size_mm: tuple[float, float, float] = fld(unit="mm")


@dataclass(frozen=True)
class Cross3d:
    arm_length_mm: float = fld(unit="mm", gt=0)
    arm_width_mm: float = fld(unit="mm", gt=0)


@dataclass(frozen=True)
class Pen:
    diameter_mm: float = fld(unit="mm", gt=0)
    length_mm: float = fld(unit="mm", gt=0)


@dataclass(frozen=True)
class Ring:
    diameter_mm: float = fld(unit="mm", gt=0)
    tube_diameter_mm: float = fld(unit="mm", gt=0)
    segments: int = fld(min=6, max=64)


@dataclass(frozen=True)
class Sphere:
    diameter_mm: float = fld(unit="mm", gt=0)


@dataclass(frozen=True)
class Objects:
    scales: list[float] = fld(doc="uniform scales of every object")
    density_g_cm3: float = fld(unit="g/cm3", gt=0)
    friction: tuple[float, float, float] = fld(doc="sliding, torsional, rolling")
    barbell: Barbell = fld()
    board: Board = fld()
    cross3d: Cross3d = fld()
    pen: Pen = fld()
    ring: Ring = fld()
    sphere: Sphere = fld()


@dataclass(frozen=True)
class Table:
    size_mm: tuple[float, float, float] = fld(unit="mm")
    friction: float = fld(gt=0)


@dataclass(frozen=True)
class Task:
    timestep_s: float = fld(unit="s", min=0, max=0.01)
    settle_s: float = fld(unit="s", min=0)
    approach_mm: float = fld(unit="mm", min=0)
    approach_s: float = fld(unit="s", gt=0)
    close_s: float = fld(unit="s", gt=0)
    squeeze_s: float = fld(unit="s", min=0)
    lift_mm: float = fld(unit="mm", gt=0)
    lift_s: float = fld(unit="s", gt=0)
    hold_s: float = fld(unit="s", min=0)
    tolerance_mm: float = fld(unit="mm", gt=0)
    tolerance_deg: float = fld(unit="deg", gt=0, max=180)
    drop_mm: float = fld(unit="mm", gt=0)
    table_clearance_mm: float = fld(unit="mm", min=0)


@dataclass(frozen=True)
class Force:
    max_n: float = fld(unit="N", gt=0)
    levels: int = fld(min=2, max=101)
    trials: int = fld(min=1, max=4096)


@dataclass(frozen=True)
class Search:
    candidates: int = fld(min=1, max=64)
    seed: int = fld(min=0)
    yaw_deg: list[float] = fld(unit="deg")
    yaw_jitter_deg: float = fld(unit="deg", min=0, max=90)
    tilt_deg: tuple[float, float] = fld(unit="deg")
    preshape: tuple[float, float] = fld()
    offset_mm: tuple[float, float, float] = fld(unit="mm")
    probe_forces_n: list[float] = fld(unit="N")
    probe_directions: int = fld(min=1, max=6)


FINGERS = ("th", "if", "mf", "rf")


@dataclass(frozen=True)
class Synergy:
    """Joint targets of the closing digits (deg; a joint whose range ends sooner stops at
    its limit), the same posture asked of every design, as a teleoperator's glove asks."""

    fingers: list[str] = fld(doc="th, if, mf, rf")
    mcp_fwd_deg: float = fld(unit="deg", min=0, max=180)
    pip_deg: float = fld(unit="deg", min=0, max=180)
    dip_deg: float = fld(unit="deg", min=0, max=180)
    mcp_side_deg: float = fld(0.0, unit="deg", min=-90, max=90)


@dataclass(frozen=True)
class Benchmark:
    schema_version: int = fld(min=1, max=1)
    objects: Objects = fld()
    table: Table = fld()
    task: Task = fld()
    force: Force = fld()
    search: Search = fld()
    synergies: dict[str, Synergy] = fld()

    @property
    def key(self) -> str:
        """A hash of everything that defines the benchmark (part of every cache key)."""
        blob = json.dumps(to_plain(self), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    @property
    def grasp_key(self) -> str:
        """A hash of what the episodes depend on: everything but how many force levels and
        trials are scored (those name the evaluation's own results)."""
        plain = to_plain(self)
        plain["force"] = {"max_n": self.force.max_n}
        return hashlib.sha256(json.dumps(plain, sort_keys=True, separators=(",", ":")).encode()).hexdigest()

    def with_force(self, levels: int | None = None, trials: int | None = None) -> Benchmark:
        f = self.force
        return replace(self, force=replace(f, levels=levels or f.levels, trials=trials or f.trials))


def load_benchmark(path: str | Path | None = None) -> Benchmark:
    """The benchmark definition (the template by default); ParamsError lists every problem."""
    path = Path(path) if path else DEFAULT_FILE
    shown = shown_path(path)
    data, lines, problems = load_yaml(path, shown)
    if problems:
        raise ParamsError(problems)
    ctx = Ctx({k: (shown, v) for k, v in lines.items()}, shown)
    bench = build(Benchmark, data, (), ctx)
    if bench is not MISSING:
        check(bench, ctx)
    if ctx.problems or bench is MISSING:
        raise ParamsError(ctx.problems or [Problem(shown, "", MISSING, "could not read the benchmark", "see above")])
    return bench


def check(b: Benchmark, ctx: Ctx) -> None:
    """Cross-field rules."""
    if any(s <= 0 for s in b.objects.scales):
        ctx.problem(("objects", "scales"), list(b.objects.scales), "scales must be positive",
                    "use e.g. [0.75, 1.0, 1.25]")
    if any(not 0 <= f <= 10 for f in b.objects.friction) or b.objects.friction[0] <= 0:
        ctx.problem(("objects", "friction"), list(b.objects.friction), "friction must be in (0, 10]",
                    "use e.g. [1.0, 0.005, 0.0001]")
    r = b.objects.ring
    if r.tube_diameter_mm >= r.diameter_mm:
        ctx.problem(("objects", "ring", "tube_diameter_mm"), r.tube_diameter_mm,
                    "the tube must be thinner than the ring's diameter", f"use less than {r.diameter_mm} mm")
    if b.objects.cross3d.arm_width_mm >= b.objects.cross3d.arm_length_mm:
        ctx.problem(("objects", "cross3d", "arm_width_mm"), b.objects.cross3d.arm_width_mm,
                    "the arms must be longer than they are wide", "make arm_width_mm smaller than arm_length_mm")
    if b.task.drop_mm <= b.task.tolerance_mm:
        ctx.problem(("task", "drop_mm"), b.task.drop_mm, "a drop must be farther than the slip tolerance",
                    f"use more than {b.task.tolerance_mm} mm")
    lo, hi = b.search.preshape
    if not 0 <= lo <= hi <= 1:
        ctx.problem(("search", "preshape"), [lo, hi], "must be a range within [0, 1]", "use e.g. [0.15, 0.55]")
    if b.search.tilt_deg[0] > b.search.tilt_deg[1] or any(abs(t) > 80 for t in b.search.tilt_deg):
        ctx.problem(("search", "tilt_deg"), list(b.search.tilt_deg), "must be a range [low, high] within +-80 deg",
                    "use e.g. [-25, 25]")
    if not b.synergies:
        ctx.problem(("synergies",), {}, "the search needs at least one synergy", "add one (see the template)")
    for name, s in b.synergies.items():
        bad = [f for f in s.fingers if f not in FINGERS]
        if bad:
            ctx.problem(("synergies", name, "fingers"), list(s.fingers), f"unknown digit {', '.join(bad)}",
                        f"use {', '.join(FINGERS)}")
        elif "th" not in s.fingers or len(s.fingers) < 2:
            ctx.problem(("synergies", name, "fingers"), list(s.fingers), "a grasp needs the thumb and a finger",
                        "list th and at least one of if, mf, rf")
    if any(f < 0 for f in b.search.probe_forces_n):
        ctx.problem(("search", "probe_forces_n"), list(b.search.probe_forces_n), "forces must be >= 0",
                    "use e.g. [0.5, 1.0]")
