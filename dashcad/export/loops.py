"""sim/loops.yaml: the loop closures a URDF (a tree) cannot express, as pairs of frames the
URDF writer adds (see :func:`dashcad.export.urdf.loop_frames`); the MJCF closes them with
<connect> equalities."""

from __future__ import annotations

from pathlib import Path

import yaml

from dashcad.export.simmeshes import Hull
from dashcad.export.spec import SimOutput
from dashcad.export.urdf import loop_frames


def loops(out: SimOutput) -> dict:
    frames = {s.name: s for s in loop_frames(out.model)}
    rows = []
    for c in out.model.connects:
        a, b = frames[f"{c.name}_a"], frames[f"{c.name}_b"]
        rows.append({"name": c.name, "type": "connect", "frame_a": a.name, "link_a": a.link, "frame_b": b.name,
                     "link_b": b.link, "meaning": "frame_a and frame_b coincide (a ball joint closes the loop)"})
    return {"urdf": f"{out.stem}.urdf", "note": "URDF cannot close kinematic loops; each pair of frames below must "
            "coincide (MJCF closes them with <connect> equalities)", "loops": rows}


def write_loops(out: SimOutput, collisions: dict[str, list[Hull]], sim: Path) -> dict[str, str]:
    (sim / "loops.yaml").write_text(yaml.safe_dump(loops(out), sort_keys=False))
    return {"loops": "sim/loops.yaml"}


WRITERS = {"loops": write_loops}
