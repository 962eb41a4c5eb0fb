"""Each design family's pipeline stages, looked up by the ``family`` key of a design."""

from __future__ import annotations

import importlib
from types import ModuleType

FAMILY_MODULES = {
    "dash_hand": "dashcad.pipelines.hand",
    "delta": "dashcad.pipelines.delta",
    "coupon_study": "dashcad.pipelines.coupons",
}


def get(family: str) -> ModuleType:
    return importlib.import_module(FAMILY_MODULES[family])


def session(design, opts=None, progress=None):
    """The build session of a design's family (lazy parts, model, collision)."""
    return get(design.family).SESSION(design, opts, progress)


def parts_of(design) -> dict:
    """The printed parts of any design (no build options needed)."""
    return session(design).parts()
