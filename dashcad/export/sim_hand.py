"""The hand's simulation outputs: sim/dash_<V>.urdf, sim/dash_<V>.xml, sim/scene.xml,
sim/actuation.yaml and sim/meshes/{visual,collision}/ (metres)."""

from __future__ import annotations

import math
from pathlib import Path

from dashcad.export import collision as col
from dashcad.export import simfiles as sf
from dashcad.export.actuation import write_actuation


def write_hand_sim(session, out: Path, result) -> dict:
    design, opts, progress = session.design, session.opts, session.progress
    p = design.params
    progress("sim model", 0, 1)
    model = session.model()
    model.metadata["motor_speed"] = p.rigid.motor.no_load_speed_rpm * 2 * math.pi / 60
    progress("sim model", 1, 1)
    sim = out / "sim"
    sim.mkdir(parents=True, exist_ok=True)
    results = session.collision_results()
    results.update(sf.rigid_hulls(model))
    for env, r in results.items():
        if r.method == "fallback":
            result.warnings.append(f"collision for {env}: {r.note}")
    result.collision_stats = {env: {"method": r.method, "hulls": len(r.hulls), "seconds": round(r.seconds, 3),
                                    "cached": r.cached} for env, r in results.items()}
    stem = f"dash_{design.name}"
    progress("writing sim", 0, 1)
    collisions = sf.collision_names(results)
    sf.write_meshes([model], results, sim)
    sf.write_urdf(model, collisions, sim / f"{stem}.urdf")
    sf.write_mjcf_and_scene(model, collisions, sim, stem, "scene.xml")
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
