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


# the look of every dashcad picture: headlight and a pale gradient sky
HEADLIGHT = {"ambient": (0.4, 0.4, 0.4), "diffuse": (0.55, 0.55, 0.55), "specular": (0.08, 0.08, 0.08)}
SKY = ((1.0, 1.0, 1.0), (0.82, 0.86, 0.92))


def look_xml() -> str:
    """The same look as MJCF elements, for pictures drawn from a model's own XML."""
    h = " ".join(f'{k}="{" ".join(map(str, v))}"' for k, v in HEADLIGHT.items())
    return (f'<visual><headlight {h}/><rgba haze="1 1 1 1"/></visual><asset><texture type="skybox" '
            f'builtin="gradient" rgb1="{" ".join(map(str, SKY[0]))}" rgb2="{" ".join(map(str, SKY[1]))}" '
            'width="64" height="384"/></asset>')


def _mujoco():
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco
    return mujoco


def render(items: list[Item], width: int = 640, height: int = 480, azimuth: float = 135.0,
           elevation: float = -25.0, floor: bool = False, fit: float = 1.0) -> np.ndarray:
    """Render ``items`` together to an (height, width, 3) uint8 image."""
    return render_views([items], width, height, azimuth, elevation, floor, fit)[0]


def render_views(views: list[list[Item]], width: int = 640, height: int = 480, azimuth: float = 135.0,
                 elevation: float = -25.0, floor: bool = False, fit: float = 1.0) -> list[np.ndarray]:
    """One picture per view, all drawn by a single model and renderer (each view shows
    only its own items; the others are made invisible)."""
    mujoco = _mujoco()
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = max(width, 640)
    spec.visual.global_.offheight = max(height, 480)
    for k, v in HEADLIGHT.items():
        setattr(spec.visual.headlight, k, list(v))
    spec.visual.rgba.haze = [1, 1, 1, 1]
    sky = spec.add_texture()
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1, sky.rgb2 = list(SKY[0]), list(SKY[1])
    sky.width, sky.height = 64, 384
    geoms, boxes = [], []
    for vi, items in enumerate(views):
        lo = np.min([it.vertices.min(axis=0) for it in items], axis=0) / 1000
        hi = np.max([it.vertices.max(axis=0) for it in items], axis=0) / 1000
        boxes.append((lo, hi))
        ids = []
        for i, it in enumerate(items):
            mesh = spec.add_mesh()
            mesh.name = f"m{vi}_{i}"
            mesh.uservert = (np.asarray(it.vertices, dtype=float) / 1000).ravel().tolist()
            mesh.userface = np.asarray(it.faces, dtype=int).ravel().tolist()
            g = spec.worldbody.add_geom()
            g.type = mujoco.mjtGeom.mjGEOM_MESH
            g.meshname = mesh.name
            g.rgba = list(it.rgba)
            ids.append((f"g{vi}_{i}", tuple(it.rgba)))
            g.name = ids[-1][0]
        if floor:
            g = spec.worldbody.add_geom()
            g.type = mujoco.mjtGeom.mjGEOM_PLANE
            size = float(np.linalg.norm(hi - lo))
            g.size = [size * 2, size * 2, 0.01]
            g.pos = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2] - 1e-4]
            g.rgba = [0.85, 0.87, 0.9, 1]
            g.name = f"floor{vi}"
            ids.append((g.name, (0.85, 0.87, 0.9, 1.0)))
        geoms.append(ids)
    light = spec.worldbody.add_light()
    light.dir = [-0.4, 0.4, -0.8]
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    light.diffuse = [0.6, 0.6, 0.6]
    try:
        model = spec.compile()
    except Exception as e:  # noqa: BLE001 - MuJoCo raises plain ValueError
        raise ExportError(f"could not build the picture: {e}") from e
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    out = []
    try:
        with mujoco.Renderer(model, height, width) as r:
            for vi in range(len(geoms)):
                for vj, other in enumerate(geoms):
                    for name, rgba in other:
                        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
                        model.geom_rgba[gid] = rgba if vj == vi else (0, 0, 0, 0)
                lo, hi = boxes[vi]
                cam = mujoco.MjvCamera()
                cam.lookat[:] = (lo + hi) / 2
                cam.distance = 1.15 * float(np.linalg.norm(hi - lo)) * fit / np.tan(np.radians(45.0) / 2) / 2 + 1e-3
                cam.azimuth, cam.elevation = azimuth, elevation
                r.update_scene(data, camera=cam)
                out.append(r.render().copy())
    except Exception as e:  # noqa: BLE001
        raise ExportError(f"headless rendering failed ({e}); MuJoCo needs EGL (Debian: libegl1, "
                          "libgl1-mesa-dri) or MUJOCO_GL=osmesa") from e
    return out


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
