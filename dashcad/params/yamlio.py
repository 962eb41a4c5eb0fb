"""YAML reading that remembers where every value came from (file and line), rejects
duplicate keys and turns syntax errors into :class:`~dashcad.errors.Problem` objects."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from dashcad.errors import MISSING, Problem

KeyPath = tuple[str, ...]


def dotted(path: KeyPath) -> str:
    return ".".join(path)


def load_yaml(path: Path, shown: str) -> tuple[Any, dict[KeyPath, int], list[Problem]]:
    """Parse ``path``; return (data, {key path: 1-based line}, problems).

    ``shown`` is how the file is named in messages (usually relative to the cwd)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        return None, {}, [Problem(shown, "", MISSING, f"cannot read the file ({e.strerror})",
                                  "check the path and its permissions")]
    try:
        node = yaml.compose(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        what = getattr(e, "problem", None) or str(e).splitlines()[0]
        return None, {}, [Problem(shown, "", MISSING, f"malformed YAML: {what}",
                                  "fix the syntax near that line (indentation, a missing ':' "
                                  "or an unclosed quote or bracket)", line)]
    if node is None:
        return None, {}, [Problem(shown, "", MISSING, "the file is empty",
                                  "start it with 'schema_version: 1' and 'extends: <design>'")]
    lines: dict[KeyPath, int] = {}
    problems: list[Problem] = []
    _walk(node, (), lines, problems, shown)
    loader = yaml.SafeLoader("")
    try:
        data = loader.construct_document(node)
    except yaml.YAMLError as e:  # e.g. an unhashable key
        return None, {}, [Problem(shown, "", MISSING, f"malformed YAML: {e}", "fix the syntax")]
    return data, lines, problems


def _walk(node, path: KeyPath, lines, problems, shown) -> None:
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            key = str(key_node.value)
            line = key_node.start_mark.line + 1
            if key in seen:
                problems.append(Problem(shown, dotted(path + (key,)), MISSING,
                                        f"duplicate key (first set on line {seen[key]})",
                                        "keep one of the two entries", line))
            seen[key] = line
            _walk(value_node, path + (key,), lines, problems, shown)
            lines[path + (key,)] = line
