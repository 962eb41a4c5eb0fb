"""The DASH hand pipeline."""

from __future__ import annotations

from dashcad.parts.hand import hand_parts


def print_parts(design) -> dict:
    return hand_parts(design.params)


def print_warnings(design) -> list[str]:
    return []


def write_sim(design, out, opts, progress, result) -> dict:
    from dashcad.export.sim_hand import write_hand_sim
    return write_hand_sim(design, out, opts, progress, result)
