"""Headless shaded pictures with MuJoCo's own renderer (EGL, no display needed).

Items are triangle meshes in millimetres placed in a common frame; they are drawn in
metres so MuJoCo's default lighting and clipping apply. Used by the build's preview sheet.
A model is drawn from its own MJCF (visual geoms only), so what you see is what the
simulator gets: ``dashcad render`` and ``dashcad diff --png``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad import frames
from dashcad.errors import ExportError
from dashcad.export.mjcf import mjcf_tree
from dashcad.export.simmeshes import visual_meshes, write_mesh_m
from dashcad.export.xmlfmt import to_string
from dashcad.model.model import Model
from dashcad.mujoco_env import load_mujoco
from dashcad.paths import check_new_file
from dashcad.units import deg_to_rad, mm_to_m


@dataclass(frozen=True)
class Item:
    vertices: np.ndarray  # (n, 3) mm, already placed
    faces: np.ndarray  # (m, 3)
    rgba: tuple[float, float, float, float]


# parts coloured by what a diff says of them
COLOURS_BY_VERDICT = {"changed": (1.0, 0.55, 0.1, 1.0), "added": (0.2, 0.75, 0.3, 1.0),
                      "removed": (0.9, 0.2, 0.2, 1.0), "moved": (0.3, 0.55, 1.0, 1.0),
                      "identical": (0.78, 0.78, 0.8, 1.0)}

# the look of every dashcad picture: headlight, a blue-grey gradient sky and floor, mid-tone
# so that near-white soft parts and dark PLA both stand out (and every part is outlined)
HEADLIGHT = {"ambient": (0.4, 0.4, 0.4), "diffuse": (0.55, 0.55, 0.55), "specular": (0.08, 0.08, 0.08)}
SKY = ((0.86, 0.89, 0.93), (0.62, 0.67, 0.75))
FLOOR_RGBA = (0.66, 0.7, 0.77, 1.0)


def _words(v) -> str:
    return " ".join(map(str, v))


def add_look(root: ET.Element) -> None:
    """The same look as MJCF elements, for pictures drawn from a model's own MJCF."""
    visual = ET.Element("visual")
    ET.SubElement(visual, "headlight", {k: _words(v) for k, v in HEADLIGHT.items()})
    ET.SubElement(visual, "rgba", haze=_words((*SKY[0], 1.0)))
    asset = ET.Element("asset")
    ET.SubElement(asset, "texture", type="skybox", builtin="gradient", rgb1=_words(SKY[0]), rgb2=_words(SKY[1]),
                  width="64", height="384")
    root.insert(0, asset)
    root.insert(0, visual)
    world = root.find("worldbody")
    world.insert(0, ET.Element("light", pos="0.3 -0.4 0.8", dir="-0.3 0.4 -0.8", directional="true",
                               diffuse="0.5 0.5 0.5", castshadow="false"))


def _mujoco():
    return load_mujoco()


