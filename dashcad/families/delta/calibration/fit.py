"""Geometric calibration of the prismatic delta from tracked rows h1, h2, h3, x, y, z.

Fitted: L, s_b - s_p (s_p held at its nominal value by default: positions cannot tell s_b
from s_p), k and one offset per actuator (the true carriage height is the commanded one
plus its offset: homing error), with scipy's bounded nonlinear least squares (trust region
reflective) from the nominal geometry. With the positions in the delta's base frame the
common-mode offset is identifiable (it moves the platform along z); data that never move
the platform sideways leave k undetermined, which ``calibrate`` reports by name.

Residual (``residual=``): ``"task"`` (default) is the closed-form IK residual mapped to
task space by the local FK Jacobian, J_ik^-1 (ik(x) - h - o): to first order the FK
position error, so it weighs the tracker's isotropic noise correctly and cannot fail to
converge the way an FK solve can. ``"fk"`` is that position error exactly (a Newton FK per
row and evaluation; slower). ``"ik"`` is the raw actuator-space residual (cheapest, but it
weighs rows by how the IK stretches the noise).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from dashcad.calibration.data import CalibrationDataError, DataProblem, Table, columns, range_problems, to_csv
from dashcad.families.delta.calibration.vkin import SQRT3, fk, fk_params, ik_legs

COLUMNS = ("h1", "h2", "h3", "x", "y", "z")
FITTED = ("L", "s_b-s_p", "k", "o1", "o2", "o3")


@dataclass(frozen=True)
class DeltaRows:
    H: np.ndarray  # (n, 3) commanded actuator positions, mm
    X: np.ndarray  # (n, 3) tracked platform positions in the delta's base frame, mm
    line: np.ndarray = None  # (n,) each row's line in its file

    def __post_init__(self):
        object.__setattr__(self, "H", np.atleast_2d(np.asarray(self.H, dtype=float)))
        object.__setattr__(self, "X", np.atleast_2d(np.asarray(self.X, dtype=float)))
        if self.line is None:
            object.__setattr__(self, "line", np.arange(2, len(self.H) + 2))

    def __len__(self) -> int:
        return len(self.H)

    def subset(self, idx) -> DeltaRows:
        return DeltaRows(self.H[idx], self.X[idx], self.line[idx])

    def to_csv(self, digits: int = 9) -> str:
        return to_csv(COLUMNS, ([float(v) for v in (*h, *x)] for h, x in zip(self.H, self.X, strict=True)), digits)


def rows_from_table(table: Table, delta=None) -> DeltaRows:
    """Validate rows h1,h2,h3,x,y,z (mm); with ``delta``, commanded positions outside its
    usable travel [h_min, h_max] are problems too."""
    problems: list = []  # the cells' and the travel's, reported together
    cols = columns(table, COLUMNS, collect=problems)
    V = cols.numbers
    if delta is not None:
        problems += range_problems(V[:, :3], cols.lines, COLUMNS[:3], delta.h_min, delta.h_max,
                                   f"the usable travel [{delta.h_min:g}, {delta.h_max:g}] mm", 1e-6)
    if problems:
        raise CalibrationDataError(problems, table.label)
    return DeltaRows(V[:, :3], V[:, 3:], cols.lines)


@dataclass(frozen=True)
class DeltaFit:
    """A calibrated delta. ``delta`` is the nominal object with L, s_b, s_p, k replaced;
    ``offsets`` (mm) are added to commanded positions (true = commanded + offsets).
    ``values``/``std`` hold every parameter (L, s_b, s_p, k, s_b-s_p, o1..o3); the held one
    has std 0 (fixed, not estimated)."""

    delta: object
    offsets: np.ndarray
    values: dict[str, float]
    std: dict[str, float]
    cov: np.ndarray  # over FITTED
    held: str
    residual: str
    rms_mm: float  # training residual rms (task mm for task/fk, actuator mm for ik)
    nfev: int
    time_s: float
    cond: float  # of the column-scaled Jacobian at the solution
    n: int


def _unpack(x, nominal, hold):
    L, ds, k = x[0], x[1], x[2]
    if hold == "s_p":
        sp = float(nominal.s_p)
        sb = sp + ds
    else:
        sb = float(nominal.s_b)
        sp = sb - ds
    return L, sb, sp, k, np.asarray(x[3:6])


def _residual_fn(rows: DeltaRows, kind: str):
    H, X = rows.H, rows.X

    def f(x):
        L, ds, k = x[0], x[1], x[2]
        off = x[3:6]
        D = ds / SQRT3
        if kind == "fk":
            P, ok = fk_params(L, D, k, H + off)
            r = np.where(ok[:, None], P - X, 1e3)  # no solution: a large, flat penalty
            return r.ravel()
        h, J, _, _ = ik_legs(L, D, k, X)
        r = h - (H + off)
        if kind == "ik":
            return r.ravel()
        return np.linalg.solve(J, r[:, :, None])[:, :, 0].ravel()

    return f


def _jac_fd(f, x, scale):
    f0 = f(x)
    Jm = np.empty((len(f0), len(x)))
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = 1e-6 * scale[j]
        Jm[:, j] = (f(x + e) - f(x - e)) / (2 * e[j])
    return Jm


MIN_SPREAD_MM = 1.0  # rms spread of the commands along their least-moved direction


def _command_spread(H: np.ndarray) -> list[DataProblem]:
    """The commanded positions must move the actuators independently: the rows' spread
    along every direction of (h1, h2, h3) at least MIN_SPREAD_MM (rms)."""
    sv = np.linalg.svd(H - H.mean(axis=0), compute_uv=False) / math.sqrt(max(len(H), 1))
    free = int(np.sum(sv >= MIN_SPREAD_MM))
    if free == 3:
        return []
    how = "never move" if free == 0 else f"move along only {free} independent direction{'s' if free > 1 else ''}"
    return [DataProblem(f"the actuators {how} (rms spread {', '.join(f'{x:.2g}' for x in sv)} mm; each needs "
                        f"{MIN_SPREAD_MM:g} mm or more): move each actuator on its own across the travel",
                        columns=("h1", "h2", "h3"))]


def _identifiability(Jm: np.ndarray, max_cond: float) -> list[DataProblem]:
    norms = np.linalg.norm(Jm, axis=0)
    dead = [FITTED[j] for j in range(Jm.shape[1]) if norms[j] < 1e-9 * max(norms.max(), 1e-300)]
    if dead:
        return [DataProblem(f"the data do not depend on {', '.join(dead)} (move the platform off the axis and "
                            f"through the workspace)", columns=COLUMNS)]
    Js = Jm / norms
    _, sv, vt = np.linalg.svd(Js, full_matrices=False)
    cond = sv[0] / sv[-1] if sv[-1] > 0 else math.inf
    if cond <= max_cond:
        return []
    v = vt[-1]
    names = [FITTED[j] for j in range(len(v)) if abs(v[j]) > 0.2 * np.max(np.abs(v))]
    return [DataProblem(f"the data cannot tell {', '.join(names)} apart (condition number {cond:.3g}); move the "
                        f"actuators independently, off the axis and across the travel", columns=COLUMNS)]


def calibrate(nominal, rows: DeltaRows, *, residual: str = "task", hold: str = "s_p", bounds_mm: float = 10.0,
              x0=None, max_cond: float = 1e8, source: str = "the delta data") -> DeltaFit:
    """Fit L, s_b - s_p, k and three actuator offsets to tracked rows with scipy's bounded
    least squares (trust region reflective), starting from the nominal geometry and zero
    offsets; every length within +-bounds_mm of nominal (k >= 0, L > 2k).
    Covariance = s^2 (J^T J)^-1 at the solution, s^2 = 2 cost / (m - p)."""
    if residual not in ("task", "fk", "ik"):
        raise ValueError(f"residual must be task, fk or ik, got {residual!r}")
    if hold not in ("s_p", "s_b"):
        raise ValueError(f"hold must be s_p or s_b, got {hold!r}")
    n = len(rows)
    if n * 3 < len(FITTED) + 1 or n < len(FITTED):
        raise CalibrationDataError([DataProblem(f"{n} rows for the {len(FITTED)} parameters {', '.join(FITTED)} "
                                                f"(at least {len(FITTED)} rows; hundreds for 0.2 mm)")], source)
    start = np.array([nominal.L, nominal.s_b - nominal.s_p, nominal.k, 0.0, 0.0, 0.0], dtype=float)
    x0 = start if x0 is None else np.asarray(x0, dtype=float)
    lo = start - bounds_mm
    hi = start + bounds_mm
    lo[2] = max(0.0, lo[2])
    hi[2] = min(hi[2], (start[0] - bounds_mm) / 2 - 1.0)
    f = _residual_fn(rows, residual)
    scale = np.array([10.0, 10.0, 1.0, 1.0, 1.0, 1.0])
    fi = residual if residual != "fk" else "task"  # identifiability: the cheap residual has the same null space
    problems = _command_spread(rows.H) or _identifiability(_jac_fd(_residual_fn(rows, fi), x0, scale), max_cond)
    if problems:
        raise CalibrationDataError(problems, source)
    t0 = time.perf_counter()
    from scipy.optimize import least_squares  # scipy costs ~1 s to import; only fits need it
    sol = least_squares(f, x0, bounds=(lo, hi), method="trf", x_scale="jac", jac="3-point" if residual != "fk"
                        else "2-point", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200)
    dt = time.perf_counter() - t0
    x = sol.x
    m, p = len(sol.fun), len(x)
    s2 = 2 * sol.cost / (m - p)
    Jm = sol.jac
    norms = np.linalg.norm(Jm, axis=0)
    svs = np.linalg.svd(Jm / norms, compute_uv=False)
    cov = s2 * np.linalg.pinv(Jm.T @ Jm)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    L, sb, sp, k, off = _unpack(x, nominal, hold)
    values = {"L": L, "s_b": sb, "s_p": sp, "k": k, "s_b-s_p": x[1], "o1": off[0], "o2": off[1], "o3": off[2]}
    std = {"L": sd[0], "s_b": sd[1] if hold == "s_p" else 0.0, "s_p": sd[1] if hold == "s_b" else 0.0,
           "k": sd[2], "s_b-s_p": sd[1], "o1": sd[3], "o2": sd[4], "o3": sd[5]}
    cal = dataclasses.replace(nominal, L=float(L), s_b=float(sb), s_p=float(sp), k=float(k))
    return DeltaFit(cal, off.copy(), {k_: float(v) for k_, v in values.items()},
                    {k_: float(v) for k_, v in std.items()}, cov, hold, residual,
                    float(math.sqrt(2 * sol.cost / (m / 3)) if residual != "ik" else math.sqrt(2 * sol.cost / m)),
                    int(sol.nfev), dt, float(svs[0] / svs[-1]), n)


def position_errors(delta, offsets, rows: DeltaRows) -> np.ndarray:
    """|predicted - tracked| per row (mm): the position error of a model (FK of the
    commanded positions); NaN where the model has no platform position for them."""
    P, ok = fk(delta, rows.H, offsets)
    e = np.linalg.norm(P - rows.X, axis=1)
    return np.where(ok, e, np.nan)


@dataclass(frozen=True)
class HeldOut:
    """k-fold held-out position errors (mm), before (nominal geometry, no offsets) and
    after calibration, pooled over every fold's held-out rows."""

    folds: int
    before_mean: float
    before_rms: float
    before_max: float
    after_mean: float
    after_rms: float
    after_max: float
    before_unsolved: int  # rows the nominal model has no position for
    after_unsolved: int

    @property
    def improvement(self) -> float:
        return self.before_rms / self.after_rms


