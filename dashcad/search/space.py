"""Design-space files: which parameters a search may change, their bounds, mutation
ranges and resolution, and the search's settings.

A design-space file is a parameter file of ``kind: design_space`` (the design loaders and
``dashcad list`` skip it)::

    schema_version: 1
    kind: design_space
    description: Table 7.1 ...
    base: v5                               # what generated designs extend
    parameters:
      palm.width_mm: {min: 69, max: 99, mutation: 3, resolution: 0.5}
      fingers.if.position_mm[0]: {min: 8, max: 48, mutation: 4}
      finger.fingertip.shape: {choices: [round, wedge], mutation: 0.1}
    search: {step: 0.1, threshold: null}   # Algorithm 2's xi and q

A parameter is a key path into a design's resolved data (``[i]`` picks a list element).
A numeric parameter has inclusive bounds, a mutation range theta_M (uniform noise in
[-theta_M, theta_M], in the parameter's unit) and an optional resolution (generated values
are rounded to it); a choice parameter lists its values and mutates with probability
``mutation`` to another one. A point of the space is a float vector, one entry per
parameter (a choice by its index).
"""

from __future__ import annotations

import functools
import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dashcad.errors import MISSING, DashcadError, DesignNotFound, ParamsError, Problem
from dashcad.params.resolve import SCHEMA_VERSION, design_dirs, find_design, list_files, shown_path
from dashcad.params.yamlio import load_yaml

KIND = "design_space"
PATH_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(\.[A-Za-z_][A-Za-z0-9_]*)*(\[\d+\])?$")
PARAM_KEYS = {"min", "max", "mutation", "resolution", "choices", "unit", "doc"}
TOP_KEYS = {"schema_version", "kind", "description", "base", "default", "parameters", "search"}
_DEFAULT_RE = re.compile(r"^default:\s*true\s*(#.*)?$", re.MULTILINE)
SEARCH_KEYS = {"step", "threshold"}
MAX_MAGNITUDE = 1e6  # no design parameter is a million mm or degrees: beyond it a bound is a typo


@dataclass(frozen=True)
class Param:
    """One searchable parameter: a numeric range, or a list of choices."""

    path: str  # as written: "fingers.if.position_mm[0]"
    keys: tuple[str, ...]
    index: int | None
    lo: float = 0.0
    hi: float = 0.0
    mutation: float = 0.0
    resolution: float | None = None
    choices: tuple | None = None

    @property
    def numeric(self) -> bool:
        return self.choices is None

    @property
    def span(self) -> float:
        return self.hi - self.lo if self.numeric else float(len(self.choices) - 1)


@dataclass(frozen=True)
class SearchSettings:
    """Algorithm 2's settings: the step size xi (in normalised units, every range = 1)
    and the elite threshold q (None: the lowest score of the initial designs)."""

    step: float = 0.1
    threshold: float | None = None


@dataclass(frozen=True)
class Space:
    name: str
    path: Path
    description: str
    base: str | None
    params: tuple[Param, ...]
    search: SearchSettings
    digest: str  # sha256 of the file's text (recorded in every design made from it)

    @property
    def dim(self) -> int:
        return len(self.params)

    @functools.cached_property
    def lower(self) -> np.ndarray:
        """Each parameter's least value (0 for a choice), read-only: built once per space."""
        return _frozen([p.lo if p.numeric else 0.0 for p in self.params])

    @functools.cached_property
    def upper(self) -> np.ndarray:
        """Each parameter's greatest value (the last choice's index), read-only."""
        return _frozen([p.hi if p.numeric else len(p.choices) - 1.0 for p in self.params])

    def values(self, x: np.ndarray) -> dict[str, Any]:
        """The point as {parameter path: value as written in a design file}."""
        return {p.path: _plain(p, v) for p, v in zip(self.params, x, strict=True)}

    def point_of(self, data: dict, shown: str) -> np.ndarray:
        """The point of a design's resolved data; ParamsError names every parameter the
        design lacks or holds outside the space's type."""
        problems, out = [], []
        for p in self.params:
            v = _get(data, p)
            if p.numeric and isinstance(v, int | float) and not isinstance(v, bool):
                out.append(float(v))
            elif not p.numeric and v in p.choices:
                out.append(float(p.choices.index(v)))
            else:
                want = "a number" if p.numeric else f"one of {list(p.choices)}"
                problems.append(Problem(shown, p.path, MISSING if v is None else v,
                                        f"the design space {self.name} needs {want} here",
                                        "give the design this key, or search a space that matches its family"))
        if problems:
            raise ParamsError(problems)
        return np.array(out)

    def problems_for(self, data: dict, design: str) -> list[Problem]:
        """Every parameter of the space that design ``design`` (its resolved data) lacks:
        a key path it does not have, or a list element past its list's end."""
        return [Problem(shown_path(self.path), f"parameters.{p.path}", MISSING,
                        f"{design} has no {p.path}: the space cannot set it",
                        f"use a key path {design} has ('dashcad show {design}' lists them)")
                for p in self.params if _get(data, p) is None]

    def overrides(self, x: np.ndarray, base_data: dict) -> dict:
        """The nested mapping a design file lists to put a base design at point ``x``
        (a list element is written with the rest of its list taken from the base)."""
        out: dict = {}
        for p, v in zip(self.params, x, strict=True):
            node = out
            for k in p.keys[:-1]:
                node = node.setdefault(k, {})
            leaf = p.keys[-1]
            if p.index is None:
                node[leaf] = _plain(p, v)
            else:
                if leaf not in node:
                    node[leaf] = list(_get_path(base_data, p.keys) or [])
                node[leaf][p.index] = _plain(p, v)
        return out


