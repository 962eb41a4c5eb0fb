"""Unit conversions, in one place. Inside dashcad lengths are millimetres, angles degrees,
masses grams, stiffness N*mm/rad (parameters, parts, the kinematic model) until the export
boundary, where URDF and MJCF take metres, radians, kilograms and SI inertia."""

from __future__ import annotations

import math

import numpy as np

MM_PER_M = 1000.0


def mm_to_m(x):
    """mm -> m, for scalars and arrays."""
    return x / MM_PER_M if isinstance(x, int | float) else np.asarray(x, dtype=float) / MM_PER_M


def deg_to_rad(x):
    return math.radians(x) if isinstance(x, int | float) else np.radians(x)


def g_to_kg(x: float) -> float:
    return x / 1000.0


def g_mm2_to_kg_m2(x):
    """Inertia in g*mm^2 -> kg*m^2."""
    return np.asarray(x, dtype=float) * 1e-9


def nmm_to_nm(x: float) -> float:
    """Torque or rotational stiffness: N*mm (/rad) -> N*m (/rad)."""
    return x / 1000.0


def n_per_mm_to_n_per_m(x: float) -> float:
    return x * 1000.0
