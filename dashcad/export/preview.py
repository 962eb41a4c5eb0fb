"""``preview.png``: every part as it lies on the bed, all drawn at one scale.

Each part is rendered from the same angle at the same camera distance (the one the largest
part needs to fill a tile), so a pulley looks as small beside the palm as it is; each
picture is then cropped around its part and the tiles are packed in rows, with the part's
name, count and size under it and a scale bar. Parts are outlined, so near-white soft parts
stand out from the floor. Thumbnails are cached by the part's canonical mesh hash (and
colour, size and scale), so a rebuild re-renders only the parts that changed.

The cache heals like the CoACD cache: an entry that fails its checksum or is not a picture
of the right size is reported once, deleted and redrawn."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad.errors import MachineError
from dashcad.export import cachefile
from dashcad.export.collision import default_cache_dir
from dashcad.fabrication.printed import printed
from dashcad.geometry.identity import canonical_hash
from dashcad.paths import describe_os_error
from dashcad.render import Item, fit_camera, render_views, save_png

VERSION = 3  # 3: entries carry a format record and a checksum
KIND = "thumbnail"
AZIMUTH, ELEVATION = 130.0, -30.0
FOVY = 45.0  # MuJoCo's default field of view
MIN_TILE = 170  # px: room for the caption under a small part
SHEET_WIDTH = 1400


def load_thumb(path: Path, key: str, size: int) -> np.ndarray:
    """A cached thumbnail, proven: (size, size, 3) bytes; else :class:`cachefile.Damaged`."""
    img = cachefile.load(path, KIND, VERSION, key).get("image")
    if img is None or img.shape != (size, size, 3) or img.dtype != np.uint8:
        raise cachefile.Damaged(f"it is not a {size} x {size} picture")
    return img


@dataclass(frozen=True)
class Tile:
    """What the sheet shows of one part: its mesh as it lies on the bed (mm) and its
    caption. Plain arrays, so a tile can be drawn in another process."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    rgba: tuple[float, ...]
    quantity: int
    bbox_mm: tuple[float, ...]


def tiles_of(parts: dict, params) -> list[Tile]:
    """The parts as the sheet draws them, by name."""
    out = []
    for n in sorted(parts):
        pp = printed(parts[n])
        out.append(Tile(n, pp.vertices, pp.faces, tuple(params.materials[pp.material].color), pp.quantity,
                        pp.bbox_mm))
    return out


GL_WORDS = ("opengl", "egl", "osmesa", "glfw", "mujoco_gl", "glgeterror", "mjr_makecontext", "gl context",
            "headless rendering")


def opengl_failure(e: BaseException) -> MachineError | None:
    """The message for a picture that failed because the machine has no usable OpenGL."""
    text = f"{type(e).__name__} {e}".lower()
    if isinstance(e, MachineError) or not any(w in text for w in GL_WORDS):
        return None
    return MachineError(f"cannot draw pictures: no usable OpenGL ({str(e)[:160]})\n"
                        "  fix:  install EGL (Debian: libegl1 libgl1-mesa-dri) and set MUJOCO_GL=egl, "
                        "or build with --no-preview")


def draw_preview(parts: dict, params, path: Path, title: str, cache_dir: Path | None = None) -> list[str]:
    """preview.png (see :func:`write_preview`) for a build: OpenGL and disk failures become
    a MachineError."""
    return draw_tiles(tiles_of(parts, params), path, title, cache_dir or default_cache_dir())


def draw_tiles(tiles: list[Tile], path: Path, title: str, cache_dir: Path) -> list[str]:
    """:func:`draw_sheet` with the build's error messages (what the helper process runs)."""
    try:
        return draw_sheet(tiles, path, title, cache_dir)
    except Exception as e:  # noqa: BLE001 - only OpenGL and disk failures are translated
        if isinstance(e.__cause__, OSError):  # the picture could not be saved (a full disk...)
            raise MachineError(describe_os_error(e.__cause__, "cannot write preview.png", "--out DIR")) from e
        gl = opengl_failure(e)
        if gl is None:
            raise
        raise gl from e


def write_preview(parts: dict, params, path: Path, title: str, cache_dir: Path | None = None,
                  size: int | None = None) -> list[str]:
    """Draw the sheet; returns the cache warnings (damaged or unwritable entries)."""
    return draw_sheet(tiles_of(parts, params), path, title, cache_dir or default_cache_dir(), size)


