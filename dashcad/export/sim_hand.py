"""The hand's simulation outputs: sim/dash_<V>.urdf, sim/dash_<V>.xml, sim/scene.xml,
sim/actuation.yaml and sim/meshes/{visual,collision}/ (metres)."""

from __future__ import annotations

import math
from pathlib import Path

from dashcad.errors import ExportError
from dashcad.export import collision as col
from dashcad.export.actuation import write_actuation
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


def write_model_files(model, results, sim: Path, stem: str, compile_check) -> dict[str, list[str]]:
    collisions = {env: [hull_name(env, i) for i in range(len(r.hulls))] for env, r in results.items()}
    for name in visual_meshes(model):
        write_mesh_m(sim / "meshes" / "visual" / f"{name}.stl", *model.meshes[name])
    for env, r in results.items():
        for i, (v, f) in enumerate(r.hulls):
            write_mesh_m(sim / "meshes" / "collision" / f"{hull_name(env, i)}.stl", v, f)
    (sim / f"{stem}.urdf").write_text(urdf(model, collisions))
    (sim / f"{stem}.xml").write_text(mjcf(model, collisions))
    extent = 0.4
    (sim / "scene.xml").write_text(scene(f"{stem}.xml", model.name, model.T_world_root, extent))
    compile_check(sim / "scene.xml")
    return collisions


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


def write_hand_sim(session, out: Path, result) -> dict:
    design, opts, progress = session.design, session.opts, session.progress
    p = design.params
    progress("sim model", 0, 1)
    model = session.model()
    model.metadata["motor_speed"] = p.rigid.motor.no_load_speed_rpm * 2 * math.pi / 60
    progress("sim model", 1, 1)
    sim = out / "sim"
    sim.mkdir(parents=True, exist_ok=True)
    results = session._collision.results()
    results.update(rigid_hulls(model))
    for env, r in results.items():
        if r.method == "fallback":
            result.warnings.append(f"collision for {env}: {r.note}")
    result.collision_stats = {env: {"method": r.method, "hulls": len(r.hulls), "seconds": round(r.seconds, 3),
                                    "cached": r.cached} for env, r in results.items()}
    stem = f"dash_{design.name}"
    progress("writing sim", 0, 1)
    write_model_files(model, results, sim, stem, check_scene)
    write_actuation(sim / "actuation.yaml", model)
    progress("writing sim", 1, 1)
    total = sum(lk.inertial.mass_g for lk in model.links)
    return {
        "model": f"sim/{stem}.xml",
        "scene": "sim/scene.xml",
        "urdf": f"sim/{stem}.urdf",
        "actuation": "sim/actuation.yaml",
        "links": len(model.links),
        "joints": len(model.joints),
        "total_mass_kg": round(total / 1000.0, 6),
        "link_masses_g": {lk.name: round(lk.inertial.mass_g, 6) for lk in model.links},
        "tendon_source": model.metadata["tendon_source"],
        "collision": {env: {"method": r.method, "hulls": len(r.hulls), "excess_volume_pct": round(r.excess_pct, 3),
                            **({"note": r.note} if r.note else {})} for env, r in sorted(results.items())},
        "coacd": {**col.coacd_settings(p.sim.coacd), "version": col.coacd_version(),
                  "max_hulls": p.sim.coacd.max_hulls} if opts.collision == "coacd" else None,
        "joint_derivations": model.metadata["derivations"],
    }
