"""A printed part: its solid (part frame), material, quantity, print orientation and where
every copy sits on the assembly. Shared by every design family."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from manifold3d import Manifold

from dashcad import frames

# print orientations: part frame -> print frame (before dropping onto the bed)
UPRIGHT = np.eye(4)  # already z up
Y_UP = frames.from_rotation(frames.rot_x(90.0))  # part y -> print z


@dataclass(frozen=True, eq=False)  # identity: printed numbers are cached per part
class Part:
    name: str
    solid: Manifold  # part frame, mm
    material: str  # key into params.materials
    quantity: int
    R_print: np.ndarray  # orientation on the bed
    placements: tuple[np.ndarray, ...]  # T_palm_part of every copy
    note: str = ""
    thin_regions: tuple = ()  # regions meant to be thinner than a nozzle (living hinges), part frame
    infill: float | None = None  # overrides print.infill for this part

    def print_transform(self) -> np.ndarray:
        """T_print_part: oriented, resting on z = 0, centred on the bed origin."""
        lo, hi = _bbox_after(self.solid, self.R_print)
        centre = (lo + hi) / 2
        return frames.translation(-centre[0], -centre[1], -lo[2]) @ self.R_print


def _bbox_after(solid: Manifold, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from dashcad.parts.solid import arrays
    v, _ = arrays(solid)
    w = frames.apply(T, v)
    return w.min(axis=0), w.max(axis=0)


