"""Named poses of the hand, found by the model rather than typed in.

Each pose is a state the cables can hold: every finger's joints are the quasi-static
equilibrium of its flexures under a set of cable tensions (one signed tension on the
lateral pair, two pulls), ``q_j = clip(sum_i arm_ij t_i / k_j, range_j)`` (a joint at its
hard stop takes the rest of the torque), and the motor command that holds it winds each
pulling cable to taut at q plus its servo's deflection under the tension, ``t r / kp``
(a cable without tension is left at its rest command). The poses:

* ``home``: every motor at rest;
* ``curl``: every finger's curl cable pulled until its PIP and DIP reach their stops;
* ``fist``: the fingers curled and folded at the MCP as far as the cables take them, the
  thumb curled onto them: each fingertip as close to the palm face or the thumb as it gets;
* ``spread``: each finger turned away from the middle finger to its side stop (the middle
  finger and the thumb stay);
* ``pinch``: the thumb tip onto the tip it opposes: for each finger the tips' least
  distance over both fingers' cable states, and the finger the thumb comes nearest (of those it
  touches, within 0.1 mm: the finger whose base is nearest the thumb's across the palm). It is
  the index with the corner thumb of v3-v5, the middle finger with v6/v7's centred one.

The search uses only forward kinematics of the model and the cables' statics, so it is
deterministic and runs at every build; the MJCF writes each pose as a keyframe with the
controls that hold it (tests/test_poses.py drives the controls in MuJoCo).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import manifold3d
import numpy as np

from dashcad.errors import DashcadError
from dashcad.model.chain import fk_frames, fk_points

POSES = ("home", "curl", "fist", "spread", "pinch")
FAMS = ("mcp_side", "mcp_fwd", "pip", "dip")
TOUCH_MM = 0.1  # tips this close count as touching (the pinch picks among them by the base nearest the thumb)
SERVO_USE = 0.9  # a pose asks at most this fraction of the stall torque of any motor


@dataclass(frozen=True)
class FingerStatics:
    """One finger's cables in the form the search needs (SI: m, N, rad)."""

    arms_m: np.ndarray  # (3, 4): lateral pair (t0p's arms), flexor, curl; per joint family
    k_nm: np.ndarray  # (4,) flexure stiffness
    lo_rad: np.ndarray
    hi_rad: np.ndarray
    r_m: float  # pulley radius
    kp_nm_rad: float
    rest_rad: tuple[float, float, float]
    t_max_n: float  # the tension the servo gives at SERVO_USE of its stall torque

    def q(self, t: np.ndarray) -> np.ndarray:
        """Joint angles (n, 4) held by tensions t (n, 3)."""
        tau = np.atleast_2d(t) @ self.arms_m
        return np.clip(tau / self.k_nm, self.lo_rad, self.hi_rad)

    def ctrl(self, t: np.ndarray) -> np.ndarray:
        """Motor commands (3,) that hold the equilibrium of tensions t (3,)."""
        q = self.q(t)[0]
        u = self.arms_m @ q / self.r_m + t * self.r_m / self.kp_nm_rad
        return np.array([u[0], u[1] if t[1] > 0 else self.rest_rad[1], u[2] if t[2] > 0 else self.rest_rad[2]])

    def t_to_stop(self, motor: int, joints: tuple[int, ...]) -> float:
        """The least tension of a motor's cable that puts all of ``joints`` on their stops."""
        need = [self.k_nm[j] * self.hi_rad[j] / self.arms_m[motor, j] for j in joints if self.arms_m[motor, j] > 0]
        return min(max(need), self.t_max_n)

    def tensions(self, x: np.ndarray) -> np.ndarray:
        """Tensions (n, 3) from the search's coordinates x (n, 3): the MCP side angle the
        lateral pair holds (rad), and the flexor's and the curl cable's pull as fractions of
        the pull that alone puts the MCP (flexor) or the PIP and DIP (curl) on their stops."""
        x = np.atleast_2d(x)
        t1 = x[:, 1] * self.t_to_stop(1, (1,))
        t2 = x[:, 2] * self.t_to_stop(2, (2, 3))
        t0 = (self.k_nm[0] * x[:, 0] - self.arms_m[1, 0] * t1 - self.arms_m[2, 0] * t2) / self.arms_m[0, 0]
        return np.column_stack([np.clip(t0, -self.t_max_n, self.t_max_n), t1, t2])

    def grid(self, n: int) -> np.ndarray:
        side = np.linspace(self.lo_rad[0], self.hi_rad[0], 2 * n - 1)
        frac = np.linspace(0.0, 1.0, n)
        return np.stack(np.meshgrid(side, frac, frac, indexing="ij"), axis=-1).reshape(-1, 3)

    @property
    def x_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array([self.lo_rad[0], 0.0, 0.0]), np.array([self.hi_rad[0], 1.0, 1.0])