def draw_sheet(tiles: list[Tile], path: Path, title: str, cache_dir: Path, size: int | None = None) -> list[str]:
    """The sheet of ``tiles`` (see :func:`write_preview`), thumbnails through the cache in
    ``cache_dir``."""
    size = size or (240 if len(tiles) > 9 else 440)  # a study of many coupons: smaller tiles
    cache = Path(cache_dir) / "thumbs"
    fits = {t.name: fit_camera(t.vertices / 1000, AZIMUTH, ELEVATION, FOVY)[1] for t in tiles}
    far = max(fits.values())
    keys, images, todo, warnings = {}, {}, [], []
    for t in tiles:
        blob = f"{canonical_hash(t.vertices, t.faces)} {t.rgba} {size} {far:.9f} {VERSION}"
        keys[t.name] = hashlib.sha256(blob.encode()).hexdigest()
        f = cache / f"{keys[t.name]}.npz"
        if f.is_file():
            try:
                images[t.name] = load_thumb(f, keys[t.name], size)
                continue
            except (OSError, cachefile.Damaged) as e:
                warnings.append(cachefile.heal(f, str(e), f"thumbnail ({t.name})"))
        todo.append(t)
    if todo:
        cachefile.remove_stale_temps(cache)
        views = [[Item(t.vertices, t.faces, t.rgba)] for t in todo]
        drawn = render_views(views, size, size, azimuth=AZIMUTH, elevation=ELEVATION, floor=True, distance_m=far)
        for t, img in zip(todo, drawn, strict=True):
            images[t.name] = img
            warnings += _cache(cache, keys[t.name], img)
    crops = [_crop(images[t.name], fits[t.name] / far) for t in tiles]
    labels = [f"{t.name} x{t.quantity}  ({' x '.join(f'{s:.0f}' for s in t.bbox_mm)} mm)" for t in tiles]
    px_per_mm = size / (2 * far * 1000 * math.tan(math.radians(FOVY) / 2))
    save_png(sheet(crops, labels, title, px_per_mm), path)
    return sorted(set(warnings))


def _cache(cache: Path, key: str, img: np.ndarray) -> list[str]:
    try:
        cachefile.save(cache / f"{key}.npz", {"image": img}, KIND, VERSION, key)
        return []
    except OSError as e:  # an unwritable cache only costs time, but say so
        return [f"cannot write the thumbnail cache in {cache} ({e.strerror or e}): every build will redraw "
                "the preview; set --cache DIR (or $DASHCAD_CACHE) to a writable folder"]


def _crop(img: np.ndarray, fraction: float) -> np.ndarray:
    """The middle of a picture where a part fills ``fraction`` of the full width."""
    h, w = img.shape[:2]
    side = min(w, max(MIN_TILE, int(math.ceil(w * min(1.0, fraction * 1.06)))))
    x0, y0 = (w - side) // 2, (h - min(h, side)) // 2
    return img[y0:y0 + min(h, side), x0:x0 + side]


def sheet(tiles: list[np.ndarray], labels: list[str], title: str, px_per_mm: float, pad: int = 8) -> np.ndarray:
    """Tiles packed in rows (each with its caption), a title and a scale bar."""
    from PIL import Image, ImageDraw
    cap, head = 18, 24
    rows, row, x = [], [], pad
    for i, t in enumerate(tiles):
        if row and x + t.shape[1] + pad > SHEET_WIDTH:
            rows.append(row)
            row, x = [], pad
        row.append(i)
        x += t.shape[1] + pad
    rows.append(row)
    width = max(pad + sum(tiles[i].shape[1] + pad for i in r) for r in rows)
    heights = [max(tiles[i].shape[0] for i in r) for r in rows]
    height = head + sum(h + cap + pad for h in heights) + pad + 22
    out = Image.new("RGB", (max(width, 420), height), (255, 255, 255))
    draw = ImageDraw.Draw(out)
    draw.text((pad, 6), f"{title}: every part as printed, all at one scale", fill=(20, 20, 20))
    y = head
    for r, h in zip(rows, heights, strict=True):
        x = pad
        for i in r:
            t = tiles[i]
            out.paste(Image.fromarray(t), (x, y + h - t.shape[0]))
            draw.text((x + 2, y + h + 3), labels[i], fill=(20, 20, 20))
            x += t.shape[1] + pad
        y += h + cap + pad
    bar_mm = next((b for b in (100, 50, 20, 10, 5, 2) if b * px_per_mm <= 0.4 * max(width, 420)), 1)
    bar = int(round(bar_mm * px_per_mm))
    draw.rectangle((pad, height - 16, pad + bar, height - 10), fill=(30, 34, 40))
    draw.text((pad + bar + 8, height - 20), f"{bar_mm} mm (at the part's centre)", fill=(20, 20, 20))
    return np.asarray(out)
