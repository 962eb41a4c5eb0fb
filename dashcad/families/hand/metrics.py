"""Design metrics the thesis judges a hand by, measured on the built geometry.

* palm width: the palm part's extent across, halfway up the palm;
* hand length: from the crease below the palm (the palm's bottom edge, y = 0 of the palm
  frame) to the middle fingertip at the zero pose (Table 9.1's definition), by forward
  kinematics of the simulation model; hand index = palm width / hand length x 100;
* phalanx lengths between the joint planes; masses, filament and print time per part;
* fingertip workspace: the volume a fingertip sweeps over the joint ranges, estimated by
  sampling the joints on a grid and counting the voxels the tip visits;
* thumb opposability: the volume shared by the thumb tip's workspace and each finger's;
* finger strength by Table 5.3's protocol (``strength.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dashcad.fabrication.printed import part_estimate
from dashcad.fabrication.printmodel import filament_length_m
from dashcad.families.hand.model import hand_statics
from dashcad.families.hand.strength import finger_strength
from dashcad.model.chain import fk_grid_points, fk_points, joint_ranges_rad

VOXEL_MM = 3.0
GRID = 16  # samples per joint: 16^4 = 65536 per finger


OFFSET = 1 << 20  # voxel indices are packed 21 bits per axis, offset to be non-negative
MASK = (1 << 21) - 1


@dataclass(frozen=True, eq=False)
class Workspace:
    """The voxels a fingertip visits, as sorted packed keys (see :func:`voxel_keys`)."""

    keys: np.ndarray
    samples: int

    @property
    def volume_cm3(self) -> float:
        return len(self.keys) * VOXEL_MM ** 3 / 1000.0

    @property
    def voxels(self) -> frozenset:
        """The visited voxels' indices, as tuples."""
        k = self.keys
        idx = np.column_stack([k >> 42, (k >> 21) & MASK, k & MASK]) - OFFSET
        return frozenset(map(tuple, idx.tolist()))

    def shared(self, other: Workspace) -> int:
        """How many voxels both workspaces visit."""
        return len(np.intersect1d(self.keys, other.keys, assume_unique=True))


def workspace(model, finger: str, grid: int = GRID) -> Workspace:
    tip = next(s for s in model.sites if s.name == f"{finger}_tip")
    lim = joint_ranges_rad(model, tip.link)
    axes = [np.linspace(lo, hi, grid) for lo, hi in lim]
    pts = np.vstack([fk_grid_points(model, tip.link, tip.pos_mm, axes),
                     fk_points(model, tip.link, tip.pos_mm, np.zeros((1, len(axes))))])  # and the zero pose
    return Workspace(voxel_keys(pts, VOXEL_MM), len(pts))


def voxel_keys(pts_mm: np.ndarray, voxel_mm: float) -> np.ndarray:
    """The distinct voxels of points (n, 3) as sorted int64 keys, 21 bits per axis: one
    1-D sort instead of a row-wise unique."""
    idx = np.floor(pts_mm / voxel_mm).astype(np.int64) + OFFSET
    if len(idx) and (idx.min() < 0 or idx.max() > MASK):
        raise ValueError("workspace points beyond the voxel index range")
    return np.unique((idx[:, 0] << 42) | (idx[:, 1] << 21) | idx[:, 2])


def hand_length_mm(model) -> float:
    """Table 9.1's hand length: the crease below the palm (y = 0 of the palm frame) to the
    middle fingertip at the zero pose, by forward kinematics of the model."""
    tip = next(t for t in model.sites if t.name == "mf_tip")
    zero = np.zeros((1, len(joint_ranges_rad(model, tip.link))))
    return float(fk_points(model, tip.link, tip.pos_mm, zero)[0][1])


