"""Loading designs: find the file, resolve ``extends``, validate, return frozen params."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dashcad.errors import MISSING, ParamsError, Problem
from dashcad.params.resolve import Resolved, find_design, params_dir, resolve, shown_path
from dashcad.params.schema import Ctx, build, to_plain

FAMILIES = ("dash_hand", "delta", "coupon_study")


@dataclass(frozen=True)
class Design:
    """A validated design: its name, family, typed parameters and provenance."""

    name: str
    family: str
    params: Any  # HandParams | DeltaParams | CouponStudy
    resolved: Resolved
    path: Path

    @property
    def params_hash(self) -> str:
        blob = json.dumps({"family": self.family, "params": to_plain(self.params)},
                          sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    def plain(self) -> dict:
        return to_plain(self.params)


def _schema(family: str):
    if family == "dash_hand":
        from dashcad.params.hand import HandParams
        from dashcad.params.hand_rules import check_hand
        return HandParams, check_hand
    if family == "delta":
        from dashcad.params.delta import DeltaParams, check_delta
        return DeltaParams, check_delta
    from dashcad.params.delta import CouponStudy, check_study
    return CouponStudy, check_study


def validate(resolved: Resolved, shown: str) -> Any:
    ctx = Ctx(resolved.origins, shown)
    family = resolved.data.get("family", MISSING)
    if family not in FAMILIES:
        file, line = ctx.where(("family",))
        raise ParamsError([Problem(file, "family", family, f"must be one of {', '.join(FAMILIES)}",
                                   "extend a template from templates/ (they set the family)", line)])
    cls, rules = _schema(family)
    if family == "dash_hand":
        from dashcad.params.hand_rules import check_design_space_raw
        check_design_space_raw(resolved.data, ctx)
    params = build(cls, resolved.data, (), ctx)
    if params is not MISSING:
        rules(params, ctx)
    if ctx.problems:
        raise ParamsError(ctx.problems)
    return params


def load_design(design: str | Path, pdir: str | Path | None = None) -> Design:
    """Find, resolve and validate a design; raise ParamsError with every problem found."""
    root = params_dir(pdir)
    path = find_design(str(design), root)
    resolved = resolve(path, root)
    params = validate(resolved, shown_path(path))
    return Design(path.stem, params.family, params, resolved, path)