def _frozen(values: list[float]) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.flags.writeable = False
    return a


def _plain(p: Param, v: float) -> Any:
    if not p.numeric:
        return p.choices[int(round(v))]
    v = round(float(v), 9)
    return int(v) if v == int(v) and abs(v) < 1e15 else v


def _get_path(data: Any, keys: tuple[str, ...]) -> Any:
    for k in keys:
        if not isinstance(data, dict) or k not in data:
            return None
        data = data[k]
    return data


def _get(data: dict, p: Param) -> Any:
    v = _get_path(data, p.keys)
    if p.index is not None:
        return v[p.index] if isinstance(v, list) and p.index < len(v) else None
    return v


def all_spaces(pdir: Path) -> list[Path]:
    """The design-space files a name finds: the user's params folder's, then the shipped
    ones that none of those shadows."""
    found: dict[str, Path] = {}
    for d in design_dirs(pdir):
        for p in list_files(d, KIND) if d.is_dir() else []:
            found.setdefault(p.stem, p)
    return [found[k] for k in sorted(found)]


def find_space(ref: str | None, pdir: Path) -> Path:
    """A design-space file by path or name; with none given, the params folder's only
    one, or the one that says ``default: true``."""
    if ref is None:
        spaces = all_spaces(pdir)
        marked = [p for p in spaces if _DEFAULT_RE.search(p.read_text(encoding="utf-8"))]
        if len(spaces) == 1 or len(marked) == 1:
            return spaces[0] if len(spaces) == 1 else marked[0]
        names = ", ".join(p.stem for p in spaces) or "none"
        raise DashcadError(f"which design space? {shown_path(pdir)}/ holds {len(spaces)} ({names})\n"
                           "  fix:  pass --space NAME or --space FILE (or mark one 'default: true')")
    try:
        return find_design(ref, pdir)
    except DesignNotFound:
        names = ", ".join(p.stem for p in all_spaces(pdir)) or "none"
        raise DesignNotFound(f"design space '{ref}' not found (spaces in {shown_path(pdir)}/: {names})\n"
                             "  fix:  give a path to a design-space file, or one of those names") from None


def load_space(ref: str | Path | None, pdir: Path) -> Space:
    """Read and check a design-space file; ParamsError lists every problem in it."""
    path = find_space(None if ref is None else str(ref), pdir)
    shown = shown_path(path)
    data, lines, problems = load_yaml(path, shown)
    if data is not None and not isinstance(data, dict):
        problems.append(Problem(shown, "", data, "a design-space file is a mapping", "see params/space-*.yaml", 1))
    if problems:
        raise ParamsError(problems)
    ck = _Checker(shown, lines)
    ck.top(data)
    listed = data.get("parameters")
    params = tuple(p for p in (ck.param(k, v) for k, v in (listed.items() if isinstance(listed, dict) else ()))
                   if p)
    search = ck.search(data.get("search") or {})
    if ck.problems:
        raise ParamsError(ck.problems)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return Space(path.stem, path, str(data.get("description", "")), data.get("base"), params, search, digest)


