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
from dashcad.model.chain import Chain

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
    """What the search keeps apart, as convex pieces (mm): the collision of each finger
    link it moves (link frames) and of the palm link (palm frame)."""

    links: dict[str, Placed]  # "middle", "distal"
    palm: Placed


def with_planes(pieces: list[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Convex pieces' vertices with their face planes (:func:`hull_planes`)."""
    return [(v, hull_planes(v)) for v in pieces]


def find_poses(model, statics: dict[str, FingerStatics], thumb_xy: tuple[float, float],
               shapes: Shapes) -> list[Pose]:
    """Every named pose but ``home`` (the model's own rest state), as search coordinates
    per finger (see :meth:`FingerStatics.tensions`). Along its path from rest a finger
    stops short of the palm (its middle and distal links), the thumb short of the palm
    and of the fingertips it comes to."""
    kin = Kinematics(model)
    fingers = tuple(statics)
    rest = {f: np.zeros(3) for f in fingers}
    curl = {f: np.array([0.0, 0.0, 1.0]) for f in fingers}
    fist = {f: _short_of_contact(kin, statics, shapes, f, np.array([0.0, 1.0, 1.0]), shapes.palm)
            for f in fingers if f != "th"}
    mid_x = model.link("mf_knuckle").T_parent_link[0, 3]
    spread = dict(rest)
    for f in fingers:
        if f in ("th", "mf"):
            continue
        s = statics[f]
        away = np.sign(model.link(f"{f}_knuckle").T_parent_link[0, 3] - mid_x) * _side_sign(kin, f)
        spread[f] = np.array([s.hi_rad[0] if away > 0 else s.lo_rad[0], 0.0, 0.0])
    pinch = dict(rest)
    found = {}
    for f in sorted(("if", "mf", "rf"), key=lambda f: _base_gap(model, f, thumb_xy)):
        found[f] = _pinch(kin, statics["th"], statics[f], f)
        if found[f][2] <= TOUCH_MM:
            break  # touched: no finger with its base farther from the thumb's is chosen
    opposed = min(found, key=lambda f: (max(found[f][2], TOUCH_MM), _base_gap(model, f, thumb_xy)))
    pinch["th"], pinch[opposed] = found[opposed][:2]
    pinch["th"] = _short_of_contact(kin, statics, shapes, "th", pinch["th"],
                                    shapes.palm + _placed(kin, statics, shapes, opposed, pinch[opposed]))
    fingertips = [_placed(kin, statics, shapes, f, fist[f]) for f in ("if", "mf", "rf")]
    fist["th"] = _short_of_contact(kin, statics, shapes, "th", _thumb_onto(kin, statics, fist),
                                   sum(fingertips, shapes.palm))
    return [_pose(model, statics, name, x) for name, x in
            (("curl", curl), ("fist", fist), ("spread", spread), ("pinch", pinch))]


def tip_mm(model, finger: str, q: np.ndarray) -> np.ndarray:
    """Finger's tip site in the palm frame (n, 3) mm for joint samples q (n, 4)."""
    return Kinematics(model).tip(finger, q)


class Kinematics:
    """A model's chains and fingertip sites, read once for a search (forward kinematics
    by :class:`dashcad.model.chain.Chain`)."""

    def __init__(self, model):
        self.model = model
        self.sites = {s.name: s for s in model.sites}
        self.chains: dict[str, Chain] = {}

    def chain(self, link: str) -> Chain:
        if link not in self.chains:
            self.chains[link] = Chain.of(self.model, link)
        return self.chains[link]

    def tip(self, finger: str, q: np.ndarray) -> np.ndarray:
        site = self.sites[f"{finger}_tip"]
        return self.chain(site.link).points(site.pos_mm, q)


def _side_sign(kin: Kinematics, finger: str) -> float:
    """+1 if a positive mcp_side angle moves the finger's tip toward +x of the palm."""
    q = np.array([[0.0, 0, 0, 0], [0.1, 0, 0, 0]])
    p = kin.tip(finger, q)
    return float(np.sign(p[1, 0] - p[0, 0]))


def _base_gap(model, finger: str, thumb_xy: tuple[float, float]) -> float:
    return abs(model.link(f"{finger}_knuckle").T_parent_link[0, 3] - thumb_xy[0])


def _pinch(kin: Kinematics, th: FingerStatics, fs: FingerStatics, opposed: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Thumb and finger coordinates that bring the two tips together, and the tips'
    distance (mm) there: the best of a grid over both, refined. The opposed finger keeps its side angle at
    zero (the thumb's side swing aims it; a curled finger's tip lies near its side axis,
    where turning it would only push it into its neighbour)."""
    gt, gf = th.grid(9), fs.grid(9)
    gf = gf[gf[:, 0] == 0.0]
    pt, pf = kin.tip("th", th.q(th.tensions(gt))), kin.tip(opposed, fs.q(fs.tensions(gf)))
    d = np.linalg.norm(pt[:, None, :] - pf[None, :, :], axis=-1)
    i, j = np.unravel_index(np.argmin(d), d.shape)
    lo = np.r_[th.x_bounds[0], fs.x_bounds[0][1:]]
    hi = np.r_[th.x_bounds[1], fs.x_bounds[1][1:]]

    def cost(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        pa = kin.tip("th", th.q(th.tensions(a)))
        pb = kin.tip(opposed, fs.q(fs.tensions(np.column_stack([np.zeros(len(b)), b]))))
        return np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=-1)

    x, f = pattern_search(cost, np.r_[gt[i], gf[j][1:]], (hi - lo) / 16, lo, hi, split=3)
    return x[:3], np.r_[0.0, x[3:]], f


def _stencil(d: int) -> np.ndarray:
    """Every move of -1, 0 or +1 along each of d axes, (3^d, d), the last axis fastest."""
    if d == 0:
        return np.zeros((1, 0))
    return np.stack(np.meshgrid(*[(-1.0, 0.0, 1.0)] * d, indexing="ij"), axis=-1).reshape(-1, d)


def pattern_search(cost, x0: np.ndarray, step: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                   tol: float = 1e-5, max_iter: int = 400, split: int | None = None) -> tuple[np.ndarray, float]:
    """Minimise a vectorised ``cost`` ((m, d) -> (m,)) inside the box [lo, hi] by compass
    search on the full 3^d stencil: move to the stencil's best point while it improves,
    halve the step when none does, stop when every step is below ``tol`` times the box.
    Deterministic; one batched evaluation per iteration.

    With ``split`` = k the cost takes the first k coordinates and the others apart,
    ((p, k), (q, d - k)) -> (p, q), every pair: for a cost that couples two parts only
    through what each computes, each part is then computed once per move of its own
    (3^k + 3^(d-k) evaluations per iteration instead of 3^d)."""
    d = len(x0)
    k = d if split is None else split
    sa, sb = _stencil(k), _stencil(d - k)

    def evaluate(ca: np.ndarray, cb: np.ndarray) -> np.ndarray:
        if split is not None:
            return np.asarray(cost(ca, cb)).ravel()
        return np.asarray(cost(np.hstack([np.repeat(ca, len(cb), axis=0), np.tile(cb, (len(ca), 1))])))

    x = np.clip(np.asarray(x0, dtype=float), lo, hi)
    best = float(evaluate(x[None, :k], x[None, k:])[0])
    h = np.asarray(step, dtype=float)
    for _ in range(max_iter):
        if (h <= tol * (hi - lo)).all():
            break
        ca = np.clip(x[:k] + sa * h[:k], lo[:k], hi[:k])
        cb = np.clip(x[k:] + sb * h[k:], lo[k:], hi[k:])
        c = evaluate(ca, cb)
        j = int(np.argmin(c))
        if c[j] < best:
            x, best = np.r_[ca[j // len(cb)], cb[j % len(cb)]], float(c[j])
        else:
            h = h / 2
    return x, best


def _thumb_onto(kin: Kinematics, statics: dict[str, FingerStatics], x: dict) -> np.ndarray:
    """The thumb's coordinates that bring its tip closest to the other fingers' tips."""
    th = statics["th"]
    tips = np.vstack([kin.tip(f, s.q(s.tensions(x[f]))) for f, s in statics.items() if f != "th"])
    g = th.grid(9)
    pt = kin.tip("th", th.q(th.tensions(g)))
    d = np.linalg.norm(pt[:, None, :] - tips[None, :, :], axis=-1).min(axis=1)
    return g[int(np.argmin(d))]


@dataclass(frozen=True)
class Placed:
    """Convex pieces in one frame, stacked: their vertices, their face planes
    (n . x + c <= 0 inside), where each piece's rows start, and each piece's box grown by
    the depth that counts as overlap."""

    points: np.ndarray  # (n, 3)
    point_starts: np.ndarray  # (pieces,) first row of each piece in points
    planes: np.ndarray  # (m, 4)
    plane_starts: np.ndarray  # (pieces,) first row of each piece in planes
    lo: np.ndarray  # (pieces, 3)
    hi: np.ndarray
    tol_mm: float

    @classmethod
    def of(cls, pieces: list[tuple[np.ndarray, np.ndarray]], tol_mm: float = 0.05) -> Placed:
        if not pieces:
            z = np.zeros((0, 3))
            return cls(z, np.zeros(0, dtype=np.int64), np.zeros((0, 4)), np.zeros(0, dtype=np.int64), z, z, tol_mm)
        return cls.stacked(np.vstack([v for v, _ in pieces]), _starts([len(v) for v, _ in pieces]),
                           np.vstack([eq for _, eq in pieces]), _starts([len(eq) for _, eq in pieces]), tol_mm)

    @classmethod
    def stacked(cls, points, point_starts, planes, plane_starts, tol_mm: float) -> Placed:
        lo = np.minimum.reduceat(points, point_starts, axis=0) - tol_mm
        hi = np.maximum.reduceat(points, point_starts, axis=0) + tol_mm
        return cls(points, point_starts, planes, plane_starts, lo, hi, tol_mm)

    def moved(self, R: np.ndarray, o: np.ndarray) -> Placed:
        """The same pieces moved rigidly: x -> R x + o."""
        n = self.planes[:, :3] @ R.T
        return Placed.stacked(self.points @ R.T + o, self.point_starts,
                              np.column_stack([n, self.planes[:, 3] - n @ o]), self.plane_starts, self.tol_mm)

    def __add__(self, other: Placed) -> Placed:
        if not len(self.lo):
            return other
        if not len(other.lo):
            return self
        return Placed(np.vstack([self.points, other.points]),
                      np.r_[self.point_starts, other.point_starts + len(self.points)],
                      np.vstack([self.planes, other.planes]),
                      np.r_[self.plane_starts, other.plane_starts + len(self.planes)],
                      np.vstack([self.lo, other.lo]), np.vstack([self.hi, other.hi]), self.tol_mm)


def _starts(sizes: list[int]) -> np.ndarray:
    return np.r_[0, np.cumsum(sizes)[:-1]].astype(np.int64)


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


def pieces_overlap(a: Placed, b: Placed) -> bool:
    """Whether a vertex of one set of convex pieces lies inside a piece of the other,
    deeper than that set's ``tol_mm`` behind every face plane of the piece. Only pieces
    whose boxes meet are compared, and only the vertices within the other's box."""
    if not len(a.lo) or not len(b.lo):
        return False
    for src, dst in ((a, b), (b, a)):
        meet = ((src.lo[:, None] < dst.hi[None]) & (src.hi[:, None] > dst.lo[None])).all(axis=2)
        if not meet.any():
            continue
        ends = np.r_[src.point_starts[1:], len(src.points)]
        plane_ends = np.r_[dst.plane_starts[1:], len(dst.planes)]
        for k in np.flatnonzero(meet.any(axis=0)):
            pts = np.vstack([src.points[src.point_starts[i]:ends[i]] for i in np.flatnonzero(meet[:, k])])
            pts = pts[((pts > dst.lo[k]) & (pts < dst.hi[k])).all(axis=1)]
            if len(pts) and _any_inside(pts, dst.planes[dst.plane_starts[k]:plane_ends[k]], dst.tol_mm):
                return True
    return False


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


def _placed(kin: Kinematics, statics: dict[str, FingerStatics], shapes: Shapes, f: str, x: np.ndarray,
            links: tuple[str, ...] = ("distal",)) -> Placed:
    """A finger's pieces of ``links`` in the palm frame at search coordinates x."""
    q = statics[f].q(statics[f].tensions(x))
    chain = kin.chain(f"{f}_{links[-1]}")  # the links lie along one chain, the last the deepest
    frames = dict(zip(chain.links, chain.frames_each(q), strict=True))
    out = Placed.of([])
    for link in links:
        R, o = frames[f"{f}_{link}"]
        out = out + shapes.links[link].moved(R[0], o[0])
    return out


def _short_of_contact(kin: Kinematics, statics: dict[str, FingerStatics], shapes: Shapes, f: str,
                      x: np.ndarray, against: Placed, steps: int = 14) -> np.ndarray:
    """Finger f's coordinates x, or x scaled back toward rest (bisection) until its middle
    and distal links overlap none of the pieces ``against`` (palm frame)."""
    def overlaps(s: float) -> bool:
        return pieces_overlap(_placed(kin, statics, shapes, f, s * x, ("middle", "distal")), against)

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