def eye_direction(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from the point looked at toward the eye (dashcad world, z up), for
    MuJoCo's camera angles (degrees; negative elevation looks down)."""
    a, e = np.radians(azimuth), np.radians(elevation)
    return -np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def three_direction(azimuth: float, elevation: float) -> tuple[float, float, float]:
    """The same direction in three.js / glTF axes (y up): (x, y, z) -> (x, z, -y)."""
    x, y, z = eye_direction(azimuth, elevation)
    return float(x), float(z), float(-y)


def view_basis(azimuth: float, elevation: float) -> np.ndarray:
    """Columns: the picture's right, its up, and the direction from the subject to the eye."""
    d = eye_direction(azimuth, elevation)
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.999 else np.array([0.0, 1.0, 0.0])
    right = np.cross(up, d)
    right /= np.linalg.norm(right)
    return np.column_stack([right, np.cross(d, right), d])


def framed_size(points: np.ndarray, azimuth: float, elevation: float, long_side: int,
                most: float = 2.0) -> tuple[int, int]:
    """(width, height) in pixels of a picture shaped like the points seen from these angles
    (their extent across and up the view), the longer side ``long_side``, at most ``most``
    times as long as the other: a tall hand gets a tall picture that it fills."""
    q = _rows_times(np.asarray(points, dtype=float).reshape(-1, 3), view_basis(azimuth, elevation))
    w, h = np.ptp(q[:, 0]), np.ptp(q[:, 1])
    aspect = float(np.clip(w / h if h > 0 else 1.0, 1.0 / most, most))
    short = int(2 * round(long_side * min(aspect, 1.0 / aspect) / 2))
    return (long_side, short) if aspect >= 1.0 else (short, long_side)


def fit_camera(points: np.ndarray, azimuth: float, elevation: float, fovy_deg: float = 45.0,
               aspect: float = 1.0, margin: float = 1.04) -> tuple[np.ndarray, float]:
    """(look-at point, distance) of a perspective camera at these angles that just fits
    every point (mm or m) in the picture: centred on the points' extent across the view,
    backed off until each is inside both half-angles, then ``margin`` further."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    B = view_basis(azimuth, elevation)
    q = _rows_times(p, B)
    c = B @ ((q.min(axis=0) + q.max(axis=0)) / 2)
    r = _rows_times(p - c, B)
    ty = np.tan(np.radians(fovy_deg) / 2)
    tx = ty * aspect
    dist = float(np.max(np.maximum(r[:, 2] + np.abs(r[:, 0]) / tx, r[:, 2] + np.abs(r[:, 1]) / ty)))
    return c, max(dist * margin, 1e-6)


def hull_vertices(points: np.ndarray) -> np.ndarray:
    """The points on their convex hull (those that can be extreme in any direction)."""
    from dashcad.geometry.primitives import hull
    return np.asarray(hull(np.reshape(points, (-1, 3))).to_mesh64().vert_properties[:, :3], dtype=float)


def _rows_times(p: np.ndarray, M: np.ndarray) -> np.ndarray:
    """p @ M for many rows of 3 (einsum: no BLAS thread pool to wake for a 3 x 3 product)."""
    return np.einsum("ij,jk->ik", p, M)


def outline(image: np.ndarray, ids: np.ndarray, rgb=(38, 44, 54), alpha: float = 0.75) -> np.ndarray:
    """Darken the pixels where the object under them changes (silhouettes and the seams
    between parts): light parts stay visible on a light floor."""
    edge = np.zeros(ids.shape, bool)
    edge[:, :-1] |= ids[:, :-1] != ids[:, 1:]
    edge[:-1, :] |= ids[:-1, :] != ids[1:, :]
    out = image.astype(np.float32)
    out[edge] = out[edge] * (1 - alpha) + np.asarray(rgb, np.float32) * alpha
    return out.round().astype(np.uint8)


def _draw(r, data, cam, opt=None, lines: bool = True) -> np.ndarray:
    """Colour picture, outlined with a segmentation pass of the same scene."""
    r.update_scene(data, camera=cam, scene_option=opt) if opt is not None else r.update_scene(data, camera=cam)
    img = r.render().copy()
    if not lines:
        return img
    r.enable_segmentation_rendering()
    try:
        seg = r.render()[:, :, 0].copy()
    finally:
        r.disable_segmentation_rendering()
    return outline(img, seg)


def render(items: list[Item], width: int = 640, height: int = 480, azimuth: float = 135.0,
           elevation: float = -25.0, floor: bool = False, fit: float = 1.0) -> np.ndarray:
    """Render ``items`` together to an (height, width, 3) uint8 image."""
    return render_views([items], width, height, azimuth, elevation, floor, fit)[0]


def render_views(views: list[list[Item]], width: int = 640, height: int = 480, azimuth: float = 135.0,
                 elevation: float = -25.0, floor: bool = False, fit: float = 1.0,
                 uniform: bool = False, distance_m: float | None = None) -> list[np.ndarray]:
    """One picture per view, all drawn by a single model and renderer (each view shows
    only its own items; the others are made invisible). Each view is framed to fill its
    picture; ``uniform`` frames every view at the distance the largest one needs, so all
    pictures share one scale (millimetres per pixel at the look-at point); ``distance_m``
    sets that distance (see :func:`fit_camera`)."""
    mujoco = _mujoco()
    spec = _picture_spec(mujoco, width, height)
    views_added = [_add_view(mujoco, spec, vi, items, floor) for vi, items in enumerate(views)]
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
    fovy = float(model.vis.global_.fovy)
    cams = [fit_camera(np.vstack([it.vertices for it in items]) / 1000, azimuth, elevation, fovy, width / height,
                       1.04 * fit) for items in views]
    far = distance_m or max(dist for _, dist in cams)
    out = []
    try:
        with mujoco.Renderer(model, height, width) as r:
            for vi, (lookat, dist) in enumerate(cams):
                for vj, (ids, _) in enumerate(views_added):
                    for name, rgba in ids:
                        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
                        model.geom_rgba[gid] = rgba if vj == vi else (0, 0, 0, 0)
                cam = mujoco.MjvCamera()
                cam.lookat[:] = lookat
                cam.distance = far if uniform or distance_m else dist
                cam.azimuth, cam.elevation = azimuth, elevation
                out.append(_draw(r, data, cam))
    except Exception as e:  # noqa: BLE001
        raise ExportError(f"headless rendering failed ({e}); MuJoCo needs EGL (Debian: libegl1, "
                          "libgl1-mesa-dri) or MUJOCO_GL=osmesa") from e
    return out


def _picture_spec(mujoco, width: int, height: int):
    """An empty MjSpec with dashcad's picture look."""
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = max(width, 640)
    spec.visual.global_.offheight = max(height, 480)
    # a fixed scene size (clip planes, shadows): a view is drawn the same whatever else is
    # in the batch, so a cached thumbnail equals a freshly drawn one
    spec.stat.extent, spec.stat.center = 1.0, [0.0, 0.0, 0.0]
    for k, v in HEADLIGHT.items():
        setattr(spec.visual.headlight, k, list(v))
    spec.visual.rgba.haze = [*SKY[0], 1.0]
    sky = spec.add_texture()
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1, sky.rgb2 = list(SKY[0]), list(SKY[1])
    sky.width, sky.height = 64, 384
    return spec


def _add_view(mujoco, spec, vi: int, items: list[Item], floor: bool):
    """Add one view's meshes (and floor); returns ([(geom name, rgba)], (lo, hi) in m)."""
    lo = np.min([it.vertices.min(axis=0) for it in items], axis=0) / 1000
    hi = np.max([it.vertices.max(axis=0) for it in items], axis=0) / 1000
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
        g.name = f"g{vi}_{i}"
        ids.append((g.name, tuple(it.rgba)))
    if floor:
        g = spec.worldbody.add_geom()
        g.type = mujoco.mjtGeom.mjGEOM_PLANE
        size = float(np.linalg.norm(hi - lo))
        g.size = [size * 20, size * 20, 0.01]  # past the picture's edges at any scale
        g.pos = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2] - 1e-4]
        g.rgba = list(FLOOR_RGBA)
        g.name = f"floor{vi}"
        ids.append((g.name, FLOOR_RGBA))
    return ids, (lo, hi)


