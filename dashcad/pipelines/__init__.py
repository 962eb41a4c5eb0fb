"""Per-family build sessions.

A session builds one design's pieces lazily and once: the print target and the sim
target share its parts, and slow background work (CoACD) starts as early as possible so
it overlaps the print files and the preview."""

from __future__ import annotations


class Session:
    def __init__(self, design, opts, progress):
        self.design, self.opts, self.progress = design, opts, progress
        self._parts = None
        self._collision = None

    def parts(self) -> dict:
        if self._parts is None:
            self._parts = self.build_parts()
        return self._parts

    def build_parts(self) -> dict:
        raise NotImplementedError

    def print_warnings(self) -> list[str]:
        return []

    def start_sim(self) -> None:
        """Start background work the sim target will need (optional)."""

    def collision_results(self) -> dict:
        """The collision decompositions started by start_sim (started now if need be)."""
        if self._collision is None:
            self.start_sim()
        return self._collision.results()

    def write_sim(self, out, result) -> dict:
        raise NotImplementedError

    poses: tuple[str, ...] = ()

    def pose_qpos(self, pose: str) -> dict[str, float]:
        """Joint values (deg / mm) of a named pose of the model."""
        raise NotImplementedError