class _Checker:
    """Collects every problem of a design-space file, with its line."""

    def __init__(self, shown: str, lines: dict):
        self.shown, self.lines, self.problems = shown, lines, []

    def bad(self, key: tuple, value: Any, rule: str, fix: str) -> None:
        line = next((self.lines[key[:i]] for i in range(len(key), 0, -1) if key[:i] in self.lines), None)
        self.problems.append(Problem(self.shown, ".".join(key), value, rule, fix, line))

    def top(self, data: dict) -> None:
        if data.get("schema_version") != SCHEMA_VERSION:
            self.bad(("schema_version",), data.get("schema_version", MISSING), f"must be {SCHEMA_VERSION}",
                     f"set 'schema_version: {SCHEMA_VERSION}'")
        if data.get("kind") != KIND:
            self.bad(("kind",), data.get("kind", MISSING), f"a design-space file says 'kind: {KIND}'",
                     f"add 'kind: {KIND}' (or pass a design-space file, not a design)")
        for k in sorted(set(data) - TOP_KEYS):
            self.bad((k,), data[k], "unknown key", f"use only {', '.join(sorted(TOP_KEYS))}")
        if not isinstance(data.get("default", False), bool):
            self.bad(("default",), data["default"], "default is true or false", "write 'default: true'")
        if data.get("base") is not None and not isinstance(data.get("base"), str):
            self.bad(("base",), data["base"], "base names one design", "write 'base: v5'")
        params = data.get("parameters")
        if not isinstance(params, dict) or not params:
            self.bad(("parameters",), params if params is not None else MISSING,
                     "a design space lists its parameters", "add 'parameters:' with at least one key path")

    def param(self, path: Any, spec: Any) -> Param | None:
        key = ("parameters", str(path))
        n0 = len(self.problems)
        m = PATH_RE.match(str(path))
        if not m:
            self.bad(key, path, "a key path like palm.width_mm or fingers.if.position_mm[0]",
                     "use dots between keys and [i] for a list element")
        if not isinstance(spec, dict):
            self.bad(key, spec, "a mapping {min, max, mutation} or {choices, mutation}",
                     "write e.g. {min: 69, max: 99, mutation: 3}")
            return None
        for k in sorted(set(spec) - PARAM_KEYS):
            self.bad(key + (k,), spec[k], "unknown key", f"use only {', '.join(sorted(PARAM_KEYS))}")
        p = self._choice(key, spec) if "choices" in spec else self._numeric(key, spec)
        if p is None or len(self.problems) > n0 or not m:
            return None
        base, _, idx = str(path).partition("[")
        return Param(str(path), tuple(base.split(".")), int(idx[:-1]) if idx else None, *p)

    def _numeric(self, key: tuple, spec: dict) -> tuple | None:
        vals = {k: spec.get(k) for k in ("min", "max", "mutation", "resolution")}
        for k, v in vals.items():
            if v is None and k != "resolution":
                self.bad(key + (k,), MISSING, f"a numeric parameter needs {k}", f"add {k}: <number>")
            elif v is not None and (not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v)):
                self.bad(key + (k,), v, "must be a number", f"write a number for {k}")
                vals[k] = None
            elif v is not None and abs(v) > MAX_MAGNITUDE:
                self.bad(key + (k,), v, f"must lie within +-{MAX_MAGNITUDE:g} (mm, degrees)",
                         f"write the {k} in the design's units")
                vals[k] = None
        lo, hi, mut, res = vals["min"], vals["max"], vals["mutation"], vals["resolution"]
        if lo is not None and hi is not None and not lo < hi:
            self.bad(key + ("max",), hi, f"max must be above min ({lo})", "swap or widen the bounds")
        if mut is not None and mut < 0:
            self.bad(key + ("mutation",), mut, "the mutation range is not negative", "use 0 or more")
        if res is not None and res <= 0:
            self.bad(key + ("resolution",), res, "the resolution is above 0", "use e.g. 0.5, or remove it")
        if None in (lo, hi, mut):
            return None
        return float(lo), float(hi), float(mut), None if res is None else float(res)

    def _choice(self, key: tuple, spec: dict) -> tuple | None:
        ch, mut = spec.get("choices"), spec.get("mutation", 0.0)
        if not isinstance(ch, list) or len(ch) < 2 or len(set(map(str, ch))) != len(ch):
            self.bad(key + ("choices",), ch, "a list of at least two different values", "write [round, wedge]")
            return None
        if not isinstance(mut, int | float) or not 0 <= mut <= 1:
            self.bad(key + ("mutation",), mut, "a choice mutates with a probability in [0, 1]", "use e.g. 0.1")
            return None
        return 0.0, float(len(ch) - 1), float(mut), None, tuple(ch)

    def search(self, spec: Any) -> SearchSettings:
        if not isinstance(spec, dict):
            self.bad(("search",), spec, "a mapping {step, threshold}", "write 'search: {step: 0.1}'")
            return SearchSettings()
        for k in sorted(set(spec) - SEARCH_KEYS):
            self.bad(("search", k), spec[k], "unknown key", f"use only {', '.join(sorted(SEARCH_KEYS))}")
        step, q = spec.get("step", 0.1), spec.get("threshold")
        if not isinstance(step, int | float) or isinstance(step, bool) or not 0 < step <= 10:
            self.bad(("search", "step"), step, "the step size xi is a number in (0, 10]", "use e.g. 0.1")
            step = 0.1
        if q is not None and (not isinstance(q, int | float) or isinstance(q, bool)):
            self.bad(("search", "threshold"), q, "the threshold q is a number or null", "use e.g. 0.5, or null")
            q = None
        return SearchSettings(float(step), None if q is None else float(q))
