"""Named poses of a model and headless pictures of it posed, through MuJoCo.

The picture is drawn from the simulation model itself (its MJCF, visual geoms only), so
what you see is what the simulator gets. Poses are fractions of each joint's range.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from dashcad.errors import DashcadError

POSES = {
    "home": {},
    "curl": {"mcp_fwd": 0.8, "pip": 0.95, "dip": 0.95},
    "fist": {"mcp_fwd": 1.0, "pip": 1.0, "dip": 1.0},
    "spread": {"mcp_side": 0.7},
    "pinch": {"th:mcp_fwd": 0.55, "th:pip": 0.6, "th:dip": 0.5, "if:mcp_fwd": 0.6, "if:pip": 0.5, "if:dip": 0.4},
}


def pose_qpos(model, pose: str) -> dict[str, float]:
    """Joint name -> value in the model's units (deg / mm) for a named pose."""
    if pose not in POSES:
        raise DashcadError(f"unknown pose '{pose}'\n  fix:  use one of: {', '.join(POSES)}")
    spec = POSES[pose]
    out = {}
    for j in model.joints:
        fid, fam = j.name.split("_", 1) if "_" in j.name else ("", j.name)
        frac = spec.get(f"{fid}:{fam}", spec.get(fam, 0.0) if not any(":" in k for k in spec) else 0.0)
        if fam == "mcp_side" and frac and fid in ("rf",):
            frac = -frac  # spread: ring goes the other way
        lo, hi = j.range
        out[j.name] = frac * (hi if frac >= 0 else -lo) if frac else 0.0
    return out


def compile_visual(model, look: bool = True):
    """Compile ``model``'s MJCF with its visual meshes only (no collision hulls) into an
    MjModel; ``look`` adds dashcad's picture lighting. The temporary files are removed
    once MuJoCo has read them."""
    import shutil

    import mujoco

    from dashcad.export.mjcf import mjcf
    from dashcad.export.simmeshes import visual_meshes, write_mesh_m
    from dashcad.render import look_xml
    tmp = Path(tempfile.mkdtemp(prefix="dashcad-model-"))
    try:
        for name in visual_meshes(model):
            write_mesh_m(tmp / "meshes" / "visual" / f"{name}.stl", *model.meshes[name])
        xml = mjcf(model, {})
        if look:
            head = xml.index(">", xml.index("<mujoco")) + 1
            xml = xml[:head] + look_xml() + xml[head:]
            xml = xml.replace("<worldbody>", '<worldbody><light pos="0.3 -0.4 0.8" dir="-0.3 0.4 -0.8" '
                              'directional="true" diffuse="0.5 0.5 0.5" castshadow="false"/>', 1)
        (tmp / "model.xml").write_text(xml)
        return mujoco.MjModel.from_xml_path(str(tmp / "model.xml"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def render_model(model, qpos_deg: dict[str, float] | None = None, width: int = 800, height: int = 800,
                 azimuth: float = 140.0, elevation: float = -15.0, distance_scale: float = 1.0,
                 part_colors: dict[str, tuple] | None = None) -> np.ndarray:
    """A shaded picture of ``model`` at ``qpos_deg`` (joint -> deg or mm); ``part_colors``
    recolours the geoms of printed parts (part -> rgba)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    from dashcad.units import deg_to_rad, mm_to_m
    m = compile_visual(model)
    m.vis.global_.offwidth, m.vis.global_.offheight = max(width, 640), max(height, 480)
    d = mujoco.MjData(m)
    for name, v in (qpos_deg or {}).items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid >= 0:
            slide = m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_SLIDE
            d.qpos[m.jnt_qposadr[jid]] = mm_to_m(v) if slide else deg_to_rad(v)
    for lk in model.links if part_colors else ():
        for i, vis in enumerate(lk.visuals):
            if vis.part in part_colors:
                g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{lk.name}_visual_{i}")
                m.geom_matid[g] = -1
                m.geom_rgba[g] = part_colors[vis.part]
    mujoco.mj_forward(m, d)
    lo = np.min(d.geom_xpos, axis=0) - m.geom_rbound.max()
    hi = np.max(d.geom_xpos, axis=0) + m.geom_rbound.max()
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (lo + hi) / 2
    cam.distance = 0.8 * np.linalg.norm(hi - lo) * distance_scale
    cam.azimuth, cam.elevation = azimuth, elevation
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = 0
    opt.geomgroup[2] = 1
    with mujoco.Renderer(m, height, width) as r:
        r.update_scene(d, camera=cam, scene_option=opt)
        return r.render().copy()
