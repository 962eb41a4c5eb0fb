"""``preview.png``: a contact sheet of every part as it lies on the bed."""

from __future__ import annotations

from pathlib import Path

from dashcad.export.printfiles import printed
from dashcad.render import Item, grid, render, save_png


def write_preview(parts: dict, params, path: Path, title: str, size: int = 300) -> None:
    images, labels = [], []
    for name in sorted(parts):
        pp = printed(parts[name])
        rgba = params.materials[pp.material].color
        images.append(render([Item(pp.vertices, pp.faces, tuple(rgba))], size, size, azimuth=130, elevation=-30,
                             floor=True))
        sx, sy, sz = pp.bbox_mm
        labels.append(f"{title}: {name} x{pp.quantity}  ({sx:.0f}x{sy:.0f}x{sz:.0f} mm)")
    save_png(grid(images, labels, cols=min(3, len(images))), path)
