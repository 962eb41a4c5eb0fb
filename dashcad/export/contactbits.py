"""Contact bits for a model with flexures (pieces of a printed compliant joint).

A flexure joins links; bent, it compresses, so its rigid stand-ins overlap each other and
the links it joins. Those pairs must not make contacts, while everything else collides:
the world, the other links, the same links' far ends folding back onto the joint. MuJoCo
collides two geoms when ``contype`` of one meets ``conaffinity`` of the other, so each geom
gets a kind bit as its type and the kinds it may touch as its affinity (symmetric):

- bit 0: the world (MuJoCo's default 1 / 1 geoms: floors, objects, a user's scene);
- bit 1: rigid geoms of links no flexure joins;
- per flexure group g: a bit for the rigid geoms of the links g joins and a bit for g's
  flexure geoms, which touch neither.
"""

from __future__ import annotations

from dashcad.errors import ExportError
from dashcad.export.simmeshes import Hull, collision_geoms
from dashcad.model.model import Link, Model

WORLD, RIGID = 1, 2
MAX_GROUPS = 14  # two bits each above the world and rigid bits: bits 0-29 (MuJoCo's ints are signed)


def hull_kind(model: Model, lk: Link, h: Hull) -> tuple[str, str]:
    """("flexure" | "joined" | "rigid", group)."""
    own = model.flexure_groups.get(lk.name, "")
    if h.flexure:
        return "flexure", (own or lk.name) if h.flexure == "*" else h.flexure
    return ("joined", own) if own else ("rigid", "")


def contact_bits(model: Model, collisions: dict[str, list[Hull]]) -> dict[tuple[str, str], tuple[int, int]]:
    """(kind, group) -> (contype, conaffinity) for every kind the model's geoms have; empty
    when the model has no flexure geoms (MuJoCo's defaults then apply)."""
    kinds = {hull_kind(model, lk, h) for lk in model.links for h, _ in collision_geoms(lk, collisions)}
    groups = sorted({g for k, g in kinds if k == "flexure"})
    if not groups:
        return {}
    if len(groups) > MAX_GROUPS:
        raise ExportError(f"{model.name}: {len(groups)} flexure groups, MuJoCo's contact bits hold {MAX_GROUPS}")
    joined = {g: 1 << (2 + 2 * i) for i, g in enumerate(groups)}
    flex = {g: 1 << (3 + 2 * i) for i, g in enumerate(groups)}
    every = WORLD | RIGID | sum(joined.values()) | sum(flex.values())
    out = {("rigid", ""): (RIGID, every)}
    for g in groups:
        out[("joined", g)] = (joined[g], every & ~flex[g])
        out[("flexure", g)] = (flex[g], every & ~flex[g] & ~joined[g])
    for k, g in kinds:
        if (k, g) not in out:  # rigid geoms of a link whose group has no flexure geom
            out[(k, g)] = (RIGID, every)
    return out
