"""Mesh files for simulation: binary STL in metres under meshes/visual and
meshes/collision, named after the mesh (shared by identical links)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad.export.stl import write_stl
from dashcad.model.model import Link, Model
from dashcad.units import mm_to_m


@dataclass(frozen=True)
class Hull:
    """One collision hull: its mesh (asset) name and, for a piece of a flexure, its group
    (:class:`~dashcad.geometry.cover.Piece`; "*": the group of the link it is on)."""

    mesh: str
    flexure: str = ""


def write_mesh_m(path: Path, vertices_mm: np.ndarray, faces: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_stl(path, mm_to_m(vertices_mm), faces, f"dashcad {path.stem} m")


def visual_meshes(model: Model) -> list[str]:
    """The names of the visual meshes a model uses, in link order."""
    names = []
    for lk in model.links:
        for v in lk.visuals:
            if v.mesh not in names:
                names.append(v.mesh)
    return names


def collision_geoms(lk: Link, collisions: dict[str, list[Hull]]) -> list[tuple[Hull, np.ndarray]]:
    """(hull mesh, T_link_mesh) of every collision geom of a link, in a fixed order: its
    decomposed envelope's hulls, then its rigid blocks' hulls."""
    sources = ([(lk.collision_mesh, lk.collision_T)] if lk.collision_mesh else []) + list(
        zip(lk.extra_hulls, lk.extra_hull_T, strict=True))
    return [(h, T) for env, T in sources for h in collisions.get(env, [])]


def has_flexures(lk: Link, collisions: dict[str, list[Hull]]) -> bool:
    return any(h.flexure for h, _ in collision_geoms(lk, collisions))
