"""YAML reading that remembers where every value came from (file and line), rejects
duplicate keys and turns syntax errors into :class:`~dashcad.errors.Problem` objects.

Reading is bounded, whatever the file holds: at most :data:`MAX_FILE_BYTES`, UTF-8 text
only (other encodings and binary files are named as such), no aliases (``*name``: they
expand exponentially, the "billion laughs"), at most :data:`MAX_DEPTH` levels of nesting
and :data:`MAX_NODES` values. Numbers follow YAML 1.2 as well as 1.1: ``1e-06`` and
``1e308`` are numbers (Python prints floats that way), not text.
"""

from __future__ import annotations

import copy
import functools
import os
import re
import stat
from pathlib import Path
from typing import Any

import yaml

from dashcad.errors import MISSING, Problem

KeyPath = tuple[str, ...]

MAX_FILE_BYTES = 256 * 1024  # the largest shipped parameter file is about 8 KB
MAX_DEPTH = 32  # nesting levels (the schemas use at most 5)
MAX_NODES = 20_000  # keys and values in one file (the templates hold about 400)

_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class Loader(_Base):  # type: ignore[misc, valid-type]
    """The safe loader, with YAML 1.2's float forms (no dot, unsigned exponent)."""


Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+|[-+]?\.[0-9]+[eE][-+]?[0-9]+)$"),
    list("-+0123456789."))


def dotted(path: KeyPath) -> str:
    return ".".join(path)


def _problem(shown: str, rule: str, fix: str, line: int | None = None) -> Problem:
    return Problem(shown, "", MISSING, rule, fix, line)


def read_text(path: Path, shown: str) -> tuple[str | None, list[Problem]]:
    """The file's text, or the problems that stop it being read: not a regular file, too
    large, not UTF-8 (UTF-16/32 and binary files are named as such)."""
    try:
        with open(path, "rb") as f:
            info = os.fstat(f.fileno())
            if not stat.S_ISREG(info.st_mode):
                return None, [_problem(shown, "is not a regular file", "give a YAML file")]
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        return None, [_problem(shown, f"cannot read the file ({e.strerror or e})",
                               "check the path and its permissions")]
    if len(data) > MAX_FILE_BYTES:
        return None, [_problem(shown, f"the file is larger than {MAX_FILE_BYTES // 1024} KB "
                                      "(a design file is a few KB)",
                               "check that this is a design file; list only what changes from the design it extends")]
    for bom, name in ((b"\xff\xfe\x00\x00", "UTF-32"), (b"\x00\x00\xfe\xff", "UTF-32"),
                      (b"\xff\xfe", "UTF-16"), (b"\xfe\xff", "UTF-16")):
        if data.startswith(bom):
            return None, [_problem(shown, f"the file is {name} text; dashcad reads UTF-8",
                                   "save it as UTF-8 (in most editors: 'Save with encoding', UTF-8)")]
    half = len(data) // 2
    if half >= 2 and max(data[1::2].count(0), data[0::2].count(0)) > 0.9 * half:  # every other byte NUL
        return None, [_problem(shown, "the file looks like UTF-16 text (no byte-order mark); dashcad reads UTF-8",
                               "save it as UTF-8 (in most editors: 'Save with encoding', UTF-8)")]
    if b"\x00" in data:
        line = data[:data.index(b"\x00")].count(b"\n") + 1
        return None, [_problem(shown, "the file is binary (it holds NUL bytes), not YAML text",
                               "give a YAML design file, or remove this file from the params folder", line)]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        return None, [_problem(shown, f"the file is not UTF-8 text (byte 0x{data[e.start]:02X} on line {line}; "
                                      "Latin-1 or Windows-1252 perhaps)",
                               "save it as UTF-8 (in most editors: 'Save with encoding', UTF-8)", line)]
    return text.removeprefix("\ufeff"), []


