"""Shared fixtures. Designs are discovered from params/, so every new file is tested.

The policy: the designs shipped with dashcad (``SHIPPED_DESIGNS``, the thesis's) are
checked strictly, thesis citations included; any other design a user adds to params/
(``dashcad new v8 --from v7``) only for what every design must satisfy: it loads, builds,
its meshes are valid, its models load and simulate."""

from __future__ import annotations

import functools
import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from pathlib import Path  # noqa: E402

from dashcad.designs import SHIPPED  # noqa: E402
from dashcad.families import load_design  # noqa: E402
from dashcad.params.resolve import list_files  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / "params"
TEMPLATES = ROOT / "templates"
ALL_DESIGNS = [p.stem for p in list_files(PARAMS)]  # this folder's designs, the user's own ones included
SHIPPED_DESIGNS = [n for n in ALL_DESIGNS if n in SHIPPED]


@functools.cache
def design(name: str):
    return load_design(name, PARAMS)


def family_designs(family: str) -> list[str]:
    return [n for n in ALL_DESIGNS if design(n).family.name == family]


HAND_DESIGNS = family_designs("dash_hand")
SHIPPED_HAND_DESIGNS = [n for n in HAND_DESIGNS if n in SHIPPED]


@functools.cache
def hand_parts_of(name: str):
    from dashcad.families.hand.parts import hand_parts
    return hand_parts(design(name).params)


@functools.cache
def printed_parts_of(name: str):
    from dashcad import families
    from dashcad.fabrication.printed import printed
    d = design(name)
    return {k: printed(v) for k, v in families.session(d).parts().items()}


@pytest.fixture
def params_copy(tmp_path):
    """A scratch copy of params/ and templates/ (a user's own design folder)."""
    import shutil
    shutil.copytree(PARAMS, tmp_path / "params")
    shutil.copytree(TEMPLATES, tmp_path / "templates")
    return tmp_path / "params"


@pytest.fixture(scope="session")
def coacd_cache(tmp_path_factory):
    """One CoACD cache for the whole run (identical links are decomposed once)."""
    return tmp_path_factory.mktemp("coacd-cache")


_SIM_BUILDS: dict = {}


def sim_build(name: str, root, collision: str = "construct", cache=None):
    """Build a design's sim target once per session; returns its output folder."""
    from dashcad.build import BuildOptions, build
    key = (name, collision)
    if key not in _SIM_BUILDS:
        out = root / f"{name}-{collision}"
        build(design(name), BuildOptions(out_dir=out, only="sim", collision=collision, cache_dir=cache, preview=False))
        _SIM_BUILDS[key] = out / name
    return _SIM_BUILDS[key]


@pytest.fixture(scope="session")
def sim_root(tmp_path_factory):
    return tmp_path_factory.mktemp("sim")