@dataclass(frozen=True)
class Pose:
    name: str
    tensions_n: dict[str, tuple[float, float, float]]  # finger -> (t0, t1, t2)
    qpos_deg: dict[str, float]  # joint -> deg (fingers and rotors)
    ctrl: tuple[float, ...]  # per actuator, in the model's actuator order


@dataclass(frozen=True)
class Shapes:
    """What the search keeps apart, as convex pieces (vertices, face planes; mm): the
    collision of each finger link it moves (link frames) and of the palm link (palm frame)."""

    links: dict[str, list[tuple[np.ndarray, np.ndarray]]]  # "middle", "distal"
    palm: list[tuple[np.ndarray, np.ndarray]]

    @classmethod
    def of(cls, links: dict[str, list[np.ndarray]], palm: list[np.ndarray]) -> Shapes:
        return cls({k: [(v, hull_planes(v)) for v in vs] for k, vs in links.items()},
                   [(v, hull_planes(v)) for v in palm])


def find_poses(model, statics: dict[str, FingerStatics], thumb_xy: tuple[float, float],
               shapes: Shapes) -> list[Pose]:
    """Every named pose but ``home`` (the model's own rest state), as search coordinates
    per finger (see :meth:`FingerStatics.tensions`). Along its path from rest a finger
    stops short of the palm (its middle and distal links), the thumb short of the palm
    and of the fingertips it comes to."""
    fingers = tuple(statics)
    rest = {f: np.zeros(3) for f in fingers}
    curl = {f: np.array([0.0, 0.0, 1.0]) for f in fingers}
    fist = {f: _short_of_contact(model, statics, shapes, f, np.array([0.0, 1.0, 1.0]), shapes.palm)
            for f in fingers if f != "th"}
    mid_x = model.link("mf_knuckle").T_parent_link[0, 3]
    spread = dict(rest)
    for f in fingers:
        if f in ("th", "mf"):
            continue
        s = statics[f]
        away = np.sign(model.link(f"{f}_knuckle").T_parent_link[0, 3] - mid_x) * _side_sign(model, f)
        spread[f] = np.array([s.hi_rad[0] if away > 0 else s.lo_rad[0], 0.0, 0.0])
    pinch = dict(rest)
    found = {f: _pinch(model, statics["th"], statics[f], f) for f in ("if", "mf", "rf")}
    opposed = min(found, key=lambda f: (max(found[f][2], TOUCH_MM), _base_gap(model, f, thumb_xy)))
    pinch["th"], pinch[opposed] = found[opposed][:2]
    pinch["th"] = _short_of_contact(model, statics, shapes, "th", pinch["th"],
                                    shapes.palm + _placed(model, statics, shapes, opposed, pinch[opposed]))
    fingertips = [pc for f in ("if", "mf", "rf") for pc in _placed(model, statics, shapes, f, fist[f])]
    fist["th"] = _short_of_contact(model, statics, shapes, "th", _thumb_onto(model, statics, fist),
                                   shapes.palm + fingertips)
    return [_pose(model, statics, name, x) for name, x in
            (("curl", curl), ("fist", fist), ("spread", spread), ("pinch", pinch))]


def tip_mm(model, finger: str, q: np.ndarray) -> np.ndarray:
    site = next(s for s in model.sites if s.name == f"{finger}_tip")
    return fk_points(model, site.link, site.pos_mm, q)


def _side_sign(model, finger: str) -> float:
    """+1 if a positive mcp_side angle moves the finger's tip toward +x of the palm."""
    q = np.array([[0.0, 0, 0, 0], [0.1, 0, 0, 0]])
    p = tip_mm(model, finger, q)
    return float(np.sign(p[1, 0] - p[0, 0]))


def _base_gap(model, finger: str, thumb_xy: tuple[float, float]) -> float:
    return abs(model.link(f"{finger}_knuckle").T_parent_link[0, 3] - thumb_xy[0])


