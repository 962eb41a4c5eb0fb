"""Writing and checking simulation files, shared by every family."""

from __future__ import annotations

from pathlib import Path

from dashcad.errors import ExportError
from dashcad.export import collision as col
from dashcad.export.mjcf import mjcf, scene
from dashcad.export.simmeshes import visual_meshes, write_mesh_m
from dashcad.export.urdf import urdf


def hull_name(env: str, i: int) -> str:
    return f"{env.removesuffix('_envelope')}_c{i}"


def rigid_hulls(model) -> dict:
    """One convex hull for each rigid block of a link (no CoACD: they are boxes)."""
    extra = []
    for lk in model.links:
        for h in lk.extra_hulls:
            if h not in extra:
                extra.append(h)
    return col.decompose([col.Job(e, *model.meshes[e]) for e in extra], None, "hull")


def collision_names(results) -> dict[str, list[str]]:
    return {env: [hull_name(env, i) for i in range(len(r.hulls))] for env, r in results.items()}


def write_meshes(models, results, sim: Path) -> None:
    done = set()
    for model in models:
        for name in visual_meshes(model):
            if name not in done:
                write_mesh_m(sim / "meshes" / "visual" / f"{name}.stl", *model.meshes[name])
                done.add(name)
    for env, r in results.items():
        for i, (v, f) in enumerate(r.hulls):
            write_mesh_m(sim / "meshes" / "collision" / f"{hull_name(env, i)}.stl", v, f)


def write_mjcf_and_scene(model, collisions, sim: Path, stem: str, scene_name: str, extent_m: float = 0.4) -> Path:
    (sim / f"{stem}.xml").write_text(mjcf(model, collisions))
    path = sim / scene_name
    path.write_text(scene(f"{stem}.xml", model.name, model.T_world_root, extent_m))
    check_scene(path)
    return path


def write_urdf(model, collisions, path: Path) -> None:
    path.write_text(urdf(model, collisions))


def check_scene(path: Path, steps: int = 200) -> None:
    """Compile the scene and step it at the home keyframe: no MuJoCo warnings, no NaN."""
    import os
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco
    import numpy as np
    try:
        m = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as e:
        raise ExportError(f"MuJoCo rejects {path.name}: {e}") from e
    d = mujoco.MjData(m)
    if m.nkey:
        mujoco.mj_resetDataKeyframe(m, d, 0)
    for _ in range(steps):
        mujoco.mj_step(m, d)
    bad = [mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number]
    if bad or not np.all(np.isfinite(d.qpos)):
        raise ExportError(f"{path.name} compiles but simulating it gives {', '.join(bad) or 'NaN'}")
