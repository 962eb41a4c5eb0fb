"""Scores: success rate against force, its area (thesis eq. 7.2), Table 7.4-style tables
and a picture of the curves.

    M = (1 / F_max) * integral_0^F_max S(F) dF

over force levels F_k = k F_max / (L - 1), k = 0 .. L-1, as the trapezoidal sum
M = sum_k (S_k + S_k+1) / 2 / (L - 1) (the thesis: "approximated by discretized summation").
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from dashcad.families.hand.evaluate.config import TABLE_ORDER
from dashcad.families.hand.evaluate.episodes import OUTCOMES

SCOPE_NOTE = ("scope: scripted pick-and-hold (approach, close through the design's command map, lift, hold under "
              "the unknown force); the thesis's task also reorients the object in hand to a random goal, which needs "
              "a learned policy (the Policy plug-in) and is not scored here, so the numbers are not Table 7.4's task.")


def auc(forces_n: Sequence[float], rates: Sequence[float], f_max: float) -> float:
    """Eq. 7.2 by the trapezoidal rule over the given force levels (from 0 to f_max)."""
    f, s = np.asarray(forces_n, dtype=float), np.asarray(rates, dtype=float)
    if len(f) < 2 or abs(f[0]) > 1e-12 or abs(f[-1] - f_max) > 1e-9:
        raise ValueError("force levels must run from 0 to F_max")
    return float(np.sum((s[1:] + s[:-1]) / 2 * np.diff(f)) / f_max)


def level_stats(levels: list[list[dict]]) -> tuple[list[float], dict[str, list[int]]]:
    rates = [sum(o["result"] == "success" for o in lv) / len(lv) for lv in levels]
    reasons = {r: [sum(o["result"] == r for o in lv) for lv in levels] for r in OUTCOMES if r != "success"}
    return rates, reasons


def instance_score(name: str, scale: float, grasp: str, found: dict, forces_n, per_seed: dict, f_max: float) -> dict:
    """One instance's curves and AUC, per seed and averaged over the seeds."""
    seeds = {}
    for seed, levels in per_seed.items():
        rates, reasons = level_stats(levels)
        seeds[seed] = {"success_rate": [round(r, 6) for r in rates], "reasons": reasons, "trials": len(levels[0]),
                       "auc": round(auc(forces_n, rates, f_max), 6),
                       "episodes": [[o["result"] for o in lv] for lv in levels]}
    mean = np.mean([v["success_rate"] for v in seeds.values()], axis=0)
    return {"object": name, "scale": scale, "grasp": grasp, "chosen_candidate": found["chosen"],
            "probe_wins": found["probe_wins"], "probes_per_candidate": found["probes"],
            "grasp_links": found["grasps"][found["chosen"]]["links"],
            "forces_n": [round(float(f), 6) for f in forces_n], "success_rate": [round(float(r), 6) for r in mean],
            "auc": round(float(np.mean([v["auc"] for v in seeds.values()])), 6), "seeds": seeds}


def design_summary(rows: list[dict], seeds) -> dict:
    """Per object (scale 1x as Table 7.4, and the mean over scales), the design's score
    (mean AUC over every instance) per seed, and its spread over the seeds."""
    per_seed = {str(s): float(np.mean([r["seeds"][str(s)]["auc"] for r in rows])) for s in seeds}
    objects = {}
    for name in dict.fromkeys(r["object"] for r in rows):
        mine = [r for r in rows if r["object"] == name]
        one = [r["auc"] for r in mine if abs(r["scale"] - 1.0) < 1e-9]
        objects[name] = {"auc_1x": one[0] if one else None,
                         "auc_all_scales": round(float(np.mean([r["auc"] for r in mine])), 6)}
    ones = [v["auc_1x"] for v in objects.values() if v["auc_1x"] is not None]
    totals = {r: 0 for r in OUTCOMES}
    for r in rows:
        for s in r["seeds"].values():
            for k, v in s["reasons"].items():
                totals[k] += sum(v)
            totals["success"] += int(round(sum(s["success_rate"]) * s["trials"]))
    return {"objects": objects, "avg_1x": round(float(np.mean(ones)), 6) if ones else None,
            "score": round(float(np.mean(list(per_seed.values()))), 6), "score_per_seed": per_seed,
            "spread": round(max(per_seed.values()) - min(per_seed.values()), 6), "outcomes": totals}


def _cell(v) -> str:
    return "  -  " if v is None else f"{v:.2f}"


def table(reports: list[dict]) -> str:
    """Table 7.4 layout: one row per object (scale 1x), dashcad's AUC with the thesis's
    beside it in brackets, one column per design."""
    names = [n for n in TABLE_ORDER if any(n in r["objects"] for r in reports)]
    w = 14
    head = "object".ljust(10) + "".join(r["design"].rjust(w) for r in reports)
    lines = ["AUC of success rate against the unknown force (eq. 7.2); dashcad (thesis Table 7.4)", head]
    for n in names:
        cells = []
        for r in reports:
            o = r["objects"].get(n)
            ref = (r.get("thesis_table_7_4") or {}).get(n)
            v = o["auc_1x"] if o and o["auc_1x"] is not None else (o["auc_all_scales"] if o else None)
            cells.append((f"{_cell(v)} ({_cell(ref)})" if ref is not None else _cell(v)).rjust(w))
        lines.append(n.ljust(10) + "".join(cells))
    avg = []
    for r in reports:
        ref = r.get("thesis_table_7_4")
        ref_avg = float(np.mean([ref[n] for n in names])) if ref and all(n in ref for n in names) else None
        v = r["avg_1x"] if r["avg_1x"] is not None else r["score"]
        avg.append((f"{_cell(v)} ({_cell(ref_avg)})" if ref_avg is not None else _cell(v)).rjust(w))
    lines.append("avg".ljust(10) + "".join(avg))
    lines.append("all scales".ljust(10) + "".join(_score_cell(r).rjust(w) for r in reports))
    return "\n".join(lines)


