"""Loading designs: find the file, resolve ``extends``, validate against its family's
schema and rules, return frozen params. The families are passed in (``dashcad.families``
holds the registry); nothing here names one."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dashcad.errors import MISSING, DesignNotFound, ParamsError, Problem, shown_value
from dashcad.params.resolve import Resolved, find_design, merge, outside_folder, params_dir, resolve, shown_path
from dashcad.params.schema import Ctx, build, rebuilt, to_plain
from dashcad.paths import NAME_RULE, is_safe_name, safe_name_like


@dataclass(frozen=True)
class Design:
    """A validated design: its name, family, typed parameters and provenance."""

    name: str
    family: Any  # dashcad.family.Family
    params: Any  # the family's schema dataclass
    resolved: Resolved
    path: Path
    root: Path | None = None  # the params folder it was looked up in (names its sources)

    @property
    def params_hash(self) -> str:
        blob = json.dumps({"family": self.family.name, "params": to_plain(self.params)},
                          sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    def plain(self) -> dict:
        return to_plain(self.params)


def check_design_file(path: Path, asked: str, root: Path) -> None:
    """A design's file name is its name under the output folder, so it must be a safe
    name; a design found by name must really lie in the folder it was found in."""
    shown = str(path)  # as found, not where a symbolic link leads
    if not is_safe_name(path.stem):
        raise ParamsError([Problem(shown, "", MISSING, f"unusable design file name: {NAME_RULE}",
                                   f"rename the file, e.g. to {safe_name_like(path.stem)}.yaml")])
    if str(asked) == path.stem:  # looked up by name in a designs folder
        escaped = outside_folder(path, path.parent)
        if escaped is not None:
            raise ParamsError([Problem(shown, "", MISSING,
                                       f"is a symbolic link to {escaped}, outside its folder",
                                       f"copy the design into {shown_path(path.parent)}/, or pass the path of the "
                                       "file")])


def validate(resolved: Resolved, shown: str, families: Mapping[str, Any]) -> tuple[Any, Any]:
    """(family, params) of resolved data; raise ParamsError with every problem found."""
    ctx = Ctx(resolved.origins, shown)
    name = resolved.data.get("family", MISSING)
    family = families.get(name) if isinstance(name, str) else None
    if family is None:
        file, line = ctx.where(("family",))
        raise ParamsError([Problem(file, "family", name, f"must be one of {', '.join(families)}",
                                   "extend a template from templates/ (they set the family)", line)])
    if family.raw_rules is not None:
        family.raw_rules(resolved.data, ctx)
    params = build(family.schema, resolved.data, (), ctx)
    _run_rules(family, params, ctx)
    if ctx.problems:
        raise ParamsError(ctx.problems)
    return family, params


def problems_with(design: Design, changes: dict, shown: str) -> list[Problem]:
    """The problems :func:`validate` finds in ``design``'s data with the raw mapping
    ``changes`` merged over it, found by converting only the changed values: the rest of
    ``design.params`` was checked when it was loaded. The same problems, in the same
    order, as validating the merged data (a change only a whole build can judge is
    validated that way)."""
    data = merge(design.resolved.data, changes)
    family = design.family
    ctx = Ctx(design.resolved.origins, shown)
    params = None if "family" in changes else rebuilt(design.params, changes, (), ctx)
    if params is None:
        try:
            validate(Resolved(data, design.resolved.origins, design.resolved.chain), shown,
                     {family.name: family})
        except ParamsError as e:
            return list(e.problems)
        return []
    schema_problems, ctx.problems = ctx.problems, []
    if family.raw_rules is not None:  # validate() runs them first, on the raw data
        family.raw_rules(data, ctx)
    ctx.problems += schema_problems
    _run_rules(family, params, ctx)
    return ctx.problems


def _run_rules(family: Any, params: Any, ctx: Ctx) -> None:
    """The family's rules on built params (none when the schema could not build them)."""
    if params is MISSING:
        return
    before = len(ctx.problems)
    try:
        family.rules(params, ctx)
    except Exception:  # noqa: BLE001 - a rule that cannot cope with an out-of-range value
        if not before:
            raise  # no problem explains it: a bug; else the range problems say what to fix


def load_design(design: str | Path, pdir: str | Path | None, families: Mapping[str, Any]) -> Design:
    """Find, resolve and validate a design; raise ParamsError with every problem found."""
    root = params_dir(pdir)
    try:
        path = find_design(str(design), root)
    except OSError as e:
        raise DesignNotFound(f"cannot look up design {shown_value(str(design))}: {e.strerror or e}\n"
                             "  fix:  give a design name (see 'dashcad list') or the path of a YAML file") from e
    check_design_file(path, str(design), root)
    resolved = resolve(path, root)
    family, params = validate(resolved, shown_path(path), families)
    return Design(path.stem, family, params, resolved, path, root)
