"""Physical properties from geometry and material. Each derivation is one small function
with its formula in its docstring; units are stated in every name."""

from __future__ import annotations

import math

import numpy as np

from dashcad.model.model import Inertial


def mass_properties(vertices_mm: np.ndarray, faces: np.ndarray, density_g_cm3: float, fill: float) -> Inertial:
    """Exact mass, centre of mass and inertia of a closed mesh: mass = density * fill *
    volume, inertia scaled alike (the fill factor, printed plastic / solid volume, comes
    from the print model).

    Integrals over the solid by the divergence theorem, one signed tetrahedron (origin,
    a, b, c) per triangle (Eberly, "Polyhedral Mass Properties"). Written here rather than
    through trimesh only to keep trimesh's import (most of a second) off the build's
    critical path; tests check it against trimesh."""
    v = np.asarray(vertices_mm, dtype=np.float64)
    f = np.asarray(faces)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    d = np.einsum("ij,ij->i", a, np.cross(b, c))  # 6 x signed tetra volumes
    vol = d.sum() / 6.0
    com = (d[:, None] * (a + b + c)).sum(axis=0) / 24.0 / vol
    # second moments  integral x_i x_j dV, per tetra: d/120 * (sum_k p_ki p_kj + (sum_k p_ki)(sum_k p_kj))
    s = a + b + c
    second = (np.einsum("n,ni,nj->ij", d, a, a) + np.einsum("n,ni,nj->ij", d, b, b)
              + np.einsum("n,ni,nj->ij", d, c, c) + np.einsum("n,ni,nj->ij", d, s, s)) / 120.0
    rho = density_g_cm3 * fill / 1000.0  # g/mm^3
    mass = rho * vol
    # about the centre of mass: subtract vol * com com^T, then I = tr(S) E - S
    S = rho * (second - vol * np.outer(com, com))
    inertia = np.trace(S) * np.eye(3) - S
    return Inertial(float(mass), tuple(float(x) for x in com), inertia)


def box_inertial(size_mm, mass_g: float, centre_mm) -> Inertial:
    """Uniform box a x b x c: I_xx = m (b^2 + c^2) / 12, and cyclically."""
    a, b, c = size_mm
    I = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * mass_g / 12.0
    return Inertial(mass_g, tuple(float(x) for x in centre_mm), I)


def moved(inertial: Inertial, T: np.ndarray) -> Inertial:
    """The same body expressed in another frame: com' = R com + p, I' = R I R^T."""
    R, p = T[:3, :3], T[:3, 3]
    return Inertial(inertial.mass_g, tuple(R @ np.asarray(inertial.com_mm) + p), R @ inertial.inertia_g_mm2 @ R.T)


def combined(parts: list[Inertial]) -> Inertial:
    """Sum of bodies (parallel axis theorem): I = sum(I_i + m_i ((d.d) E - d d^T)),
    d = com_i - com."""
    m = sum(p.mass_g for p in parts)
    com = sum(p.mass_g * np.asarray(p.com_mm) for p in parts) / m
    I = np.zeros((3, 3))
    for p in parts:
        d = np.asarray(p.com_mm) - com
        I += p.inertia_g_mm2 + p.mass_g * (d @ d * np.eye(3) - np.outer(d, d))
    return Inertial(float(m), tuple(float(x) for x in com), I)


def inertia_is_physical(I: np.ndarray, rtol: float = 1e-9) -> bool:
    """Symmetric positive definite, principal moments obey the triangle inequality
    (I_a + I_b >= I_c for every ordering)."""
    I = np.asarray(I, dtype=float)
    if not np.allclose(I, I.T, atol=1e-12 * max(1.0, np.abs(I).max())):
        return False
    ev = np.linalg.eigvalsh(I)
    if ev.min() <= 0:
        return False
    a, b, c = sorted(ev)
    return a + b >= c * (1 - rtol)


def gap_closure_deg(gap_mm: float, lever_mm: float) -> float:
    """A gap of width g whose faces turn about a hinge at distance d from the surface
    where they first meet closes when each face has turned by atan(g / 2 / d):
    theta_max = 2 * atan(g / (2 d)). So a wider crease curls further."""
    return math.degrees(2.0 * math.atan(gap_mm / (2.0 * lever_mm)))


def crease_range_deg(width_mm: float, depth_mm: float, thickness_mm: float) -> float:
    """Crease (palmar slot) closing angle: the hinge axis runs mid-web, (depth + thickness)/2
    from the palmar surface, so theta_max = 2 atan(width / (depth + thickness))."""
    return gap_closure_deg(width_mm, (depth_mm + thickness_mm) / 2.0)


def mcp_range_deg(height_mm: float, half_extent_mm: float) -> float:
    """MCP cylinder: base and proximal faces, height h apart, meet at the finger's outer
    edge half_extent from the axis when the cylinder bends by 2 atan(h / (2 half_extent))."""
    return gap_closure_deg(height_mm, half_extent_mm)


def relief_range_deg(below_mm: float, above_mm: float, radius_mm: float) -> float:
    """MCP with palmar reliefs: each face is bevelled from the cylinder's palmar surface
    (radius r) on a plane through the bending axis, which lies ``below`` above the lower
    face and ``above`` below the upper one. The bevels meet flat when the joint has turned
    by atan(below / r) + atan(above / r): the reach of the faces no longer matters, only
    the cylinder's height and diameter."""
    return math.degrees(math.atan(below_mm / radius_mm) + math.atan(above_mm / radius_mm))


def beam_bending_stiffness_nmm(E_mpa: float, I_mm4: float, length_mm: float) -> float:
    """A short elastic beam bent by an end moment: k = E I / L (N*mm/rad)."""
    return E_mpa * I_mm4 / length_mm


def cylinder_second_moment_mm4(diameter_mm: float) -> float:
    """Solid circular section: I = pi d^4 / 64."""
    return math.pi * diameter_mm ** 4 / 64.0


def rect_second_moment_mm4(width_mm: float, thickness_mm: float) -> float:
    """Rectangular section bent across its thickness: I = b t^3 / 12."""
    return width_mm * thickness_mm ** 3 / 12.0


def mcp_stiffness_nmm(E_mpa: float, diameter_mm: float, height_mm: float) -> float:
    """MCP cylinder as a flexure: k = E (pi d^4 / 64) / h, the same about both axes."""
    return beam_bending_stiffness_nmm(E_mpa, cylinder_second_moment_mm4(diameter_mm), height_mm)


def crease_stiffness_nmm(E_mpa: float, finger_width_mm: float, web_mm: float, crease_width_mm: float) -> float:
    """The web behind a crease is a thin hinge b wide, t thick, as long as the crease:
    k = E (b t^3 / 12) / w."""
    return beam_bending_stiffness_nmm(E_mpa, rect_second_moment_mm4(finger_width_mm, web_mm), crease_width_mm)


def living_hinge_stiffness_nmm(E_mpa: float, width_mm: float, thickness_mm: float, length_mm: float) -> float:
    """Living hinge (local thinning t over length l, width b): k = E b t^3 / (12 l)."""
    return beam_bending_stiffness_nmm(E_mpa, rect_second_moment_mm4(width_mm, thickness_mm), length_mm)
