"""Convex covers: the convex pieces a part is built from, as data, checked before use.

Every dashcad part is CSG on convex primitives (prisms, cylinders, boxes, hulls), so its
builder knows, beside the solid, convex pieces whose union is that solid: a prism split
where a crease slot cuts it, the cylinder, the fingertip's hulls. No mesh-based tool can
recover that. A :class:`Cover` holds those pieces (each the convex hull of its points, in
the part's frame, mm). It is never trusted: :meth:`Cover.checked` measures the union
against the solid (:mod:`dashcad.geometry.deviation`) and says whether it is within the
tolerance, so a wrong or approximate cover is caught and replaced, not used.

Pieces no outside object can reach cost simulation time for nothing: :meth:`Cover.pruned`
drops pieces that lie inside another, and :meth:`Cover.within` merges pieces (least added
volume first) until a budget is met. Cavities never become pieces: a cover describes the
part's envelope (what a neighbour can touch), never its channels or holes.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from manifold3d import Manifold

from dashcad import frames
from dashcad.geometry.deviation import Fit, fit
from dashcad.geometry.solid import arrays

INSIDE_TOL_MM = 1e-6  # a point this close to a piece's face counts as on it


@dataclass(frozen=True, eq=False)
class Piece:
    """One convex piece: the convex hull of ``points`` (mm). A ``flexure`` piece is part of
    a compliant joint, named by its group (the links one printed flexure joins; "*": the
    group of the link that holds it; "": a rigid piece): bent, the flexure compresses, so
    it does not collide with its own group's pieces."""

    name: str
    points: np.ndarray
    flexure: str = ""

    @classmethod
    def of(cls, name: str, solid: Manifold, flexure: str = "") -> Piece:
        """The piece a convex solid is (its vertices; a non-convex solid becomes its hull,
        which the check then measures)."""
        return cls(name, arrays(solid)[0], flexure)

    def moved(self, T: np.ndarray) -> Piece:
        return Piece(self.name, frames.apply(T, self.points), self.flexure)

    @cached_property
    def hull(self) -> Manifold:
        return Manifold.hull_points(np.ascontiguousarray(self.points, dtype=float))

    @cached_property
    def volume(self) -> float:
        return self.hull.volume()

    @cached_property
    def _planes(self) -> tuple[np.ndarray, np.ndarray]:
        """Unit outward normals and offsets of the hull's faces."""
        v, f = arrays(self.hull)
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(n, axis=1)
        keep = norm > 0
        n = n[keep] / norm[keep, None]
        return n, np.einsum("ij,ij->i", n, tri[keep, 0])

    def contains(self, points: np.ndarray, tol_mm: float = INSIDE_TOL_MM) -> bool:
        """Whether every point lies in this piece (within ``tol_mm``)."""
        pts = np.asarray(points, dtype=float)
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        if (pts.min(axis=0) < lo - tol_mm).any() or (pts.max(axis=0) > hi + tol_mm).any():
            return False
        n, d = self._planes
        return bool(len(n)) and bool((pts @ n.T - d <= tol_mm).all())


@dataclass(frozen=True)
class Checked:
    """A cover measured against its solid: ``ok`` when within the tolerance."""

    cover: Cover
    fit: Fit
    ok: bool
    reason: str = ""  # why not, in words


