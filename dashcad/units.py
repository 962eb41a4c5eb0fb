"""Unit conversions, in one place. Inside dashcad lengths are millimetres and angles
degrees (parameters, parts) until the export boundary, where URDF/MJCF use metres,
radians, kilograms and SI inertia."""

from __future__ import annotations

import math

import numpy as np

MM_PER_M = 1000.0


def mm_to_m(x):
    return np.asarray(x, dtype=float) / MM_PER_M if not isinstance(x, float | int) else x / MM_PER_M


def deg_to_rad(x):
    return math.radians(x) if isinstance(x, float | int) else np.radians(x)


def g_to_kg(x: float) -> float:
    return x / 1000.0


def g_mm2_to_kg_m2(x):
    """Inertia in g*mm^2 -> kg*m^2."""
    return np.asarray(x, dtype=float) * 1e-9


def mpa_to_pa(x: float) -> float:
    return x * 1e6
