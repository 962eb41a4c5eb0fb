"""Kinematics of the prismatic delta, in millimetres.

Frame (the delta's base frame): origin at the centre of the actuator triangle at carriage
height 0; z up along the actuators; actuator i stands at angle theta_i = 90 + 120 i deg
(actuator 0 on +y), at radius R_b = s_b / sqrt(3). The platform hangs *above* the
carriages (z > h_i), its leg attachments at radius R_p = s_p / sqrt(3) at the same angles.
The end-effector point is the platform centre on the legs' hinge plane.

Model with offset universal joints (thesis Fig. 4.2): each U-joint is two revolute axes k
apart: the side hinge (axis u_i, tangential, horizontal) and the parallelogram hinge
(axis normal to the parallelogram). L is the distance between a leg's two side-hinge axes,
so the parallelogram's hinges are L - 2k apart, and the leg vector is

    d = P_i - C_i = (2k + (L - 2k) cos(beta)) l - (L - 2k) sin(beta) u_i,

with l the unit vector of the tails (in the plane normal to u_i). With k = 0 this is the
standard delta, |d| = L.

* IK (closed form): with a = p + q_i - b_i, h_i = a_z - sqrt(M^2 - (a.r_i)^2),
  M = 2k + sqrt((L - 2k)^2 - (a.u_i)^2).
* FK: closed form (three spheres) for k = 0; for k > 0 Newton on the IK from that start.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

ANGLES = np.radians([90.0, 210.0, 330.0])


class Unreachable(ValueError):
    """A target or a set of actuator positions the delta cannot realise; says why."""


@dataclass(frozen=True)
class Delta:
    L: float  # mm
    s_b: float
    s_p: float
    k: float = 0.0
    h_min: float = 0.0  # usable actuator travel
    h_max: float = 40.0
    max_shear_deg: float = 90.0  # largest parallelogram shear (|beta|) the living hinges allow

    @property
    def R_b(self) -> float:
        return self.s_b / math.sqrt(3)

    @property
    def R_p(self) -> float:
        return self.s_p / math.sqrt(3)

    def radial(self, i: int) -> np.ndarray:
        return np.array([math.cos(ANGLES[i]), math.sin(ANGLES[i]), 0.0])

    def tangential(self, i: int) -> np.ndarray:
        return np.array([-math.sin(ANGLES[i]), math.cos(ANGLES[i]), 0.0])

    def base_point(self, i: int) -> np.ndarray:
        return self.R_b * self.radial(i)

    def platform_point(self, i: int) -> np.ndarray:
        return self.R_p * self.radial(i)

    def with_k(self, k: float) -> Delta:
        return Delta(self.L, self.s_b, self.s_p, k, self.h_min, self.h_max, self.max_shear_deg)


def _leg(d: Delta, i: int, p: np.ndarray) -> tuple[float, float, float]:
    """(h, alpha, beta) of leg i for platform position p; raises Unreachable."""
    a = np.asarray(p, dtype=float) + d.platform_point(i) - d.base_point(i)
    au, ar = float(a @ d.tangential(i)), float(a @ d.radial(i))
    lp = d.L - 2 * d.k
    if au * au > lp * lp:
        raise Unreachable(f"leg {i}: the target is {abs(au):.2f} mm to the side, more than the parallelogram "
                          f"({lp:.2f} mm) can shear")
    M = 2 * d.k + math.sqrt(lp * lp - au * au)
    if ar * ar > M * M:
        raise Unreachable(f"leg {i}: the target is {abs(ar):.2f} mm out radially, beyond the leg's reach "
                          f"({M:.2f} mm): the leg would pass perpendicular to its actuator")
    dz = math.sqrt(M * M - ar * ar)
    h = float(a[2] - dz)
    beta = -math.asin(au / lp)
    alpha = math.atan2(ar, dz)
    return h, alpha, beta


def ik(d: Delta, p, check_limits: bool = True) -> np.ndarray:
    """Actuator positions (mm) that put the platform centre at p (mm)."""
    legs = [_leg(d, i, p) for i in range(3)]
    h = np.array([leg[0] for leg in legs])
    if check_limits:
        for i, (_, _, beta) in enumerate(legs):
            if abs(beta) > math.radians(d.max_shear_deg) + 1e-12:
                raise Unreachable(f"leg {i}: the parallelogram would shear {math.degrees(abs(beta)):.1f} deg, more "
                                  f"than its hinges allow ({d.max_shear_deg:g} deg)")
        for i, hi in enumerate(h):
            if not d.h_min - 1e-9 <= hi <= d.h_max + 1e-9:
                raise Unreachable(f"actuator {i} would have to be at {hi:.2f} mm, outside its usable travel "
                                  f"[{d.h_min:g}, {d.h_max:g}] mm")
    return h


def leg_angles(d: Delta, p) -> list[tuple[float, float]]:
    """(alpha, beta) per leg, radians: the tails' tilt from vertical toward the outside and
    the parallelogram's shear."""
    return [_leg(d, i, p)[1:] for i in range(3)]


