"""The simulation target, shared by every family: collision meshes, visual meshes and
every format each :class:`~dashcad.export.spec.SimOutput` asks for, written under sim/,
and the manifest's summary of them."""

from __future__ import annotations

from pathlib import Path

from dashcad.export import WRITERS
from dashcad.export import collision as col
from dashcad.export.simmeshes import Hull, visual_meshes, write_mesh_m
from dashcad.export.spec import SimOutput
from dashcad.model.model import Model


def hull_name(env: str, i: int) -> str:
    return f"{env.removesuffix('_envelope')}_c{i}"


def rigid_hulls(models: list[Model], done=()) -> dict[str, col.Result]:
    """One convex hull for each rigid block of a link (no CoACD: they are boxes) that the
    family's collision jobs did not already answer (``done``)."""
    extra = []
    for model in models:
        for lk in model.links:
            for h in lk.extra_hulls:
                if h not in extra and h not in done:
                    extra.append(h)
    meshes = {name: mesh for m in models for name, mesh in m.meshes.items()}
    return col.decompose([col.Job(e, *meshes[e]) for e in extra], None, "hull")


def collision_names(results: dict[str, col.Result]) -> dict[str, list[Hull]]:
    return {env: [Hull(hull_name(env, i), r.flexures[i] if r.flexures else "") for i in range(len(r.hulls))]
            for env, r in results.items()}


def write_meshes(models: list[Model], results: dict[str, col.Result], sim: Path) -> None:
    done = set()
    for model in models:
        for name in visual_meshes(model):
            if name not in done:
                write_mesh_m(sim / "meshes" / "visual" / f"{name}.stl", *model.meshes[name])
                done.add(name)
    for env, r in results.items():
        for i, (v, f) in enumerate(r.hulls):
            write_mesh_m(sim / "meshes" / "collision" / f"{hull_name(env, i)}.stl", v, f)


def write_sim(outputs: list[SimOutput], results: dict[str, col.Result], sim: Path) -> tuple[dict, list[str]]:
    """Write every output; return the manifest's sim section and the warnings (a link
    whose decomposition fell back to its convex hull)."""
    sim.mkdir(parents=True, exist_ok=True)
    models = [o.model for o in outputs]
    results = {**results, **rigid_hulls(models, results)}
    collisions = collision_names(results)
    write_meshes(models, results, sim)
    files: dict[str, str] = {}
    for out in outputs:
        for key in out.writers:
            files.update(WRITERS[key](out, collisions, sim))
    warnings = [f"collision for {env}: {r.note}" for env, r in results.items() if r.method == "fallback"]
    return {**files, **model_summary(outputs[0].model), "collision": collision_summary(results)}, warnings


def model_summary(model: Model) -> dict:
    """The numbers of the main model that the manifest records."""
    out = {
        "links": len(model.links),
        "joints": len(model.joints),
        "total_mass_kg": round(sum(lk.inertial.mass_g for lk in model.links) / 1000.0, 6),
        "link_masses_g": {lk.name: round(lk.inertial.mass_g, 6) for lk in model.links},
        "joint_derivations": {j.cls: j.derivation for j in reversed(model.joints)},
    }
    if model.connects:
        out["loops_closed"] = len(model.connects)
    if model.transmission is not None:
        out["tendon_source"] = model.transmission.source
    return out


def collision_summary(results: dict[str, col.Result]) -> dict:
    """Per collision mesh: the method it got (construct, coacd, convex, hull, fallback),
    its hulls, and how they fit its envelope (volumes in percent of the envelope's,
    deviations in mm, the largest sampled), with a note where there is one."""
    out = {}
    for env, r in sorted(results.items()):
        fit = r.fit.summary() if r.fit is not None else {"excess_volume_pct": round(r.excess_pct, 3)}
        out[env] = {"method": r.method, "hulls": len(r.hulls), **fit, **({"note": r.note} if r.note else {})}
    return out
