"""A small declarative schema: frozen dataclasses whose fields carry units, ranges and
documentation, and one validator that converts resolved YAML data into them while
collecting every problem (unknown keys, wrong types, out-of-range values) at once."""

from __future__ import annotations

import dataclasses
import difflib
import enum
import functools
import math
import re
import types
import typing
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, get_args, get_origin, get_type_hints

from dashcad.errors import MISSING, Problem
from dashcad.params.yamlio import KeyPath, dotted
from dashcad.paths import NAME_RULE, is_safe_name, safe_name_fix


def fld(default: Any = dataclasses.MISSING, *, unit: str = "", min: float | None = None,
        max: float | None = None, gt: float | None = None, doc: str = "",
        choices: Callable[[], Iterable[str]] | None = None, label: bool = False):
    """A schema field. ``min``/``max`` are inclusive, ``gt`` exclusive; every number has a
    lower (``min`` or ``gt``) and an upper bound (``max``). ``choices`` returns the allowed
    names of a text field (read at validation time: a registry); ``label`` marks display
    text that goes into other formats (letters, digits, spaces and ``-_.,:;+()/#%``)."""
    meta = {"unit": unit, "min": min, "max": max, "gt": gt, "doc": doc, "choices": choices, "label": label}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=meta)
    if isinstance(default, list | dict):
        return dataclasses.field(default_factory=lambda: default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


MAX_TEXT = 300  # characters in any text value
MAX_LIST = 32  # items in a list value (a sweep)
LABEL = re.compile(r"^[A-Za-z0-9][A-Za-z0-9 _.,:;+()/#%-]{0,79}$")
LABEL_RULE = ("display text is at most 80 letters, digits, spaces and - _ . , : ; + ( ) / # % "
              "(it goes into 3MF, URDF and MJCF files)")
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")
_NUMBER_WITH_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z\u00b0\"]+)\s*$")
UNIT_FACTORS = {"mm": {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4, "inch": 25.4, '"': 25.4},
                "deg": {"deg": 1.0, "\u00b0": 1.0, "degrees": 1.0, "rad": 180.0 / math.pi},
                "g": {"g": 1.0, "kg": 1000.0}, "s": {"s": 1.0, "ms": 0.001}}


@dataclass
class Ctx:
    """Validation context: where values came from, and the problems found so far."""

    origins: dict[KeyPath, tuple[str, int | None]]
    default_file: str
    problems: list[Problem] = dataclasses.field(default_factory=list)
    fields: dict[KeyPath, dataclasses.Field] = dataclasses.field(default_factory=dict)  # key path -> its field

    def where(self, path: KeyPath) -> tuple[str, int | None]:
        p = tuple(path)
        while p:
            if p in self.origins:
                return self.origins[p]
            p = p[:-1]
        return self.default_file, None

    def problem(self, path: KeyPath, value: Any, rule: str, fix: str) -> None:
        file, line = self.where(path)
        self.problems.append(Problem(file, dotted(path), value, rule, fix, line))


def _type_name(tp: Any) -> str:
    origin = get_origin(tp)
    if tp is float:
        return "a number"
    if tp is int:
        return "a whole number"
    if tp is str:
        return "text"
    if tp is bool:
        return "true or false"
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return "one of " + ", ".join(repr(m.value) for m in tp)
    if origin is tuple:
        return f"a list of {len(get_args(tp))} numbers"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    if origin is dict:
        return "a mapping"
    return str(tp)


