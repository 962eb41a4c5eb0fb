"""The DASH hand pipeline."""

from __future__ import annotations

from dashcad.pipelines import Session


class HandSession(Session):
    def __init__(self, design, opts, progress):
        super().__init__(design, opts, progress)
        self._layout = None
        self._meshes = None
        self._collision = None

    def layout(self):
        from dashcad.parts.hand import hand_layout
        if self._layout is None:
            self._layout = hand_layout(self.design.params)
        return self._layout

    def build_parts(self) -> dict:
        from dashcad.parts.hand import hand_parts
        return hand_parts(self.design.params, self.layout())

    def meshes(self) -> dict:
        from dashcad.assembly.hand import hand_meshes
        if self._meshes is None:
            self._meshes = hand_meshes(self.design.params, self.layout(), self.parts())
        return self._meshes

    def model(self):
        """The kinematic model (no collision meshes)."""
        from dashcad.assembly.hand import hand_model
        if getattr(self, "_model", None) is None:
            d = self.design
            self._model = hand_model(d.params, f"dash_{d.name}", self.layout(), self.parts(), self.meshes())
        return self._model

    @property
    def poses(self):
        from dashcad.posed import POSES
        return tuple(POSES)

    def pose_qpos(self, pose: str) -> dict[str, float]:
        from dashcad.posed import pose_qpos
        return pose_qpos(self.model(), pose)

    def start_sim(self) -> None:
        from dashcad.assembly.hand import COLLISION_MESHES
        from dashcad.export import collision as col
        p, o = self.design.params, self.opts
        meshes = self.meshes()
        jobs = [col.Job(k, *meshes[k]) for k in COLLISION_MESHES]
        self._collision = col.start(jobs, p.sim.coacd, o.collision, o.jobs, o.cache_dir, self.progress)

    def write_sim(self, out, result) -> dict:
        from dashcad.export.sim_hand import write_hand_sim
        if self._collision is None:
            self.start_sim()
        return write_hand_sim(self, out, result)


Job = HandSession
