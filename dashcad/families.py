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


def parts_of(design) -> dict:
    """The printed parts of any design (no build options needed)."""
    return get(design.family).Job(design, None, None).parts()