def convert(tp: Any, value: Any, path: KeyPath, ctx: Ctx) -> Any:
    """Convert ``value`` to type ``tp``; on failure record a problem and return MISSING."""
    origin = get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return convert(args[0], value, path, ctx)
    if dataclasses.is_dataclass(tp):
        return build(tp, value, path, ctx)
    if origin is dict:
        _, vt = get_args(tp)
        if not isinstance(value, dict):
            ctx.problem(path, value, f"must be {_type_name(tp)}", "write it as 'key: value' entries")
            return MISSING
        out = {}
        ok = True
        for k, v in value.items():
            if not is_safe_name(str(k)):
                ctx.problem(path + (str(k),), str(k), NAME_RULE, safe_name_fix(k))
                ok = False
                continue
            c = convert(vt, v, path + (str(k),), ctx)
            if c is MISSING:
                ok = False
            else:
                out[str(k)] = c
        return out if ok else MISSING
    if origin is list:
        (it,) = get_args(tp)
        if not isinstance(value, list) or not value:
            ctx.problem(path, value, "must be a non-empty list", "write it as [a, b, c]")
            return MISSING
        if len(value) > MAX_LIST:
            ctx.problem(path, value, f"a list holds at most {MAX_LIST} items ({len(value)} given)",
                        "split the study into several design files")
            return MISSING
        items = [convert(it, v, path, ctx) for v in value]
        return MISSING if any(i is MISSING for i in items) else tuple(items)
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, list | tuple) or len(value) != len(args):
            shape = {2: "[x, y]", 3: "[x, y, z]", 4: "[r, g, b, a]"}.get(len(args), "a list")
            ctx.problem(path, value, f"must be {_type_name(tp)}", f"write it as {shape}")
            return MISSING
        items = [convert(a, v, path, ctx) for a, v in zip(args, value, strict=True)]
        return MISSING if any(i is MISSING for i in items) else tuple(items)
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        for m in tp:
            if value == m.value:
                return m
        choices = [m.value for m in tp]
        close = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        ctx.problem(path, value, f"must be {_type_name(tp)}", f"{hint}use one of: {', '.join(map(str, choices))}")
        return MISSING
    if tp is bool:
        if isinstance(value, bool):
            return value
    elif tp is float or tp is int:
        return _number(tp, value, path, ctx)
    elif tp is str:
        if isinstance(value, str):
            return _text(value, path, ctx)
    elif tp is Any:
        return value
    ctx.problem(path, value, f"must be {_type_name(tp)}", f"write {_type_name(tp)}")
    return MISSING


def _number(tp: type, value: Any, path: KeyPath, ctx: Ctx) -> Any:
    """A finite number of type ``tp`` (int or float), or MISSING and a problem."""
    unit = _unit_of(path, ctx)
    if isinstance(value, int | float) and not isinstance(value, bool):
        if tp is int and isinstance(value, int):
            return value
        if tp is float:
            try:
                x = float(value)
            except OverflowError:
                x = math.inf
            if math.isfinite(x):
                return x
            ctx.problem(path, value, "must be a finite number", f"write a number{unit}{_span(path, ctx)}")
            return MISSING
    if isinstance(value, str):
        if value.strip().lower().lstrip("+-.") in ("nan", "inf", "infinity"):
            ctx.problem(path, value, "must be a finite number", f"write a number{unit}{_span(path, ctx)}")
            return MISSING
        m = _NUMBER_WITH_UNIT.match(value)
        if m:
            ctx.problem(path, value, f"must be {_type_name(tp)}{unit} without a unit", _unit_fix(m, path, ctx))
            return MISSING
    what = "a whole number" if tp is int else "a plain number"
    ctx.problem(path, value, f"must be {_type_name(tp)}",
                f"write {what}{unit}{_span(path, ctx)}" + (" (the unit is in the key name)" if unit else ""))
    return MISSING


def _text(value: str, path: KeyPath, ctx: Ctx) -> Any:
    if len(value) > MAX_TEXT:
        ctx.problem(path, value, f"text is at most {MAX_TEXT} characters", "shorten it")
        return MISSING
    if _CONTROL.search(value):
        ctx.problem(path, value, "text must not hold control characters (tabs, escapes, NUL...)",
                    "remove them; write plain text")
        return MISSING
    f = ctx.fields.get(tuple(path))
    if f is not None and f.metadata.get("label") and not LABEL.fullmatch(value):
        ctx.problem(path, value, LABEL_RULE, "rename it, e.g. " + repr(_label_like(value)))
        return MISSING
    return value


def _label_like(value: str) -> str:
    text = re.sub(r"[^A-Za-z0-9 _.,:;+()/#%-]+", " ", value).strip(" _.,:;+()/#%-")
    return re.sub(r" +", " ", text)[:80] or "PLA"


