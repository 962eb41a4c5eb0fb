"""Mesh files for simulation: binary STL in metres under meshes/visual and
meshes/collision, named after the mesh (shared by identical links)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dashcad.export.stl import write_stl
from dashcad.units import mm_to_m


def write_mesh_m(path: Path, vertices_mm: np.ndarray, faces: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_stl(path, mm_to_m(vertices_mm), faces, f"dashcad {path.stem} m")


def visual_meshes(model) -> list[str]:
    names = []
    for lk in model.links:
        for v in lk.visuals:
            if v.mesh not in names:
                names.append(v.mesh)
    return names
