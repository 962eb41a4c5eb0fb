"""MuJoCo, loaded one way everywhere. MuJoCo picks its OpenGL backend when it is first
imported, so an import anywhere without ``MUJOCO_GL`` set would leave a later picture
without a context on a headless machine: every caller goes through :func:`load_mujoco`
(EGL unless ``MUJOCO_GL`` says otherwise)."""

from __future__ import annotations

import importlib
import os


def load_mujoco():
    """The ``mujoco`` module, imported with a headless OpenGL backend by default."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    return importlib.import_module("mujoco")
