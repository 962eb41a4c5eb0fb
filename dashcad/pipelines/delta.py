"""The compliant delta pipeline (one delta or the two-delta gripper)."""

from __future__ import annotations

from dashcad.pipelines import Session


class DeltaSession(Session):
    def build_parts(self) -> dict:
        from dashcad.parts.delta import delta_parts
        return delta_parts(self.design.params)

    def print_warnings(self) -> list[str]:
        p = self.design.params
        out = []
        for key, t in (("leg.hinge_thickness_mm", p.leg.hinge_thickness_mm),
                       ("leg.side_hinge_thickness_mm", p.leg.side_hinge_thickness_mm)):
            if t < p.print.nozzle_mm:
                out.append(f"delta_top: {key} = {t} mm is thinner than the {p.print.nozzle_mm} mm nozzle: the "
                           f"hinges print as a single extrusion line (the {p.printer.name} prints lines down to "
                           f"{p.printer.min_line_mm} mm); enable thin-wall printing in the slicer (Cura: 'Print "
                           "Thin Walls', PrusaSlicer: 'Detect thin walls') or use a 0.25 mm nozzle")
            layers = t / p.print.layer_height_mm
            if key.startswith("leg.side") and abs(layers - round(layers)) > 0.05:
                out.append(f"delta_top: the side hinges ({t} mm) are {layers:.2f} layers of "
                           f"{p.print.layer_height_mm} mm; the slicer will round them")
        return out

    def meshes(self):
        from dashcad.assembly.delta import delta_meshes
        if getattr(self, "_meshes", None) is None:
            self._meshes = delta_meshes(self.design.params, self.parts())
        return self._meshes

    def model(self):
        from dashcad.assembly.delta import delta_model
        if getattr(self, "_model", None) is None:
            d = self.design
            self._model = delta_model(d.params, d.name, meshes=self.meshes(), parts=self.parts())
        return self._model

    @property
    def poses(self):
        from dashcad.assembly.delta import DELTA_POSES
        return DELTA_POSES

    def pose_qpos(self, pose: str) -> dict[str, float]:
        from dashcad.assembly.delta import joint_values, named_target
        from dashcad.errors import DashcadError
        if pose not in self.poses:
            raise DashcadError(f"unknown pose '{pose}' for a delta\n  fix:  use one of: {', '.join(self.poses)}")
        return joint_values(self.design.params, named_target(self.design.params, pose))

    def start_sim(self) -> None:
        from dashcad.export import collision as col
        meshes = self.meshes()
        # a delta's links are bars and plates: one convex hull each is the decomposition
        names = ("leg_tab", "leg_btail", "leg_beamA", "leg_beamB", "leg_ttail", "platform")
        self._collision = col.start([col.Job(k, *meshes[k]) for k in names], None, "hull",
                                    progress=self.progress)

    def write_sim(self, out, result) -> dict:
        from dashcad.export.sim_delta import write_delta_sim
        return write_delta_sim(self, out, result)


SESSION = DeltaSession