def _check_events(text: str, shown: str) -> list[Problem]:
    """Refuse aliases, deep nesting and huge documents before anything is built."""
    depth = nodes = 0
    try:
        for ev in yaml.parse(text, Loader=Loader):
            line = ev.start_mark.line + 1 if ev.start_mark is not None else None
            if isinstance(ev, yaml.AliasEvent):
                return [_problem(shown, f"YAML aliases (*{_cut(ev.anchor)}) are not allowed in parameter files",
                                 "write the value out in full (designs share values through 'extends')", line)]
            if isinstance(ev, yaml.MappingStartEvent | yaml.SequenceStartEvent):
                depth += 1
                if depth > MAX_DEPTH:
                    return [_problem(shown, f"nested more than {MAX_DEPTH} levels deep",
                                     "flatten the structure (the schemas nest at most 5 levels)", line)]
            elif isinstance(ev, yaml.MappingEndEvent | yaml.SequenceEndEvent):
                depth -= 1
            if isinstance(ev, yaml.ScalarEvent | yaml.MappingStartEvent | yaml.SequenceStartEvent):
                nodes += 1
                if nodes > MAX_NODES:
                    return [_problem(shown, f"the file holds more than {MAX_NODES} values",
                                     "check that this is a design file", line)]
    except yaml.YAMLError as e:
        return [_syntax(e, shown)]
    return []


def _cut(text: object, n: int = 40) -> str:
    s = str(text)
    return s if len(s) <= n else s[:n] + "..."


def _syntax(e: yaml.YAMLError, shown: str) -> Problem:
    mark = getattr(e, "problem_mark", None)
    line = mark.line + 1 if mark is not None else None
    what = getattr(e, "problem", None) or str(e).splitlines()[0]
    return _problem(shown, f"malformed YAML: {_cut(what, 160)}",
                    "fix the syntax near that line (indentation, a missing ':' or an unclosed quote or bracket)", line)


def load_yaml(path: Path, shown: str) -> tuple[Any, dict[KeyPath, int], list[Problem]]:
    """Parse ``path``; return (data, {key path: 1-based line}, problems).

    ``shown`` is how the file is named in messages (usually relative to the cwd). The file
    is read every time; the last few texts' parses are kept (by the text itself), so the
    templates a sweep's designs all extend are parsed once per process, and each caller
    gets its own copy of the data."""
    text, problems = read_text(path, shown)
    if text is None:
        return None, {}, problems
    data, lines, problems = _parse(text, shown)
    return copy.deepcopy(data), dict(lines), list(problems)


@functools.lru_cache(maxsize=64)
def _parse(text: str, shown: str) -> tuple[Any, dict[KeyPath, int], list[Problem]]:
    problems = _check_events(text, shown)
    if problems:
        return None, {}, problems
    try:
        node = yaml.compose(text, Loader=Loader)
    except yaml.YAMLError as e:
        return None, {}, [_syntax(e, shown)]
    if node is None:
        return None, {}, [_problem(shown, "the file is empty",
                                   "start it with 'schema_version: 1' and 'extends: <design>'")]
    lines: dict[KeyPath, int] = {}
    _walk(node, (), lines, problems, shown)
    if problems and any(p.rule.startswith("a key must be") for p in problems):
        return None, {}, problems
    try:
        data = Loader("").construct_document(node)
    except (yaml.YAMLError, ValueError, OverflowError) as e:  # an unknown tag, a bad timestamp...
        what = getattr(e, "problem", None) or str(e).splitlines()[0]
        mark = getattr(e, "problem_mark", None)
        return None, {}, [_problem(shown, f"malformed YAML: {_cut(what, 160)}",
                                   "write plain values: numbers, text, [lists] and key: value mappings",
                                   mark.line + 1 if mark is not None else None)]
    return data, lines, problems


def _walk(node, path: KeyPath, lines, problems, shown) -> None:
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            line = key_node.start_mark.line + 1
            if not isinstance(key_node, yaml.ScalarNode):
                problems.append(Problem(shown, dotted(path), MISSING, "a key must be a plain name, not a list or "
                                        "mapping", "write 'name: value'", line))
                continue
            key = str(key_node.value)
            if key in seen:
                again = value_node.value if isinstance(value_node, yaml.ScalarNode) else MISSING
                problems.append(Problem(shown, dotted(path + (key,)), again,
                                        f"duplicate key (first set on line {seen[key]})",
                                        "keep one of the two entries", line))
            seen[key] = line
            _walk(value_node, path + (key,), lines, problems, shown)
            lines[path + (key,)] = line
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            if isinstance(item, yaml.MappingNode | yaml.SequenceNode):
                _walk(item, path, {}, problems, shown)