def fk_standard(d: Delta, h) -> np.ndarray:
    """Closed-form FK of the standard delta (k = 0): the upper intersection of three
    spheres of radius L centred at c_i = b_i - q_i + h_i z."""
    c = np.array([d.base_point(i) - d.platform_point(i) + np.array([0, 0, h[i]]) for i in range(3)])
    ex = c[1] - c[0]
    dd = np.linalg.norm(ex)
    ex /= dd
    i_ = ex @ (c[2] - c[0])
    ey = c[2] - c[0] - i_ * ex
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    j = ey @ (c[2] - c[0])
    r = d.L
    x = dd / 2  # equal radii
    y = (i_ * i_ + j * j) / (2 * j) - (i_ / j) * x
    z2 = r * r - x * x - y * y
    if z2 < 0:
        raise Unreachable(f"actuator positions {np.round(h, 3).tolist()} mm leave the legs unable to meet")
    z = math.sqrt(z2)
    sol = c[0] + x * ex + y * ey + (z if ez[2] > 0 else -z) * ez
    return sol


def _residual(d: Delta, p, h) -> np.ndarray | None:
    try:
        return ik(d, p, check_limits=False) - h
    except Unreachable:
        return None


def _newton(d: Delta, p: np.ndarray, h: np.ndarray, tol: float) -> np.ndarray | None:
    """Newton on the IK residual from p, backtracking so every iterate stays where the
    legs can reach; None if it does not converge."""
    r = _residual(d, p, h)
    if r is None:
        return None
    for _ in range(60):
        if np.max(np.abs(r)) < tol:
            return p
        J = np.zeros((3, 3))
        eps = 1e-6
        for j in range(3):
            dp = np.zeros(3)
            dp[j] = eps
            fwd, back = _residual(d, p + dp, h), _residual(d, p - dp, h)
            if fwd is not None and back is not None:
                J[:, j] = (fwd - back) / (2 * eps)
            else:
                J[:, j] = ((fwd if fwd is not None else r) - (back if back is not None else r)) / eps
        try:
            step = np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            return None
        lam = 1.0
        while lam > 1e-8:
            cand = p - lam * step
            rc = _residual(d, cand, h)
            if rc is not None and np.linalg.norm(rc) < np.linalg.norm(r):
                p, r = cand, rc
                break
            lam /= 2
        else:
            return p if np.max(np.abs(r)) < 1e-9 else None
    return p if np.max(np.abs(r)) < 1e-9 else None


def fk(d: Delta, h, tol: float = 1e-12) -> np.ndarray:
    """Platform centre (mm) for actuator positions h (mm), any k: the closed form for
    k = 0; for k > 0 a continuation from it, growing k in steps and solving each step by
    Newton on the closed-form IK (the solution moves smoothly with k)."""
    h = np.asarray(h, dtype=float)
    p = fk_standard(d.with_k(0.0), h)
    if d.k == 0:
        return p
    for ks in np.linspace(0.0, d.k, 6)[1:]:
        q = _newton(d.with_k(float(ks)), p, h, tol)
        if q is None:
            raise Unreachable(f"actuator positions {np.round(h, 3).tolist()} mm have no platform position "
                              f"for k = {d.k:g} mm")
        p = q
    return p


def reachable(d: Delta, p) -> bool:
    try:
        ik(d, p)
        return True
    except Unreachable:
        return False