def _unit_of(path: KeyPath, ctx: Ctx) -> str:
    f = ctx.fields.get(tuple(path))
    u = f.metadata.get("unit") if f is not None else ""
    return f" in {u}" if u else ""


def _span(path: KeyPath, ctx: Ctx) -> str:
    """' between LO and HI' for a field with a declared range."""
    f = ctx.fields.get(tuple(path))
    if f is None:
        return ""
    lo, hi, gt = f.metadata.get("min"), f.metadata.get("max"), f.metadata.get("gt")
    if hi is None or (lo is None and gt is None):
        return ""
    return f" between {_num(lo)} and {_num(hi)}" if lo is not None else f" above {_num(gt)} and at most {_num(hi)}"


def _unit_fix(m: re.Match, path: KeyPath, ctx: Ctx) -> str:
    f = ctx.fields.get(tuple(path))
    unit = f.metadata.get("unit") if f is not None else ""
    number, given = float(m.group(1)), m.group(2)
    factors = UNIT_FACTORS.get(unit, {})
    if given in factors and factors[given] == 1.0:
        return f"write {m.group(1)} (the unit, {unit}, is in the key name)"
    if given in factors:
        return f"{m.group(1)} {given} is {_num(number * factors[given])} {unit}: write {_num(number * factors[given])}"
    if unit:
        return f"write the number in {unit} without a unit (the unit is in the key name)"
    return "write a plain number without a unit"


def _num(x: float) -> str:
    return f"{x:.6g}"


def range_text(f: dataclasses.Field) -> str | None:
    """The declared range of a numeric field, as a rule says it ('between 0 and 1 mm')."""
    m = f.metadata
    unit = f" {m['unit']}" if m.get("unit") else ""
    lo, hi, gt = m.get("min"), m.get("max"), m.get("gt")
    if hi is None or (lo is None and gt is None):
        return None
    if lo is not None and (gt is None or lo > gt):
        return f"between {_num(lo)} and {_num(hi)}{unit}"
    return f"above {_num(gt)} and at most {_num(hi)}{unit}"


def in_range(f: dataclasses.Field, x: float) -> bool:
    m = f.metadata
    lo, hi, gt = m.get("min"), m.get("max"), m.get("gt")
    return not ((lo is not None and x < lo) or (gt is not None and not x > gt) or (hi is not None and x > hi))


def _check_range(f: dataclasses.Field, value: Any, path: KeyPath, ctx: Ctx) -> bool:
    """Every number of the value (each item of a list) inside the field's declared range."""
    if isinstance(value, bool) or value is None:
        return True
    if isinstance(value, tuple):
        items = [(f"item {i + 1} of {_num_list(value)}", v) for i, v in enumerate(value)]
    else:
        items = [("", value)]
    ok = True
    for what, v in items:
        if not isinstance(v, int | float) or isinstance(v, bool) or in_range(f, v):
            continue
        ok = False
        text = range_text(f) or "inside its range"
        rule = f"{what} must be {text}" if what else f"must be {text}"
        ctx.problem(path, v if what else value, rule[0].upper() + rule[1:] if what else rule,
                    f"use a value {text}" + (f" for {what}" if what else ""))
    return ok


def _num_list(values) -> str:
    return "[" + ", ".join(_num(v) if isinstance(v, int | float) else repr(v) for v in values) + "]"


def _check_choice(f: dataclasses.Field, value: Any, path: KeyPath, ctx: Ctx) -> bool:
    choices = f.metadata.get("choices")
    if choices is None:
        return True
    names = list(choices())
    if value in names:
        return True
    close = difflib.get_close_matches(str(value), names, n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    ctx.problem(path, value, "must be one of " + ", ".join(repr(n) for n in names),
                f"{hint}use one of: {', '.join(names)}")
    return False


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    """The resolved field types of a schema class (resolving them is slow; they never change)."""
    return get_type_hints(cls)


@functools.cache
def _fields(cls: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls) if f.init}


