"""Headless shaded pictures with MuJoCo's own renderer (EGL, no display needed).

Items are triangle meshes in millimetres placed in a common frame; they are drawn in
metres so MuJoCo's default lighting and clipping apply. Used by ``dashcad render``, the
build's preview sheet and ``dashcad diff --png``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad.errors import ExportError


@dataclass(frozen=True)
class Item:
    vertices: np.ndarray  # (n, 3) mm, already placed
    faces: np.ndarray  # (m, 3)
    rgba: tuple[float, float, float, float]


def _mujoco():
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco
    return mujoco


def render(items: list[Item], width: int = 640, height: int = 480, azimuth: float = 135.0,
           elevation: float = -25.0, up_z: bool = True, floor: bool = False, fit: float = 1.0) -> np.ndarray:
    """Render ``items`` to an (height, width, 3) uint8 image."""
    mujoco = _mujoco()
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = max(width, 640)
    spec.visual.global_.offheight = max(height, 480)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.visual.headlight.specular = [0.1, 0.1, 0.1]
    spec.visual.rgba.haze = [1, 1, 1, 1]
    sky = spec.add_texture()
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1, sky.rgb2 = [1, 1, 1], [0.82, 0.86, 0.92]
    sky.width, sky.height = 64, 384
    lo = np.min([it.vertices.min(axis=0) for it in items], axis=0) / 1000
    hi = np.max([it.vertices.max(axis=0) for it in items], axis=0) / 1000
    centre, size = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    for i, it in enumerate(items):
        mesh = spec.add_mesh()
        mesh.name = f"m{i}"
        mesh.uservert = (np.asarray(it.vertices, dtype=float) / 1000).ravel().tolist()
        mesh.userface = np.asarray(it.faces, dtype=int).ravel().tolist()
        g = spec.worldbody.add_geom()
        g.type = mujoco.mjtGeom.mjGEOM_MESH
        g.meshname = mesh.name
        g.rgba = list(it.rgba)
    light = spec.worldbody.add_light()
    light.pos = [centre[0] + size, centre[1] - size, centre[2] + 2 * size]
    light.dir = list(-np.array([size, -size, 2 * size]) / np.linalg.norm([size, -size, 2 * size]))
    light.diffuse = [0.6, 0.6, 0.6]
    if floor:
        g = spec.worldbody.add_geom()
        g.type = mujoco.mjtGeom.mjGEOM_PLANE
        g.size = [size * 2, size * 2, 0.01]
        g.pos = [centre[0], centre[1], lo[2] - 1e-4]
        g.rgba = [0.85, 0.87, 0.9, 1]
    try:
        model = spec.compile()
    except Exception as e:  # noqa: BLE001 - MuJoCo raises plain ValueError
        raise ExportError(f"could not build the picture: {e}") from e
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = centre
    cam.distance = 1.15 * size * fit / np.tan(np.radians(45.0) / 2) / 2 + 1e-3
    cam.azimuth, cam.elevation = azimuth, elevation
    try:
        with mujoco.Renderer(model, height, width) as r:
            r.update_scene(data, camera=cam)
            return r.render().copy()
    except Exception as e:  # noqa: BLE001
        raise ExportError(f"headless rendering failed ({e}); MuJoCo needs EGL (Debian: libegl1, "
                          "libgl1-mesa-dri) or MUJOCO_GL=osmesa") from e


def save_png(image: np.ndarray, path: str | os.PathLike) -> None:
    from PIL import Image
    path = Path(path)
    try:
        Image.fromarray(image).save(path, format="PNG", optimize=False)
    except OSError as e:
        raise ExportError(f"cannot write {path}: {e.strerror or e}") from e


def grid(images: list[np.ndarray], labels: list[str], cols: int = 3, pad: int = 6) -> np.ndarray:
    """A contact sheet of equally sized images with a caption under each."""
    from PIL import Image, ImageDraw
    h, w = images[0].shape[:2]
    rows = (len(images) + cols - 1) // cols
    cap = 18
    sheet = Image.new("RGB", (cols * (w + pad) + pad, rows * (h + cap + pad) + pad), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (img, label) in enumerate(zip(images, labels, strict=True)):
        r, c = divmod(i, cols)
        x, y = pad + c * (w + pad), pad + r * (h + cap + pad)
        sheet.paste(Image.fromarray(img), (x, y))
        draw.text((x + 4, y + h + 2), label, fill=(20, 20, 20))
    return np.asarray(sheet)
