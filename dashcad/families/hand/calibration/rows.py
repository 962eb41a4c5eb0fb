"""Calibration rows of the hand, their units and their validation.

Joint angles come normalised (the thesis's [0, 1]), in degrees or in radians; a joint
range (lo, hi) from the model normalises them: q_n = (q - lo) / (hi - lo). Motor angles
come normalised, in degrees or radians from the normalised-0 position (m_n = theta /
span, span the motor travel for normalised 1, from the model), or as Dynamixel ticks
(tick = zero_tick + direction * theta * ticks_per_rev / (2 pi)).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from dashcad.calibration.data import CalibrationDataError, DataProblem, Table, columns, range_problems, to_csv
from dashcad.families.hand.calibration.weights import JOINTS, MOTORS, POOLED

COLUMNS = ("finger",) + JOINTS + MOTORS
INPUT_COLUMNS = ("finger",) + JOINTS
JOINT_UNITS = ("norm", "deg", "rad")
MOTOR_UNITS = ("norm", "deg", "rad", "ticks")
UNITS = ("norm", "deg", "rad", "ticks")  # --units: ticks = motors in ticks, joints in degrees
TOL = 1e-9  # slack on range checks (values computed in floating point)


def split_units(units: str, joint_units: str | None = None) -> tuple[str, str]:
    """(joint unit, motor unit) of ``--units`` (and an explicit joint unit)."""
    if units not in UNITS:
        raise ValueError(f"units must be one of {', '.join(UNITS)}, got {units!r}")
    joints = "deg" if units == "ticks" else units
    return joint_units or joints, units


@dataclass(frozen=True)
class MotorDrive:
    """How normalised motor angles become servo goal positions, per motor 0..2: theta =
    m_n * span_rad, tick = zero_tick + direction * theta * ticks_per_rev / (2 pi)."""

    span_rad: tuple[float, float, float]
    zero_tick: tuple[float, float, float] = (0.0, 0.0, 0.0)
    direction: tuple[int, int, int] = (1, 1, 1)
    ticks_per_rev: int = 4096
    tick_limits: tuple[int, int] = (0, 4095)

    def __post_init__(self):
        if len(self.span_rad) != 3 or any(not s > 0 for s in self.span_rad):
            raise ValueError(f"span_rad must be 3 positive motor travels, got {self.span_rad}")
        if any(d not in (1, -1) for d in self.direction):
            raise ValueError(f"direction must be +1 or -1 per motor, got {self.direction}")

    @property
    def ticks_per_rad(self) -> float:
        return self.ticks_per_rev / (2 * math.pi)

    def ticks(self, m_norm: np.ndarray) -> np.ndarray:
        """Real-valued ticks for normalised motor angles (n, 3), neither rounded nor clamped."""
        m = np.asarray(m_norm, dtype=float)
        return np.asarray(self.zero_tick) + np.asarray(self.direction) * m * np.asarray(self.span_rad) \
            * self.ticks_per_rad

    def from_ticks(self, ticks: np.ndarray) -> np.ndarray:
        t = np.asarray(ticks, dtype=float)
        return (t - np.asarray(self.zero_tick)) * np.asarray(self.direction) / self.ticks_per_rad \
            / np.asarray(self.span_rad)

    def from_angle(self, values: np.ndarray, unit: str) -> np.ndarray:
        """Motor angles (deg or rad from normalised 0) -> normalised."""
        rad = np.radians(values) if unit == "deg" else np.asarray(values, dtype=float)
        return rad / np.asarray(self.span_rad)


DriveLike = MotorDrive | Mapping[str, MotorDrive]


def drive_for(drive: DriveLike, finger: str) -> MotorDrive:
    if isinstance(drive, MotorDrive):
        return drive
    return drive[finger] if finger in drive else drive[POOLED]


@dataclass(frozen=True)
class HandRows:
    """Calibration rows, normalised. ``line`` is each row's line in its file (to name rows in
    messages after subsetting); ``motors`` is None for input-only rows."""

    finger: np.ndarray  # (n,) str
    joints: np.ndarray  # (n, 4) in JOINTS order
    motors: np.ndarray | None = None  # (n, 3) in MOTORS order
    line: np.ndarray = field(default=None)  # (n,) int

    def __post_init__(self):
        n = len(self.joints)
        object.__setattr__(self, "finger", np.asarray(self.finger, dtype=str).reshape(n))
        object.__setattr__(self, "joints", np.asarray(self.joints, dtype=float).reshape(n, 4))
        if self.motors is not None:
            object.__setattr__(self, "motors", np.asarray(self.motors, dtype=float).reshape(n, 3))
        line = np.arange(2, n + 2) if self.line is None else np.asarray(self.line, dtype=int).reshape(n)
        object.__setattr__(self, "line", line)

    def __len__(self) -> int:
        return len(self.joints)

    @property
    def fingers(self) -> tuple[str, ...]:
        """Fingers in order of first appearance."""
        return tuple(dict.fromkeys(self.finger.tolist()))

    def subset(self, mask) -> HandRows:
        return HandRows(self.finger[mask], self.joints[mask],
                        None if self.motors is None else self.motors[mask], self.line[mask])

    @staticmethod
    def concat(parts: Sequence[HandRows]) -> HandRows:
        motors = None if any(p.motors is None for p in parts) else np.vstack([p.motors for p in parts])
        fingers = np.concatenate([p.finger for p in parts])
        return HandRows(fingers, np.vstack([p.joints for p in parts]), motors)

    def to_csv(self, digits: int = 9) -> str:
        """CSV text with the thesis's columns, normalised."""
        vals = self.joints if self.motors is None else np.hstack([self.joints, self.motors])
        cols = INPUT_COLUMNS if self.motors is None else COLUMNS
        return to_csv(cols, ([f, *map(float, v)] for f, v in zip(self.finger, vals, strict=True)), digits)


