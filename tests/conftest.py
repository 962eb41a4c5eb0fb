"""Shared fixtures. Designs are discovered from params/, so every new file is tested."""

from __future__ import annotations

import functools
import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from dashcad.params import load_design  # noqa: E402
from dashcad.params.resolve import REPO_ROOT, list_designs  # noqa: E402

PARAMS = REPO_ROOT / "params"
ALL_DESIGNS = [p.stem for p in list_designs(PARAMS)]


@functools.cache
def design(name: str):
    return load_design(name, PARAMS)


def family_designs(family: str) -> list[str]:
    return [n for n in ALL_DESIGNS if design(n).family == family]


HAND_DESIGNS = family_designs("dash_hand")


@functools.cache
def hand_parts_of(name: str):
    from dashcad.parts.hand import hand_parts
    return hand_parts(design(name).params)


@functools.cache
def printed_parts_of(name: str):
    from dashcad import families
    from dashcad.export.printfiles import printed
    d = design(name)
    return {k: printed(v) for k, v in families.get(d.family).print_parts(d).items()}


@pytest.fixture
def params_copy(tmp_path):
    """A scratch copy of params/ and templates/ (a user's own design folder)."""
    import shutil
    shutil.copytree(PARAMS, tmp_path / "params")
    shutil.copytree(REPO_ROOT / "templates", tmp_path / "templates")
    return tmp_path / "params"