def ik_many(d: Delta, P: np.ndarray, check_limits: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised IK: (h (n, 3), reachable (n,)) for platform positions P (n, 3)."""
    P = np.atleast_2d(np.asarray(P, dtype=float))
    lp = d.L - 2 * d.k
    h = np.full((len(P), 3), np.nan)
    ok = np.ones(len(P), dtype=bool)
    for i in range(3):
        a = P + d.platform_point(i) - d.base_point(i)
        au, ar = a @ d.tangential(i), a @ d.radial(i)
        smax = lp * math.sin(math.radians(min(d.max_shear_deg, 90.0)))
        good = au * au <= smax * smax + 1e-12
        M = 2 * d.k + np.sqrt(np.where(good, lp * lp - au * au, 0.0))
        good &= ar * ar <= M * M
        hi = a[:, 2] - np.sqrt(np.where(good, M * M - ar * ar, 0.0))
        if check_limits:
            good &= (hi >= d.h_min - 1e-9) & (hi <= d.h_max + 1e-9)
        h[:, i] = np.where(good, hi, np.nan)
        ok &= good
    return h, ok


@functools.lru_cache(maxsize=4096)
def radius_at(d: Delta, z: float, angles: int = 180) -> float:
    """Radius of the largest disc at height z, centred on the axis, that is reachable
    all the way from the centre out (so a centre-to-edge path stays inside)."""
    if not reachable(d, (0.0, 0.0, z)):
        return 0.0
    th = np.linspace(0, 2 * math.pi, angles, endpoint=False)
    rmax = d.L + d.R_b
    radii = np.arange(0.0, rmax, 0.1)
    j, worst = _first_unreachable(d, z, radii, th)
    if j >= len(radii):
        return float(rmax)
    # refine between the last good and first bad radius along the limiting directions
    lo, hi = radii[j - 1], radii[j]
    while hi - lo > 1e-6:
        mid = (lo + hi) / 2
        pts = np.column_stack([mid * np.cos(worst), mid * np.sin(worst), np.full(len(worst), z)])
        lo, hi = (mid, hi) if ik_many(d, pts)[1].all() else (lo, mid)
    return float(lo)


def _first_unreachable(d: Delta, z: float, radii: np.ndarray, th: np.ndarray,
                       chunk: int = 64) -> tuple[int, np.ndarray]:
    """The first radius index at which some direction ``th`` is unreachable at height z
    (len(radii) if none is), and the directions unreachable there. Radii are tried outward
    a chunk at a time, so the ones beyond the first failure are never solved."""
    for start in range(0, len(radii), chunk):
        r = radii[start:start + chunk]
        R, T = np.meshgrid(r, th)
        P = np.column_stack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), np.full(R.size, z)])
        ok = ik_many(d, P)[1].reshape(R.shape)
        if not ok.all():
            first_bad = np.where(ok.all(axis=1), len(r), np.argmin(ok, axis=1))
            k = int(first_bad.min())
            return start + k, th[first_bad == k]
    return len(radii), th[:0]


def z_range(d: Delta) -> tuple[float, float]:
    """Heights of the platform centre reachable on the axis."""
    lo = fk(d, [d.h_min] * 3)[2]
    hi = fk(d, [d.h_max] * 3)[2]
    return float(lo), float(hi)


@functools.lru_cache(maxsize=64)
def widest_z(d: Delta, samples: int = 41) -> tuple[float, float]:
    """(z, radius) where the reachable disc is widest (the thesis's test-path height)."""
    z0, z1 = z_range(d)
    zs = np.linspace(z0, z1, samples)
    radii = [radius_at(d, z) for z in zs]
    i = int(np.argmax(radii))
    # refine around the best sample
    a, b = zs[max(0, i - 1)], zs[min(len(zs) - 1, i + 1)]
    for _ in range(20):
        m1, m2 = a + (b - a) / 3, b - (b - a) / 3
        if radius_at(d, m1) < radius_at(d, m2):
            a = m1
        else:
            b = m2
    z = (a + b) / 2
    return float(z), radius_at(d, z)


def workspace_points(d: Delta, step: float = 2.0) -> np.ndarray:
    """Reachable platform positions on a grid (the dome), mm."""
    z0, z1 = z_range(d)
    r = d.L + d.R_b
    xs = np.arange(-r, r + step, step)
    pts = []
    for z in np.arange(z0, z1 + step, step):
        for x in xs:
            for y in xs:
                if reachable(d, (x, y, z)):
                    pts.append((x, y, z))
    return np.array(pts)


@dataclass(frozen=True)
class KStudy:
    k: float
    z: float
    radius: float
    mean_deviation_mm: float
    max_deviation_mm: float
    feasible_points: int
    points: int
    infeasible: list  # indices along the path where the offset model cannot follow


def spiral(radius: float, z: float, turns: float = 3.0, n: int = 300) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)
    return np.column_stack([radius * t * np.cos(2 * math.pi * turns * t),
                            radius * t * np.sin(2 * math.pi * turns * t), np.full(n, z)])


def k_study(d: Delta, ks=(0.0, 3.0, 5.0, 7.0), turns: float = 3.0, n: int = 300) -> list[KStudy]:
    """The thesis's study of k (§4.4.1): a spiral test path from the centre to the edge of
    the standard delta's workspace, at the height where that workspace is widest. The
    actuator inputs are the standard delta's (its IK along the path); the same inputs
    drive the delta with offset k, and the deviation is how far its platform lands from
    the path. An input is infeasible for the offset delta when no platform position
    realises it or the position needs a parallelogram shear beyond the hinges' limit;
    the path is then cut short there."""
    std = d.with_k(0.0)
    z, radius = widest_z(std)
    path = spiral(radius * (1 - 1e-6), z, turns, n)
    commands = [ik(std, pnt) for pnt in path]
    out = []
    for k in ks:
        dk = d.with_k(k)
        devs, bad = [], []
        for j, (pnt, h) in enumerate(zip(path, commands, strict=True)):
            try:
                q = fk(dk, h)
                ik(dk, q)  # the offset delta's own limits (travel, shear)
            except Unreachable:
                bad.append(j)
                continue
            devs.append(float(np.linalg.norm(q - pnt)))
        devs_a = np.array(devs) if devs else np.array([np.nan])
        out.append(KStudy(k, z, radius, float(np.mean(devs_a)), float(np.max(devs_a)), len(devs), n, bad))
    return out
