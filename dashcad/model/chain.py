"""Forward kinematics of a model's serial chains, vectorised over many joint samples.

Uses the same link transforms and joint axes the URDF and MJCF writers export, so a tip
position computed here is the tip the simulator sees (tests compare them)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dashcad.model.model import Model


def chain_to(model: Model, link: str) -> list:
    """Links from the root's child down to ``link``."""
    out = []
    lk = model.link(link)
    while lk.parent is not None:
        out.append(lk)
        lk = model.link(lk.parent)
    return out[::-1]


def _rot(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations about a unit axis (Rodrigues)."""
    K, K2 = _cross_matrices(axis)
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    return np.eye(3)[None] + s * K[None] + (1 - c) * K2[None]


def _cross_matrices(axis) -> tuple[np.ndarray, np.ndarray]:
    """K (a x . as a matrix, a the unit axis) and K @ K: a rotation by t is I + sin t K + (1 - cos t) K^2."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return K, K @ K


@dataclass(frozen=True)
class Chain:
    """A serial chain read from a model once, so many evaluations of the same chain (a
    search) pay the model lookups once: per link, its offset from the parent and one
    matrix, the fixed rotation R0 for a fixed link, [R0 | R0 K | R0 K^2] (3, 9) for a
    hinge, so a hinge's rotation R R0 (I + sin q K + (1 - cos q) K^2) is one product."""

    steps: tuple[tuple[np.ndarray, np.ndarray], ...]
    links: tuple[str, ...] = ()  # the link each step ends in

    @classmethod
    def of(cls, model: Model, link: str) -> Chain:
        steps, names = [], []
        for lk in chain_to(model, link):
            rot = lk.T_parent_link[:3, :3]
            if lk.joint is not None:
                K, K2 = _cross_matrices(lk.joint.axis)
                rot = np.hstack([rot, rot @ K, rot @ K2])
            steps.append((lk.T_parent_link[:3, 3], rot))
            names.append(lk.name)
        return cls(tuple(steps), tuple(names))

    def frames(self, q_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """See :func:`fk_frames`."""
        return self.frames_each(q_rad)[-1]

    def frames_each(self, q_rad: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """The frames (R, p) of every link along the chain (:attr:`links`), root to tip."""
        q = np.atleast_2d(np.asarray(q_rad, dtype=float))
        n = q.shape[0]
        R = np.repeat(np.eye(3)[None], n, axis=0)
        p = np.zeros((n, 3))
        out = []
        for i, (shift, M) in enumerate(self.steps):
            p = p + _times(R, shift)
            B = _times(R, M)
            if M.shape[1] == 3:
                R = B
            else:
                s, c = np.sin(q[:, i])[:, None, None], np.cos(q[:, i])[:, None, None]
                R = B[:, :, :3] + s * B[:, :, 3:6] + (1 - c) * B[:, :, 6:]
            out.append((R, p))
        return out

    def points(self, point_mm, q_rad: np.ndarray) -> np.ndarray:
        """See :func:`fk_points`."""
        R, p = self.frames(q_rad)
        return p + _times(R, np.asarray(point_mm, dtype=float))


def fk_frames(model: Model, link: str, q_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``link``'s frames in the root frame for joint samples ``q_rad`` (n, len(chain))
    ordered root to tip: rotations (n, 3, 3) and origins (n, 3) in mm, so a point x of the
    link is at R x + p. Hinge joints only. Each joint's rotation is applied as
    R + sin q (R K) + (1 - cos q) (R K^2): 2-D products only."""
    return Chain.of(model, link).frames(q_rad)


def fk_points(model: Model, link: str, point_mm, q_rad: np.ndarray) -> np.ndarray:
    """Positions (n, 3) in the root frame, mm, of ``point_mm`` (in ``link``'s frame) for
    joint samples ``q_rad`` (n, len(chain)) ordered root to tip (see :func:`fk_frames`)."""
    return Chain.of(model, link).points(point_mm, q_rad)


def _times(R: np.ndarray, M: np.ndarray) -> np.ndarray:
    """R (n, 3, 3) times one matrix (3, k) or vector (3,): a single 2-D product (numpy's
    broadcast matmul of small stacked matrices is several times slower)."""
    n = len(R)
    return (R.reshape(-1, 3) @ M).reshape((n, 3, M.shape[1]) if M.ndim == 2 else (n, 3))


def fk_grid_points(model: Model, link: str, point_mm, axes_rad: list[np.ndarray]) -> np.ndarray:
    """:func:`fk_points` over the product grid of per-joint samples ``axes_rad`` (one array
    per joint of the chain, root to tip; rows in C order, the last joint fastest), built
    level by level: the frames of the first k joints are shared by every sample below them,
    so only the last level has one row per grid point."""
    chain = chain_to(model, link)
    R, p = np.eye(3)[None], np.zeros((1, 3))
    axes = iter(axes_rad)
    for lk in chain:
        T = lk.T_parent_link
        p = p + _times(R, T[:3, 3])
        R = _times(R, T[:3, :3])
        if lk.joint is not None:
            r = _rot(np.asarray(lk.joint.axis, dtype=float), np.asarray(next(axes), dtype=float))
            p = np.repeat(p, len(r), axis=0)
            R = _pairs(R, r)
    return p + _times(R, np.asarray(point_mm, dtype=float))


def _pairs(R: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Every product R[n] @ r[g], ordered (n, g), as one 2-D product (a quarter of einsum's time)."""
    n, g = len(R), len(r)
    out = R.reshape(n * 3, 3) @ r.transpose(1, 0, 2).reshape(3, g * 3)
    return out.reshape(n, 3, g, 3).transpose(0, 2, 1, 3).reshape(-1, 3, 3)


def joint_ranges_rad(model: Model, link: str) -> np.ndarray:
    return np.radians(np.array([lk.joint.range for lk in chain_to(model, link)]))