def build(cls: type, data: Any, path: KeyPath, ctx: Ctx) -> Any:
    """Build dataclass ``cls`` from a mapping; MISSING if it could not be built."""
    if not isinstance(data, dict):
        ctx.problem(path, data, "must be a mapping of keys", f"write the keys of {dotted(path) or 'the file'} "
                    "one per line, indented under it")
        return MISSING
    hints, fields = _hints(cls), _fields(cls)
    for key in data:
        if key not in fields:
            close = difflib.get_close_matches(str(key), list(fields), n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            ctx.problem(path + (str(key),), data[key], f"unknown key in {dotted(path) or 'the top level'}",
                        f"{hint}known keys: {', '.join(fields)}")
    kwargs: dict[str, Any] = {}
    ok = True
    for name, f in fields.items():
        sub = path + (name,)
        if name not in data:
            if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING:
                continue
            ctx.problem(sub, MISSING, "required key is missing",
                        f"add '{name}' (see templates/ for its meaning and default)")
            ok = False
            continue
        ctx.fields[sub] = f
        value = convert(hints[name], data[name], sub, ctx)
        if value is MISSING:
            ok = False
            continue
        _check_range(f, value, sub, ctx)  # kept: the rules still run, so every problem is reported at once
        if not _check_choice(f, value, sub, ctx):
            ok = False
            continue
        kwargs[name] = value
    if not ok:
        return MISSING
    return cls(**kwargs)


def rebuilt(obj: Any, changes: dict, path: KeyPath, ctx: Ctx) -> Any:
    """``obj`` (a dataclass :func:`build` made) with the raw mapping ``changes`` merged in
    as ``merge`` merges a child file: the changed fields are converted and checked as
    :func:`build` does, in its order, the rest are kept (they were checked when ``obj``
    was built), so the result and the problems recorded are those of building the merged
    data. MISSING if a changed value fails; None where a change is not a value in place
    (an unknown key, a new entry of a mapping, a mapping where there was none), which only
    a whole build can judge."""
    cls = type(obj)
    hints, fields = _hints(cls), _fields(cls)
    if any(key not in fields for key in changes):
        return None
    new: dict[str, Any] = {}
    ok = True
    for name, f in fields.items():
        if name not in changes:
            continue
        raw, sub = changes[name], path + (name,)
        ctx.fields[sub] = f
        value = _rebuilt_value(getattr(obj, name), hints[name], raw, sub, ctx)
        if value is None and raw is not None:
            return None
        if value is MISSING:
            ok = False
            continue
        _check_range(f, value, sub, ctx)
        if not _check_choice(f, value, sub, ctx):
            ok = False
            continue
        new[name] = value
    return dataclasses.replace(obj, **new) if ok else MISSING


def _rebuilt_value(current: Any, tp: Any, raw: Any, path: KeyPath, ctx: Ctx) -> Any:
    """One changed field's value for :func:`rebuilt`: converted, or rebuilt where it is a
    dataclass or a mapping of dataclasses (every entry checked, in the mapping's order);
    None where only a whole build can judge it."""
    if not isinstance(raw, dict):
        return convert(tp, raw, path, ctx)
    if dataclasses.is_dataclass(current):
        return rebuilt(current, raw, path, ctx)
    if not isinstance(current, dict) or any(
            k not in current or not dataclasses.is_dataclass(current[k]) or not isinstance(v, dict)
            for k, v in raw.items()):
        return None
    out, ok = dict(current), True
    for k in current:
        if k in raw:
            out[k] = rebuilt(current[k], raw[k], path + (str(k),), ctx)
            if out[k] is None:
                return None
            ok = ok and out[k] is not MISSING
    return out if ok else MISSING


def to_plain(obj: Any) -> Any:
    """Dataclasses/enums/tuples -> plain JSON-able data (for hashing, show, diff)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, dict):
        return {str(k): to_plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_plain(v) for v in obj]
    return obj


def field_units(cls: type, prefix: KeyPath = ()) -> dict[KeyPath, str]:
    """Units of every leaf field of a schema, by key path (for show and diff)."""
    out: dict[KeyPath, str] = {}
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        union = get_origin(tp) in (typing.Union, types.UnionType)
        args = [a for a in get_args(tp) if a is not type(None)] if union else [tp]
        if dataclasses.is_dataclass(args[0]):
            out.update(field_units(args[0], prefix + (f.name,)))
        else:
            out[prefix + (f.name,)] = f.metadata.get("unit", "")
    return out