def kfold(nominal, rows: DeltaRows, folds: int = 5, seed: int = 0, **fit_kw) -> HeldOut:
    """Held-out errors: each fold calibrated on the others and measured on itself."""
    if len(rows) < 2 * folds:
        raise CalibrationDataError([DataProblem(f"{len(rows)} rows for {folds}-fold validation (at least "
                                                f"{2 * folds})")], fit_kw.get("source", "the delta data"))
    perm = np.random.default_rng(seed).permutation(len(rows))
    parts = np.array_split(perm, folds)
    before, after = [], []
    for i in range(folds):
        test = parts[i]
        train = np.concatenate([parts[j] for j in range(folds) if j != i])
        cal = calibrate(nominal, rows.subset(train), **fit_kw)
        before.append(position_errors(nominal, None, rows.subset(test)))
        after.append(position_errors(cal.delta, cal.offsets, rows.subset(test)))
    b, a = np.concatenate(before), np.concatenate(after)

    def stats(e):
        g = e[np.isfinite(e)]
        return float(g.mean()), float(np.sqrt(np.mean(g * g))), float(g.max()), int(np.sum(~np.isfinite(e)))

    bm, br, bx, bu = stats(b)
    am, ar, ax, au = stats(a)
    return HeldOut(folds, bm, br, bx, am, ar, ax, bu, au)