def checked_png_path(path: str) -> Path:
    """Fail early (before any work) if a picture cannot be written at ``path``."""
    return checked_path(path, ".png")


def checked_path(path: str, suffix: str) -> Path:
    """Fail early (before any work) if a ``suffix`` file cannot be written at ``path``."""
    return check_new_file(path, suffix)


def save_png(image: np.ndarray, path: str | os.PathLike) -> None:
    from PIL import Image
    path = Path(path)
    try:
        Image.fromarray(image).save(path, format="PNG", optimize=False)
    except OSError as e:
        raise ExportError(f"cannot write {path}: {e.strerror or e}") from e


def compile_visual(model: Model, look: bool = True):
    """Compile ``model``'s MJCF with its visual meshes only (no collision hulls) into an
    MjModel; ``look`` adds dashcad's picture lighting. The temporary files are removed
    once MuJoCo has read them."""
    mujoco = _mujoco()
    tmp = Path(tempfile.mkdtemp(prefix="dashcad-model-"))
    try:
        for name in visual_meshes(model):
            write_mesh_m(tmp / "meshes" / "visual" / f"{name}.stl", *model.meshes[name])
        root = mjcf_tree(model, {})
        if look:
            add_look(root)
        (tmp / "model.xml").write_text(to_string(root))
        return mujoco.MjModel.from_xml_path(str(tmp / "model.xml"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


DEFAULT_VIEW = (135.0, -20.0)
# camera angles tried when a model has repeated sub-chains: every 30 degrees around, two heights
CANDIDATE_VIEWS = tuple((float(az), float(el)) for el in (-20, -35) for az in range(135, 495, 30))


def _posed(model: Model, qpos_deg: dict[str, float] | None):
    """The model's visual MJCF compiled, posed at ``qpos_deg`` (deg / mm), forward-run."""
    mujoco = _mujoco()
    m = compile_visual(model)
    d = mujoco.MjData(m)
    for name, v in (qpos_deg or {}).items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid >= 0:
            slide = m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_SLIDE
            d.qpos[m.jnt_qposadr[jid]] = mm_to_m(v) if slide else deg_to_rad(v)
    mujoco.mj_forward(m, d)
    return m, d


def _visual_geoms(m) -> list[int]:
    return [g for g in range(m.ngeom) if m.geom_group[g] == 2 and m.geom_dataid[g] >= 0]


def _world_vertices(m, d, geoms: list[int]) -> np.ndarray:
    """Every vertex of the given mesh geoms in the world (m), as posed in ``d``."""
    pts = []
    for g in geoms:
        mid = m.geom_dataid[g]
        v = m.mesh_vert[m.mesh_vertadr[mid]:m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
        pts.append(d.geom_xpos[g] + v @ d.geom_xmat[g].reshape(3, 3).T)
    return np.vstack(pts)


def _visual_option():
    mujoco = _mujoco()
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = 0
    opt.geomgroup[2] = 1
    return opt


def posed_visuals(model: Model, qpos_deg: dict[str, float] | None = None) -> list[tuple[np.ndarray, object, str]]:
    """(T_world_mesh, MeshRef, link name) of every visual, the joints at ``qpos_deg``
    (deg / mm; missing joints at zero), by the same transforms the MJCF writer exports."""
    q = qpos_deg or {}
    T_world: dict[str, np.ndarray] = {}
    out = []
    for lk in model.links:
        T = (model.T_world_root if lk.parent is None else T_world[lk.parent]) @ lk.T_parent_link
        j = lk.joint
        if j is not None and q.get(j.name):
            axis = np.asarray(j.axis, float) / np.linalg.norm(j.axis)
            if j.kind == "hinge":
                K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
                a = np.radians(q[j.name])
                M = frames.from_rotation(np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K)
            else:
                M = frames.translation(*(axis * q[j.name]))
            T = T @ M
        T_world[lk.name] = T
        out += [(T @ vis.T_link_mesh, vis, lk.name) for vis in lk.visuals]
    return out


def _surface_samples(model: Model, qpos_deg, n: int = 20000) -> tuple[np.ndarray, np.ndarray]:
    """Points spread over the posed visuals by area (a fixed seed: the same every time),
    and the index in ``model.groups`` of the link each lies on (-1: none)."""
    tris, group = [], []
    for T, vis, link in posed_visuals(model, qpos_deg):
        v, f = model.meshes[vis.mesh]
        tris.append(frames.apply(T, v)[np.asarray(f)])
        head = link.split("_", 1)[0]
        group.append(model.groups.index(head) if "_" in link and head in model.groups else -1)
    counts = [len(t) for t in tris]
    tri = np.concatenate(tris)
    gid = np.repeat(group, counts)
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    rng = np.random.default_rng(0)
    pick = rng.choice(len(tri), size=n, p=area / area.sum())
    u, v = rng.random((2, n))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = tri[pick]
    pts = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    return pts, gid[pick]


def visible_counts(points: np.ndarray, labels: np.ndarray, azimuth: float, elevation: float,
                   n_labels: int, size: int = 64, fovy_deg: float = 45.0,
                   extremes: np.ndarray | None = None) -> np.ndarray:
    """How many cells of a size x size picture each label wins, seen from these angles:
    the nearest point in each cell wins it (a z-buffer of points). The camera is fitted to
    ``extremes`` (the points' convex hull vertices, which decide the fit) when given."""
    lookat, dist = fit_camera(points if extremes is None else extremes, azimuth, elevation, fovy_deg)
    d = eye_direction(azimuth, elevation)
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.999 else np.array([0.0, 1.0, 0.0])
    right = np.cross(up, d)
    right /= np.linalg.norm(right)
    u = np.cross(d, right)
    rel = _rows_times(points - (lookat + d * dist), np.column_stack([right, u, d]))
    depth = -rel[:, 2]
    t = np.tan(np.radians(fovy_deg) / 2) * depth
    px = np.clip(((rel[:, 0] / t + 1) / 2 * size).astype(int), 0, size - 1)
    py = np.clip(((rel[:, 1] / t + 1) / 2 * size).astype(int), 0, size - 1)
    cell = py * size + px
    best = np.full(size * size, np.inf)  # the nearest depth in each cell
    np.minimum.at(best, cell, depth)
    cand = np.flatnonzero(depth == best[cell])
    win = np.full(size * size, len(points))  # of the nearest, the first point (as a stable sort would keep)
    np.minimum.at(win, cell[cand], cand)
    first = win[win < len(points)]
    return np.bincount(labels[first] + 1, minlength=n_labels + 1)[1:]


def choose_view(model: Model, qpos_deg: dict[str, float] | None = None) -> tuple[float, float]:
    """The camera angles that show each repeated sub-chain of the model (the hand's
    fingers) best: of :data:`CANDIDATE_VIEWS`, the one in whose picture every group wins
    the most visible area (the sum of the logs, so a finger hidden behind another costs
    more than a larger palm gains); :data:`DEFAULT_VIEW` for a model without groups.
    Geometry only (no renderer): the same answer on every machine."""
    if not model.groups:
        return DEFAULT_VIEW
    pts, gid = _surface_samples(model, qpos_deg)
    extremes = hull_vertices(pts)  # a camera's fit is a maximum of linear functions: decided on the hull
    best, best_score = DEFAULT_VIEW, -np.inf
    for az, el in CANDIDATE_VIEWS:
        score = float(np.sum(np.log1p(visible_counts(pts, gid, az, el, len(model.groups), extremes=extremes))))
        if score > best_score + 1e-9:
            best, best_score = (az % 360.0, el), score
    return best


def render_model(model: Model, qpos_deg: dict[str, float] | None = None, width: int = 800, height: int = 800,
                 azimuth: float | None = None, elevation: float | None = None, distance_scale: float = 1.0,
                 part_colors: dict[str, tuple] | None = None, shaped: bool = False) -> np.ndarray:
    """A shaded, outlined picture of ``model`` at ``qpos_deg`` (joint -> deg or mm), framed
    to fill it; ``part_colors`` recolours the geoms of printed parts (part -> rgba). Without
    angles, the camera is :func:`choose_view`'s (the fingers apart). ``shaped``: the
    picture takes the model's shape in the view (:func:`framed_size`), its longer side
    the larger of width and height."""
    mujoco = _mujoco()
    m, d = _posed(model, qpos_deg)
    for lk in model.links if part_colors else ():
        for i, vis in enumerate(lk.visuals):
            if vis.part in part_colors:
                g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{lk.name}_visual_{i}")
                m.geom_matid[g] = -1
                m.geom_rgba[g] = part_colors[vis.part]
    if azimuth is None or elevation is None:
        az, el = choose_view(model, qpos_deg)
        azimuth = az if azimuth is None else azimuth
        elevation = el if elevation is None else elevation
    points = _world_vertices(m, d, _visual_geoms(m))
    if shaped:
        width, height = framed_size(points, azimuth, elevation, max(width, height))
    m.vis.global_.offwidth, m.vis.global_.offheight = max(width, 640), max(height, 480)
    cam = mujoco.MjvCamera()
    lookat, dist = fit_camera(points, azimuth, elevation, float(m.vis.global_.fovy), width / height)
    cam.lookat[:] = lookat
    cam.distance = dist * distance_scale
    cam.azimuth, cam.elevation = azimuth, elevation
    with mujoco.Renderer(m, height, width) as r:
        return _draw(r, d, cam, _visual_option())