def hand_metrics(design, session=None) -> dict:
    p = design.params
    s = session or design.family.session(design)
    parts = s.parts()
    model = s.model()
    fl = s.layout().finger
    x0, _, x1, _ = _palm_extent(parts["palm"].solid, p.palm.height_mm / 2)
    palm_width = x1 - x0
    hand_length = hand_length_mm(model)
    per_part, filament = {}, {}
    total_mass = total_time = 0.0
    for name, part in sorted(parts.items()):
        _, est = part_estimate(part, p)
        per_part[name] = {"quantity": part.quantity, "mass_g": round(est.mass_g, 2),
                          "print_time_h": round(est.time_s / 3600, 2), "material": part.material}
        f = filament.setdefault(part.material, {"mass_g": 0.0, "length_m": 0.0})
        f["mass_g"] = round(f["mass_g"] + est.mass_g * part.quantity, 2)
        f["length_m"] = round(f["length_m"] + filament_length_m(est.extruded_mm3) * part.quantity, 2)
        total_mass += est.mass_g * part.quantity
        total_time += est.time_s * part.quantity
    ws = {f: workspace(model, f) for f in ("th", "if", "mf", "rf")}
    strong = finger_strength(model, hand_statics(p, s.layout()), p.rigid.motor.stall_torque_nm)
    ref = p.reference
    return {
        "design": design.name,
        "palm_width_mm": round(palm_width, 3),
        "hand_length_mm": round(hand_length, 3),
        "hand_index": round(100.0 * palm_width / hand_length, 2),
        "phalanges_mm": {"proximal": round(fl.z_pip - fl.z_mcp_top, 3), "middle": round(fl.z_dip - fl.z_pip, 3),
                         "distal": round(fl.z_end - fl.z_dip, 3)},
        "finger_length_mm": round(fl.length_mm, 3),
        "finger_strength_n": round(strong.force_n, 1),
        "finger_strength": {"gives_way": strong.gives_way, "per_joint_n": {k: round(v, 1) for k, v in
                                                                           strong.per_joint_n.items()},
                            "pull_direction_palm": [round(x, 3) for x in strong.direction_palm],
                            "method": "fist command, tip pulled along its uncurling path until a joint's cables "
                                      "need more than the stall tension"},
        "printed_mass_g": round(total_mass, 1),
        "model_mass_g": round(sum(lk.inertial.mass_g for lk in model.links), 1),
        "print_time_h": round(total_time / 3600, 1),
        "filament": filament,
        "parts": per_part,
        "workspace_cm3": {f: round(w.volume_cm3, 1) for f, w in ws.items()},
        "opposability_cm3": {f: round(ws["th"].shared(ws[f]) * VOXEL_MM ** 3 / 1000.0, 1)
                             for f in ("if", "mf", "rf")},
        "workspace_method": f"{GRID}^4 joint grid, {VOXEL_MM:g} mm voxels",
        "reference": {"palm_width_mm": ref.palm_width_mm, "hand_length_mm": ref.hand_length_mm,
                      "hand_index": ref.hand_index, "finger_length_mm": ref.finger_length_mm,
                      "finger_strength_n": ref.finger_strength_n,
                      "iteration_print_hours": ref.iteration_print_hours},
    }


def _palm_extent(solid, y: float) -> tuple[float, float, float, float]:
    """x and z extent of the palm's cross-section at height y (palm frame)."""
    sliced = solid.rotate((90.0, 0.0, 0.0)).slice(y)  # palm y -> z
    return sliced.bounds()


def compare_table(rows: list[dict]) -> str:
    """A side-by-side table like the thesis's Table 9.1 (computed value, thesis value)."""
    lines = [("", [m["design"] for m in rows])] + compare_cells(rows)
    w0 = max(len(r[0]) for r in lines)
    w = max(len(c) for r in lines for c in r[1])
    return "\n".join(f"{label:<{w0}}  " + "  ".join(f"{c:>{w}}" for c in cells) for label, cells in lines)


def compare_cells(rows: list[dict]) -> list[tuple[str, list[str]]]:
    """The rows of :func:`compare_table`: (label, one cell per design)."""
    def ref(m, key):
        v = m["reference"].get(key)
        return f" ({v:g})" if v is not None else ""
    lines: list[tuple[str, list[str]]] = []
    add = lines.append
    add(("palm width mm (Table 9.1)", [f"{m['palm_width_mm']:.1f}{ref(m, 'palm_width_mm')}" for m in rows]))
    add(("hand length mm (Table 9.1)", [f"{m['hand_length_mm']:.1f}{ref(m, 'hand_length_mm')}" for m in rows]))
    add(("hand index (Table 9.1)", [f"{m['hand_index']:.1f}{ref(m, 'hand_index')}" for m in rows]))
    for k in ("proximal", "middle", "distal"):
        add((f"{k} phalanx mm", [f"{m['phalanges_mm'][k]:.1f}" for m in rows]))
    add(("finger length mm (Table 5.3)", [f"{m['finger_length_mm']:.1f}{ref(m, 'finger_length_mm')}" for m in rows]))
    add(("finger strength N (Table 5.3)",
         [f"{m['finger_strength_n']:.1f}{ref(m, 'finger_strength_n')}" for m in rows]))
    add(("printed mass g", [f"{m['printed_mass_g']:.0f}" for m in rows]))
    add(("print time h, whole hand", [f"{m['print_time_h']:.0f}" for m in rows]))
    add(("thesis: hours printed that iteration", [f"{m['reference']['iteration_print_hours'] or '-'}" for m in rows]))
    for f in ("th", "if", "mf", "rf"):
        add((f"{f} tip workspace cm3", [f"{m['workspace_cm3'][f]:.0f}" for m in rows]))
    for f in ("if", "mf", "rf"):
        add((f"thumb-{f} overlap cm3", [f"{m['opposability_cm3'][f]:.1f}" for m in rows]))
    return lines


def details(m: dict) -> str:
    """Per-part masses and times and the filament totals of one design."""
    lines = ["", "per part (each copy):"]
    for name, p in m["parts"].items():
        lines.append(f"  {name:<16} x{p['quantity']:<3} {p['mass_g']:8.1f} g  ~{p['print_time_h']:5.1f} h"
                     f"  {p['material']}")
    for mat, f in m["filament"].items():
        lines.append(f"  filament {mat}: {f['mass_g']:.0f} g, {f['length_m']:.0f} m of 1.75 mm")
    lines.append(f"  workspace: {m['workspace_method']}")
    return "\n".join(lines)