def normalise_joints(values: np.ndarray, unit: str, ranges: Mapping[str, tuple[float, float]] | None = None
                     ) -> np.ndarray:
    """Joint angles (n, 4) in ``unit`` -> normalised; ``ranges`` (lo, hi) per joint in that unit."""
    if unit == "norm":
        return np.array(values, dtype=float)
    lo, hi = range_arrays(ranges)
    return (np.asarray(values, dtype=float) - lo) / (hi - lo)


def denormalise_joints(values: np.ndarray, unit: str, ranges: Mapping[str, tuple[float, float]] | None = None
                       ) -> np.ndarray:
    if unit == "norm":
        return np.array(values, dtype=float)
    lo, hi = range_arrays(ranges)
    return lo + np.asarray(values, dtype=float) * (hi - lo)


def range_arrays(ranges: Mapping[str, tuple[float, float]] | None) -> tuple[np.ndarray, np.ndarray]:
    if ranges is None or any(j not in ranges for j in JOINTS):
        raise ValueError("joint ranges for mcp_side, mcp_fwd, pip and dip are needed to normalise angles")
    lo = np.array([float(ranges[j][0]) for j in JOINTS])
    hi = np.array([float(ranges[j][1]) for j in JOINTS])
    if np.any(hi <= lo):
        raise ValueError(f"joint ranges must have hi > lo: {dict(ranges)}")
    return lo, hi


def ranges_in(ranges_deg: Mapping[str, tuple[float, float]], unit: str) -> dict[str, tuple[float, float]]:
    """Joint ranges in deg, rad or norm ([0, 1])."""
    if unit == "norm":
        return {j: (0.0, 1.0) for j in JOINTS}
    f = math.radians if unit == "rad" else float
    return {j: (f(ranges_deg[j][0]), f(ranges_deg[j][1])) for j in JOINTS}