def _pinch(model, th: FingerStatics, fs: FingerStatics, opposed: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Thumb and finger coordinates that bring the two tips together, and the tips'
    distance (mm) there: the best of a grid over both, refined. The opposed finger keeps its side angle at
    zero (the thumb's side swing aims it; a curled finger's tip lies near its side axis,
    where turning it would only push it into its neighbour)."""
    gt, gf = th.grid(9), fs.grid(9)
    gf = gf[gf[:, 0] == 0.0]
    pt, pf = tip_mm(model, "th", th.q(th.tensions(gt))), tip_mm(model, opposed, fs.q(fs.tensions(gf)))
    d = np.linalg.norm(pt[:, None, :] - pf[None, :, :], axis=-1)
    i, j = np.unravel_index(np.argmin(d), d.shape)
    lo = np.r_[th.x_bounds[0], fs.x_bounds[0][1:]]
    hi = np.r_[th.x_bounds[1], fs.x_bounds[1][1:]]

    def split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.clip(np.atleast_2d(x), lo, hi)
        return x[:, :3], np.column_stack([np.zeros(len(x)), x[:, 3:]])

    def cost(x: np.ndarray) -> np.ndarray:
        a, b = split(x)
        pa = tip_mm(model, "th", th.q(th.tensions(a)))
        pb = tip_mm(model, opposed, fs.q(fs.tensions(b)))
        return np.linalg.norm(pa - pb, axis=1)

    x, f = pattern_search(cost, np.r_[gt[i], gf[j][1:]], (hi - lo) / 16, lo, hi)
    a, b = split(x)
    return a[0], b[0], f


def pattern_search(cost, x0: np.ndarray, step: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                   tol: float = 1e-5, max_iter: int = 400) -> tuple[np.ndarray, float]:
    """Minimise a vectorised ``cost`` ((m, d) -> (m,)) inside the box [lo, hi] by compass
    search on the full 3^d stencil: move to the stencil's best point while it improves,
    halve the step when none does, stop when every step is below ``tol`` times the box.
    Deterministic; one batched evaluation per iteration."""
    d = len(x0)
    stencil = np.stack(np.meshgrid(*[(-1.0, 0.0, 1.0)] * d, indexing="ij"), axis=-1).reshape(-1, d)
    x = np.clip(np.asarray(x0, dtype=float), lo, hi)
    best = float(cost(x[None])[0])
    h = np.asarray(step, dtype=float)
    for _ in range(max_iter):
        if (h <= tol * (hi - lo)).all():
            break
        cand = np.clip(x + stencil * h, lo, hi)
        c = cost(cand)
        k = int(np.argmin(c))
        if c[k] < best:
            x, best = cand[k], float(c[k])
        else:
            h = h / 2
    return x, best


def _thumb_onto(model, statics: dict[str, FingerStatics], x: dict) -> np.ndarray:
    """The thumb's coordinates that bring its tip closest to the other fingers' tips."""
    th = statics["th"]
    tips = np.vstack([tip_mm(model, f, s.q(s.tensions(x[f]))) for f, s in statics.items() if f != "th"])
    g = th.grid(9)
    pt = tip_mm(model, "th", th.q(th.tensions(g)))
    d = np.linalg.norm(pt[:, None, :] - tips[None, :, :], axis=-1).min(axis=1)
    return g[int(np.argmin(d))]


@dataclass(frozen=True)
class Placed:
    """Convex pieces in one frame: their vertices stacked, and each piece's face planes
    (n . x + c <= 0 inside) and box, grown by the depth that counts as overlap."""

    points: np.ndarray  # (n, 3)
    planes: tuple[np.ndarray, ...]
    lo: np.ndarray  # (pieces, 3)
    hi: np.ndarray
    tol_mm: float

    @classmethod
    def of(cls, pieces: list[tuple[np.ndarray, np.ndarray]], tol_mm: float = 0.05) -> Placed:
        if not pieces:
            return cls(np.zeros((0, 3)), (), np.zeros((0, 3)), np.zeros((0, 3)), tol_mm)
        return cls(np.vstack([v for v, _ in pieces]), tuple(eq for _, eq in pieces),
                   np.array([v.min(axis=0) for v, _ in pieces]) - tol_mm,
                   np.array([v.max(axis=0) for v, _ in pieces]) + tol_mm, tol_mm)


def pieces_overlap(a: Placed, b: Placed) -> bool:
    """Whether a vertex of one set of convex pieces lies inside a piece of the other,
    deeper than that set's ``tol_mm`` behind every face plane of the piece."""
    if not a.planes or not b.planes:
        return False
    for src, dst in ((a, b), (b, a)):
        pts = src.points[((src.points > dst.lo.min(axis=0)) & (src.points < dst.hi.max(axis=0))).all(axis=1)]
        near = ((pts[:, None, :] > dst.lo[None]) & (pts[:, None, :] < dst.hi[None])).all(axis=2)  # (points, pieces)
        for k in np.flatnonzero(near.any(axis=0)):  # only pieces with vertices within their box
            if _any_inside(pts[near[:, k]], dst.planes[k], dst.tol_mm):
                return True
    return False


def _any_inside(pts: np.ndarray, eq: np.ndarray, tol_mm: float, chunk: int = 32) -> bool:
    """Whether a point lies deeper than ``tol_mm`` behind every plane: planes a chunk at a
    time, keeping only the points still behind all so far. Each chunk takes every m-th
    plane, so it faces all ways round the piece and a point outside leaves at the first."""
    m = -(-len(eq) // chunk)
    for k in range(m):
        e = eq[k::m]
        pts = pts[((pts @ e[:, :3].T + e[:, 3]) < -tol_mm).all(axis=1)]
        if not len(pts):
            return False
    return True


def hull_planes(pts: np.ndarray) -> np.ndarray:
    """Face planes (m, 4) of the convex hull of points, rows (n, c) with unit outward n and
    n . x + c <= 0 inside (one row per flat face: coplanar triangles share one)."""
    mesh = manifold3d.Manifold.hull_points(np.asarray(pts, dtype=float)).to_mesh()
    v, f = np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    planes = np.column_stack([n, -np.einsum("ij,ij->i", n, v[f[:, 0]])])
    _, first = np.unique(np.round(planes, 9), axis=0, return_index=True)  # one row per flat face
    return planes[np.sort(first)]


def _placed(model, statics: dict[str, FingerStatics], shapes: Shapes, f: str, x: np.ndarray,
            links: tuple[str, ...] = ("distal",)) -> list[tuple[np.ndarray, np.ndarray]]:
    """A finger's pieces of ``links`` in the palm frame at search coordinates x."""
    q = statics[f].q(statics[f].tensions(x))
    out = []
    for link in links:
        R, o = (a[0] for a in fk_frames(model, f"{f}_{link}", q))
        for v, eq in shapes.links[link]:
            n = eq[:, :3] @ R.T
            out.append((v @ R.T + o, np.column_stack([n, eq[:, 3] - n @ o])))
    return out


def _short_of_contact(model, statics: dict[str, FingerStatics], shapes: Shapes, f: str, x: np.ndarray,
                      fixed: list[tuple[np.ndarray, np.ndarray]], steps: int = 14) -> np.ndarray:
    """Finger f's coordinates x, or x scaled back toward rest (bisection) until its middle
    and distal links overlap none of the ``fixed`` pieces (palm frame)."""
    against = Placed.of(fixed)

    def overlaps(s: float) -> bool:
        return pieces_overlap(Placed.of(_placed(model, statics, shapes, f, s * x, ("middle", "distal"))), against)

    x = np.asarray(x, dtype=float)
    if not overlaps(1.0):
        return x
    lo, hi = 0.0, 1.0
    for _ in range(steps):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if overlaps(mid) else (mid, hi)
    return lo * x


def _pose(model, statics: dict[str, FingerStatics], name: str, coords: dict) -> Pose:
    qpos: dict[str, float] = {}
    u: dict[str, float] = {}
    tensions = {}
    for f, s in statics.items():
        tf = s.tensions(coords[f])[0]
        tensions[f] = tf
        q = s.q(tf)[0]
        c = s.ctrl(tf)
        taut = s.arms_m @ q / s.r_m
        for j, v in zip(FAMS, q, strict=True):
            qpos[f"{f}_{j}"] = math.degrees(float(v))
        for k in range(3):
            u[f"{f}_m{k}"] = float(c[k])
            rotor = taut[k] if (k == 0 or tf[k] > 0) else c[k]
            qpos[f"{f}_rotor{k}"] = math.degrees(float(rotor))
    ctrl = tuple(float(np.clip(u[a.name], *a.ctrlrange)) for a in model.actuators)
    return Pose(name, {f: tuple(float(x) for x in tensions[f]) for f in statics}, qpos, ctrl)


def pose_qpos(model, pose: str) -> dict[str, float]:
    """Joint name -> value in the model's units (deg / mm) for a named pose (the finger
    joints; the rotors are the simulator's)."""
    if pose not in POSES:
        raise DashcadError(f"unknown pose '{pose}'\n  fix:  use one of: {', '.join(POSES)}")
    fingers = [lk.joint.name for lk in model.links if lk.joint is not None and not lk.sim_only]
    if pose == "home":
        return {j: float(model.home_qpos.get(j, 0.0)) for j in fingers}
    k = next(k for k in model.keyframes if k.name == pose)
    return {j: float(k.qpos.get(j, 0.0)) for j in fingers}
