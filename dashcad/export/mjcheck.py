"""Compiling an MJCF file for a check, fast: the model as written, with two shortcuts
that change nothing the check looks at.

* Procedural (builtin) textures are generated at 8 pixels: they cannot fail and do not
  touch the physics, yet a scene's skybox and floor are most of a cached compile.
* Meshes are read through a content-addressed copy (one file per distinct mesh, named
  by its sha256, in a per-process folder). MuJoCo keeps processed meshes by file, so a
  mesh already seen (a pulley, a motor, a phalanx of a length built before) is not
  processed again; a new build's meshes otherwise always sit at new paths.

The files checked are not changed; only the compiled copy differs, in texture size.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
from collections import OrderedDict
from pathlib import Path

from dashcad.mujoco_env import load_mujoco
from dashcad.paths import replace_atomically

TEXTURE_PX = 8
KEEP = 2000  # distinct meshes kept per process (oldest dropped first)

_store: Path | None = None
_kept: OrderedDict[str, Path] = OrderedDict()


def _folder() -> Path:
    global _store
    if _store is None or not _store.is_dir():
        _store = Path(tempfile.mkdtemp(prefix=f"dashcad-mjcheck-{os.getpid()}-"))
        _kept.clear()
        atexit.register(shutil.rmtree, _store, True)
    return _store


def stored(path: Path) -> str:
    """The content-addressed copy of a mesh file (made on first sight)."""
    data = path.read_bytes()
    digest = hashlib.sha256(data).hexdigest()
    target = _kept.get(digest)
    if target is None or not target.is_file():
        target = _folder() / f"{digest}{path.suffix.lower()}"
        replace_atomically(target, data)
        _kept[digest] = target
        if len(_kept) > KEEP:
            _, old = _kept.popitem(last=False)
            old.unlink(missing_ok=True)
    else:
        _kept.move_to_end(digest)
    return str(target)


def compile_for_check(path: Path):
    """The MjModel of an MJCF file, compiled as a check needs it (see the module doc)."""
    mujoco = load_mujoco()
    if not hasattr(mujoco, "MjSpec"):  # MuJoCo before 3.2
        return mujoco.MjModel.from_xml_path(str(path))
    spec = mujoco.MjSpec.from_file(str(path))
    meshdir = Path(path).parent / (spec.meshdir or "")
    sources = [meshdir / m.file for m in spec.meshes if m.file]
    if all(s.is_file() for s in sources):  # else MuJoCo reports the missing file as written
        for mesh in spec.meshes:
            if mesh.file:
                mesh.file = stored(meshdir / mesh.file)
        spec.meshdir = ""
    skybox = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    for tex in spec.textures:
        if tex.builtin != mujoco.mjtBuiltin.mjBUILTIN_NONE:
            tex.width, tex.height = TEXTURE_PX, TEXTURE_PX * (6 if tex.type == skybox else 1)
    return spec.compile()