def rows_from_table(table: Table, *, with_motors: bool = True, joint_units: str = "norm", motor_units: str = "norm",
                    ranges_deg: Mapping[str, tuple[float, float]] | None = None, drive: DriveLike | None = None,
                    fingers: Sequence[str] | None = None) -> HandRows:
    """Validate and normalise a table with the columns ``finger,mcp_side,mcp_fwd,pip,dip
    [,motor0,motor1,motor2]``; raise CalibrationDataError naming every bad line and column."""
    if joint_units not in JOINT_UNITS or motor_units not in MOTOR_UNITS:
        raise ValueError(f"units: joints {joint_units!r}, motors {motor_units!r}")
    problems: list[DataProblem] = []  # the cells' and the ranges', reported together
    cols = columns(table, JOINTS + (MOTORS if with_motors else ()), ("finger",), finger_check(fingers), problems)
    finger, V, lines = np.array(cols.text["finger"], dtype=str), cols.numbers, cols.lines
    ranges = ranges_in(ranges_deg or {}, joint_units)
    J = normalise_joints(V[:, :4], joint_units, ranges)
    for k, j in enumerate(JOINTS):
        lo, hi = ranges[j]
        what = "[0, 1]" if joint_units == "norm" else f"{j}'s range [{lo:.4g}, {hi:.4g}] {joint_units} (the model's)"
        problems += range_problems(J[:, k:k + 1], lines, (j,), 0.0, 1.0, what, TOL, V[:, k:k + 1])
    M = None
    unknown_finger = any("finger" in pr.columns for pr in problems)
    if with_motors and (motor_units == "norm" or not unknown_finger):  # ticks and angles need each row's finger
        M, more = _motors(V[:, 4:7], finger, lines, motor_units, drive)
        problems += more
    if problems:
        raise CalibrationDataError(problems, table.label)
    return HandRows(finger, J, M, lines)


def finger_check(fingers: Sequence[str] | None):
    """The finger column's check, for ``calibration.data.columns``."""
    return lambda text, lines: finger_problems(np.array(text["finger"], dtype=str), lines, fingers)


def finger_problems(finger: np.ndarray, lines: np.ndarray, fingers: Sequence[str] | None) -> list[DataProblem]:
    bad: dict[str, list[int]] = {}
    for f, line in zip(finger, lines, strict=True):
        if f == "" or (fingers is not None and f not in fingers):
            bad.setdefault(f or "(empty)", []).append(int(line))
    allowed = f" (the fingers are {', '.join(fingers)})" if fingers is not None else ""
    return [DataProblem(f"'{f}' is not a finger of the design{allowed}", rows=tuple(r), columns=("finger",))
            for f, r in bad.items()]


def _motors(raw: np.ndarray, finger: np.ndarray, lines: np.ndarray, unit: str, drive: DriveLike | None
            ) -> tuple[np.ndarray, list[DataProblem]]:
    """Motor readings -> normalised, and their range problems (ticks first against the
    servos' tick range)."""
    if unit == "norm":
        M = raw.copy()
    else:
        if drive is None:
            raise ValueError(f"a MotorDrive is needed to read motor angles in {unit}")
        M = np.empty_like(raw)
        for f in dict.fromkeys(finger.tolist()):
            sel = finger == f
            d = drive_for(drive, f)
            M[sel] = d.from_ticks(raw[sel]) if unit == "ticks" else d.from_angle(raw[sel], unit)
    problems: list[DataProblem] = []
    for k, c in enumerate(MOTORS):
        if unit == "ticks":
            lim = np.array([drive_for(drive, f).tick_limits for f in finger], dtype=float)
            more = range_problems(raw[:, k:k + 1], lines, (c,), lim[:, :1], lim[:, 1:],
                                  f"the servos' tick range [{lim[0, 0]:g}, {lim[0, 1]:g}]", 0.0)
            if more:
                problems += more
                continue
        what = "[0, 1]" if unit == "norm" else f"[0, 1] once normalised from {unit} (the motor's travel)"
        problems += range_problems(M[:, k:k + 1], lines, (c,), 0.0, 1.0, what, TOL, raw[:, k:k + 1])
    return M, problems

