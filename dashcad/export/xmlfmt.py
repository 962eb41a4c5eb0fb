"""Small helpers shared by the URDF and MJCF writers: number formatting and pretty XML."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np


def num(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-15:
        return "0"
    return f"{x:.9g}"


def vec(v) -> str:
    return " ".join(num(x) for x in np.asarray(v, dtype=float).ravel())


def to_string(root: ET.Element) -> str:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"