@dataclass(frozen=True, eq=False)
class Cover:
    """Convex pieces whose union is meant to be a solid (``note``: what it approximates,
    if anything)."""

    pieces: tuple[Piece, ...]
    note: str = ""
    merged: int = field(default=0)  # pieces merged away to meet a budget

    @classmethod
    def of(cls, named: Iterable[tuple[str, Manifold]], note: str = "", flexure: str = "") -> Cover:
        return cls(tuple(Piece.of(n, s, flexure) for n, s in named if not s.is_empty()), note)

    def __add__(self, other: Cover) -> Cover:
        note = "; ".join(n for n in (self.note, other.note) if n)
        return Cover(self.pieces + other.pieces, note, self.merged + other.merged)

    def __len__(self) -> int:
        return len(self.pieces)

    def moved(self, T: np.ndarray) -> Cover:
        return Cover(tuple(p.moved(T) for p in self.pieces), self.note, self.merged)

    def grouped(self, group: str) -> Cover:
        """The same pieces, the flexures of the holding link's group ("*") named ``group``."""
        return Cover(tuple(Piece(p.name, p.points, group) if p.flexure == "*" else p for p in self.pieces),
                     self.note, self.merged)

    def solids(self) -> list[Manifold]:
        return [p.hull for p in self.pieces]

    def meshes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each piece's hull as (vertices, faces), mm."""
        return [arrays(s) for s in self.solids()]

    @property
    def flexures(self) -> tuple[str, ...]:
        """Each piece's flexure group ("" for rigid), in :meth:`meshes` order."""
        return tuple(p.flexure for p in self.pieces)

    def pruned(self) -> Cover:
        """Without the pieces that lie inside another piece of their kind (the first of
        equal ones stays; a rigid piece inside a flexure collides where the flexure does not)."""
        keep: list[Piece] = []
        for i, p in enumerate(self.pieces):
            inside = any(q.flexure == p.flexure and q.contains(p.points) and not (j > i and p.contains(q.points))
                         for j, q in enumerate(self.pieces) if j != i)
            if not inside:
                keep.append(p)
        return Cover(tuple(keep), self.note, self.merged)

    def within(self, budget: int) -> Cover:
        """At most ``budget`` pieces: merge the pair (of one kind: flexure pieces merge only
        with flexure pieces) whose hull adds the least volume over their union, repeatedly."""
        pieces = list(self.pieces)
        merged = self.merged
        costs: dict[tuple[int, int], tuple[float, Piece]] = {}
        while len(pieces) > max(1, budget):
            best = None
            for i in range(len(pieces)):
                for j in range(i + 1, len(pieces)):
                    if pieces[i].flexure != pieces[j].flexure:
                        continue
                    key = (id(pieces[i]), id(pieces[j]))
                    if key not in costs:
                        both = Piece(f"{pieces[i].name}+{pieces[j].name}",
                                     np.vstack([pieces[i].points, pieces[j].points]), pieces[i].flexure)
                        costs[key] = (both.volume - union_volume(pieces[i], pieces[j]), both)
                    cost, both = costs[key]
                    if best is None or cost < best[0] - 1e-9:
                        best = (cost, i, j, both)
            if best is None:  # one piece of each kind left: the budget cannot mix them
                break
            _, i, j, both = best
            pieces = [p for k, p in enumerate(pieces) if k not in (i, j)]
            pieces.insert(i, both)
            merged += 1
        return Cover(tuple(pieces), self.note, merged)

    def checked(self, solid: Manifold, deviation_mm: float, volume_pct: float, spacing_mm: float = 0.2,
                max_samples: int = 1500) -> Checked:
        """Measure the union against ``solid``: ok when neither surface lies more than
        ``deviation_mm`` outside the other and the volumes differ by at most
        ``volume_pct`` percent of the solid."""
        return self.judged(self.measured(solid, spacing_mm, max_samples), deviation_mm, volume_pct)

    def measured(self, solid: Manifold, spacing_mm: float = 0.2, max_samples: int = 1500) -> Fit:
        """The union against ``solid`` (no pieces: nothing of the solid is covered)."""
        if not self.pieces:
            return Fit(-100.0, 0.0, 100.0, 0.0, float("inf"), 0)
        return fit(self.solids(), solid, spacing_mm, max_samples)

    def judged(self, measured: Fit, deviation_mm: float, volume_pct: float) -> Checked:
        """The verdict on a measured fit of this cover."""
        if not self.pieces:
            return Checked(self, measured, False, "it has no pieces")
        problems = measured.problems(deviation_mm, volume_pct)
        return Checked(self, measured, not problems, "; ".join(problems))


def union_volume(a: Piece, b: Piece) -> float:
    """vol(a | b); a boolean only when their boxes overlap by more than a touch."""
    lo = np.maximum(a.points.min(axis=0), b.points.min(axis=0))
    hi = np.minimum(a.points.max(axis=0), b.points.max(axis=0))
    if (hi - lo <= INSIDE_TOL_MM).any():
        return a.volume + b.volume
    return (a.hull + b.hull).volume()
