"""The delta's simulation outputs: the single delta (closed chain), the two-delta gripper,
the reduced Cartesian model, each with a scene; the open-tree URDF with loop-closure
frames and sim/loops.yaml listing the loops."""

from __future__ import annotations

from pathlib import Path

import yaml

from dashcad.assembly.delta import cartesian_model, gripper_model
from dashcad.assembly.model import Site
from dashcad.export import simfiles as sf


def loop_frames(model) -> tuple[list[Site], list[dict]]:
    """Massless frames at both ends of every loop closure, and the sidecar's entries."""
    sites, loops = [], []
    for c in model.connects:
        a, b = f"{c.name}_a", f"{c.name}_b"
        sites += [Site(a, c.link1, c.pos1_mm), Site(b, c.link2, c.pos2_mm)]
        loops.append({"name": c.name, "type": "connect", "frame_a": a, "link_a": c.link1, "frame_b": b,
                      "link_b": c.link2, "meaning": "frame_a and frame_b coincide (a ball joint closes the loop)"})
    return sites, loops


def write_delta_sim(session, out: Path, result) -> dict:
    design, progress = session.design, session.progress
    p = design.params
    progress("sim model", 0, 1)
    delta = session.model()
    meshes = session.meshes()
    grip = gripper_model(p, f"{design.name}_gripper", meshes, session.parts())
    cart = cartesian_model(p, f"{design.name}_cartesian", meshes, session.parts())
    progress("sim model", 1, 1)
    sim = out / "sim"
    sim.mkdir(parents=True, exist_ok=True)
    results = session.collision_results()
    results.update(sf.rigid_hulls(delta))
    collisions = sf.collision_names(results)
    progress("writing sim", 0, 1)
    sf.write_meshes([delta, grip, cart], results, sim)
    stem = f"delta_{design.name}"
    sf.write_mjcf_and_scene(delta, collisions, sim, stem, "scene.xml", 0.25)
    sf.write_mjcf_and_scene(grip, collisions, sim, f"gripper_{design.name}", "gripper_scene.xml", 0.35)
    sf.write_mjcf_and_scene(cart, collisions, sim, f"cartesian_{design.name}", "cartesian_scene.xml", 0.25)
    # open tree for URDF: the loops are listed, not closed
    sites, loops = loop_frames(delta)
    delta.sites += sites
    sf.write_urdf(delta, collisions, sim / f"{stem}.urdf")
    delta.sites = [s for s in delta.sites if s not in sites]
    (sim / "loops.yaml").write_text(yaml.safe_dump({
        "urdf": f"{stem}.urdf", "note": "URDF cannot close kinematic loops; each pair of frames below must "
        "coincide (MJCF closes them with <connect> equalities)", "loops": loops}, sort_keys=False))
    progress("writing sim", 1, 1)
    return {
        "model": f"sim/{stem}.xml", "scene": "sim/scene.xml", "gripper": f"sim/gripper_{design.name}.xml",
        "cartesian": f"sim/cartesian_{design.name}.xml", "urdf": f"sim/{stem}.urdf", "loops": "sim/loops.yaml",
        "links": len(delta.links), "joints": len(delta.joints), "loops_closed": len(delta.connects),
        "total_mass_kg": round(sum(lk.inertial.mass_g for lk in delta.links) / 1000.0, 6),
        "home": delta.metadata,
        "collision": {env: {"method": r.method, "hulls": len(r.hulls)} for env, r in sorted(results.items())},
    }