def _score_cell(r: dict) -> str:
    s = f"{r['score']:.3f}"
    return s + (f" +-{r['spread'] / 2:.3f}" if len(r["seeds"]) > 1 else "")


def closing(reports: list[dict]) -> str:
    """Failure reasons, speed and the seed spread, one line per design, then the scope."""
    lines = []
    for r in reports:
        t = r["timing"]
        f = r["outcomes"]
        fails = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in f.items())
        seeds = r["seeds"]
        spread = (f"; spread over {len(seeds)} seeds {r['spread']:.3f} (scores "
                  + ", ".join(f"{v:.3f}" for v in r["score_per_seed"].values()) + ")") if len(seeds) > 1 else ""
        busy = t.get("machine_busy_pct")
        load = f", machine {busy['busy']:.0f} % busy, {busy['steal']:.0f} % stolen" if busy else ""
        lines.append(f"{r['design']}: {t['grasp_segments']} grasps and {t['episodes']} hold episodes in "
                     f"{t['wall_s']:.1f} s, {t['episodes_per_s']:.1f} holds/s, "
                     f"simulated {t['sim_to_wall']:.0f}x real time ({t['backend']}, {t['jobs']} jobs"
                     f"{', ' + str(t['cached_episodes']) + ' holds cached' if t['cached_episodes'] else ''}"
                     f"; load {t['load_avg_1min']:.1f}{load}); the {sum(f.values())} scored trials: {fails}{spread}")
    lines.append("'all scales' is the design's score: the mean AUC over every instance (objects x scales)")
    lines.append(SCOPE_NOTE)
    return "\n".join(lines)


PALETTE = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14), (23, 190, 207),
           (140, 86, 75), (227, 119, 194)]


def curves(reports: list[dict]) -> dict[str, list[tuple[str, list[float], list[float]]]]:
    """Per object: (label, forces, success rates) lines. Several designs: one line each
    (mean over the scales); one design: one line per scale."""
    out: dict[str, list] = {}
    names = [n for n in TABLE_ORDER if any(n in r["objects"] for r in reports)]
    for n in names:
        lines = []
        for r in reports:
            mine = [i for i in r["instances"] if i["object"] == n]
            if len(reports) > 1:
                mean = np.mean([i["success_rate"] for i in mine], axis=0)
                lines.append((r["design"], mine[0]["forces_n"], [float(v) for v in mean]))
            else:
                lines += [(f"{i['scale']:g}x", i["forces_n"], i["success_rate"]) for i in mine]
        out[n] = lines
    return out


def plot(reports: list[dict], path: Path) -> None:
    """Success rate against force, one panel per object (PNG)."""
    from PIL import Image, ImageDraw

    from dashcad.render import save_png
    panels = curves(reports)
    pw, ph, m = 360, 260, 44
    cols = min(3, len(panels))
    rows = -(-len(panels) // cols)
    img = Image.new("RGB", (max(cols * pw, 560), rows * ph + 48), (255, 255, 255))
    dr = ImageDraw.Draw(img)
    title = "success rate vs unknown external force (AUC: all scales): " + ", ".join(r["design"] for r in reports)
    dr.text((10, 10), title, fill=(0, 0, 0))
    labels = []
    for p, (name, lines) in enumerate(panels.items()):
        ox, oy = (p % cols) * pw, 48 + (p // cols) * ph
        x0, y0, x1, y1 = ox + m, oy + 20, ox + pw - 16, oy + ph - 34
        dr.rectangle((x0, y0, x1, y1), outline=(120, 120, 120))
        aucs = [r["objects"][name]["auc_all_scales"] for r in reports if name in r["objects"]]
        dr.text((x0, oy + 4), f"{name}   AUC " + " / ".join(f"{a:.2f}" for a in aucs), fill=(0, 0, 0))
        dr.text((ox + 4, y0 - 16), "success", fill=(80, 80, 80))
        fmax = max(f for _, fs, _ in lines for f in fs)
        for k in range(6):
            y = y1 - (y1 - y0) * k / 5
            dr.line((x0, y, x1, y), fill=(232, 232, 232))
            dr.text((ox + 8, y - 6), f"{k / 5:.1f}", fill=(80, 80, 80))
            x = x0 + (x1 - x0) * k / 5
            dr.text((x - 8, y1 + 4), f"{fmax * k / 5:.1f}", fill=(80, 80, 80))
        dr.text(((x0 + x1) // 2 - 20, y1 + 18), "force (N)", fill=(80, 80, 80))
        for i, (label, fs, rates) in enumerate(lines):
            col = PALETTE[i % len(PALETTE)]
            pts = [(x0 + (x1 - x0) * f / fmax, y1 - (y1 - y0) * s) for f, s in zip(fs, rates, strict=True)]
            dr.line(pts, fill=col, width=2)
            for x, y in pts:
                dr.ellipse((x - 2, y - 2, x + 2, y + 2), fill=col)
            if p == 0:
                labels.append((label, col))
    x, y = 10, 26
    for label, col in labels:
        dr.line((x, y + 6, x + 18, y + 6), fill=col, width=3)
        dr.text((x + 22, y), label, fill=(0, 0, 0))
        x += 30 + len(label) * 7
    save_png(np.asarray(img), path)
