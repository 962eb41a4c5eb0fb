"""The DASH hand pipeline."""

from __future__ import annotations

from dashcad.pipelines import Session


class HandSession(Session):
    def __init__(self, design, opts, progress):
        super().__init__(design, opts, progress)
        self._layout = None
        self._meshes = None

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
        """Start the collision decompositions as early as possible: the finger links'
        envelopes are cheap, so their jobs start before the palm is even built."""
        from dashcad.assembly.hand import COLLISION_MESHES, FINGER_LINKS
        from dashcad.export import collision as col
        from dashcad.parts.finger import link_solid
        from dashcad.parts.solid import arrays
        p, o = self.design.params, self.opts
        fl = self.layout().finger
        early = {f"finger_{k}_envelope": arrays(link_solid(fl, k, cavities=False)) for k in FINGER_LINKS}
        import os
        n = o.jobs or os.cpu_count() or 1
        # with two or more processes the palm (the slowest decomposition) gets one of its
        # own once it is built; the fingers use the others meanwhile
        first = col.start([col.Job(k, *v) for k, v in early.items()], p.sim.coacd, o.collision, max(1, n - 1),
                          o.cache_dir) if n > 1 else None
        if self._meshes is None:
            from dashcad.assembly.hand import hand_meshes
            self._meshes = hand_meshes(p, self.layout(), self.parts(), early)
        rest = [col.Job(k, *self._meshes[k]) for k in COLLISION_MESHES if n == 1 or k not in early]
        second = col.start(rest, p.sim.coacd, o.collision, 1, o.cache_dir)
        self._collision = col.Combined([b for b in (first, second) if b is not None], self.progress)

    def write_sim(self, out, result) -> dict:
        from dashcad.export.sim_hand import write_hand_sim
        return write_hand_sim(self, out, result)


SESSION = HandSession
