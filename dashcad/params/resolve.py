"""Finding designs and resolving ``extends`` chains.

A design is either a path to a YAML file or a name looked up in the user's params folder
(``--params DIR``, ``$DASHCAD_PARAMS`` or ``./params``) first, then in the designs shipped
with dashcad (the thesis designs, package data ``dashcad.designs``). ``extends: NAME``
resolves beside the extending file first, then in those two folders, then in the
templates (``templates/`` beside the user's params folder, then the shipped ones). Each
file lists only what changed; mappings merge key by key, anything else is replaced.

Two top-level keys are not parameters: ``kind`` (absent or ``design`` in a design; other
kinds, e.g. ``design_space``, are files the design loaders and ``dashcad list`` skip) and
``provenance`` (where a generated design came from: operation, parents, seed; kept with
the design file itself, never inherited, and not part of the parameters or their hash).
"""

from __future__ import annotations

import difflib
import os
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from dashcad.errors import MISSING, DesignNotFound, ParamsError, Problem
from dashcad.params.yamlio import KeyPath, load_yaml, read_text
from dashcad.paths import is_safe_name

SCHEMA_VERSION = 1


def shipped(kind: str) -> Path:
    """The folder of the designs (``"designs"``) or templates (``"templates"``) shipped
    with dashcad: package data in a wheel, the checkout's params/ and templates/ in an
    editable install."""
    return Path(str(resources.files(f"dashcad.{kind}")))


MAX_EXTENDS = 32  # files in one extends chain (v7 is 9 deep: v7 .. v1, the template)


def shown_path(path: Path) -> str:
    """A path as the user would type it: relative to the cwd when inside it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def source_name(path: Path, pdir: Path | None = None, out: Path | None = None) -> str:
    """How the manifest names a parameter file, the same from any working folder:
    ``<dashcad>/designs/v7.yaml`` and ``<dashcad>/templates/dash-hand.yaml`` for shipped
    files, ``<params>/v8.yaml`` for one in the user's params folder (``<params>/../templates/``
    beside it), ``<out>/../designs/x.yaml`` for one in the folder holding the output folder
    ``out`` (a sweep's designs: the same bytes wherever the sweep folder is; not when that
    folder is the file system's root), else the absolute path."""
    p = path.resolve()
    roots = [(shipped("designs"), "<dashcad>/designs"), (shipped("templates"), "<dashcad>/templates")]
    if pdir is not None:
        roots += [(Path(pdir), "<params>"), (Path(pdir).resolve().parent / "templates", "<params>/../templates")]
    if out is not None:
        holder = Path(out).absolute().parent  # the folder the output folder (or its link) sits in
        roots += [(Path(out), "<out>")] + ([(holder, "<out>/..")] if holder.parent != holder else [])
    for root, label in roots:
        try:
            return f"{label}/{p.relative_to(root.resolve()).as_posix()}"
        except ValueError:
            continue
    return p.as_posix()


def params_dir(explicit: str | os.PathLike | None = None) -> Path:
    """The user's params folder: explicit, $DASHCAD_PARAMS, ./params, else the shipped
    designs' folder."""
    if explicit:
        return Path(explicit)
    env = os.environ.get("DASHCAD_PARAMS")
    if env:
        return Path(env)
    local = Path("params")
    if local.is_dir():
        return local
    return shipped("designs")


def own_params_dir(explicit: str | os.PathLike | None = None) -> Path:
    """Where the user's new designs go: explicit, $DASHCAD_PARAMS, else ./params (never
    the shipped designs' folder)."""
    return Path(explicit or os.environ.get("DASHCAD_PARAMS") or "params")


def _unique(dirs: list[Path]) -> list[Path]:
    out: list[Path] = []
    for d in dirs:
        if d.resolve() not in [o.resolve() for o in out]:
            out.append(d)
    return out


def design_dirs(pdir: Path) -> list[Path]:
    """Where design names are looked up, in order: the user's folder, the shipped designs."""
    return _unique([Path(pdir), shipped("designs")])


def templates_dir(pdir: Path) -> Path:
    """``templates/`` beside the user's params folder, else the shipped templates."""
    beside = Path(pdir).resolve().parent / "templates"
    return beside if beside.is_dir() else shipped("templates")


def template_dirs(pdir: Path) -> list[Path]:
    return _unique([templates_dir(pdir), shipped("templates")])


DESIGN_KIND = "design"
_KIND_RE = re.compile(r"^kind:\s*['\"]?([A-Za-z0-9_]+)", re.MULTILINE)


def file_kind(path: Path) -> str:
    """The ``kind:`` of a parameter file (read from its top-level line, without parsing
    the whole file); ``design`` when there is none."""
    m = _KIND_RE.search(_safe_text(path))
    return m.group(1) if m else DESIGN_KIND


def list_files(pdir: Path, kind: str = DESIGN_KIND) -> list[Path]:
    """The parameter files of one kind in a folder, by name."""
    return sorted((p for p in pdir.glob("*.yaml") if p.is_file() and file_kind(p) == kind), key=lambda p: p.stem)


def list_designs(pdir: Path) -> list[Path]:
    """Every design that a name finds: the user's folder's, then the shipped ones that
    none of those shadows; sorted by name."""
    found: dict[str, Path] = {}
    for d in design_dirs(pdir):
        for p in sorted(d.glob("*.yaml")) if d.is_dir() else []:
            if p.is_file() and file_kind(p) == DESIGN_KIND:
                found.setdefault(p.stem, p)
    return [found[k] for k in sorted(found)]


def is_shipped(path: Path) -> bool:
    """One of the designs shipped with dashcad (the thesis's), not a user's own file (in
    an editable install a user's file may sit beside them)."""
    from dashcad.designs import SHIPPED
    return path.resolve().parent == shipped("designs").resolve() and path.stem in SHIPPED


def find_design(design: str, pdir: Path) -> Path:
    """Resolve a design name or path to a file, or raise DesignNotFound."""
    as_path = Path(design)
    if as_path.suffix in (".yaml", ".yml") or os.sep in design or "/" in design:
        if as_path.is_file():
            return as_path
        if as_path.exists():
            what = "a folder" if as_path.is_dir() else "not a regular file"
            raise DesignNotFound(f"'{design}' is {what}, not a design file\n"
                                 "  fix:  give the path of a design's YAML file")
        raise DesignNotFound(
            f"design file '{design}' does not exist\n  fix:  check the path, or give a design "
            f"name from {shown_path(pdir)}/ (see 'dashcad list')")
    for folder in design_dirs(pdir):
        candidate = folder / f"{design}.yaml"
        if candidate.is_file():
            return candidate
    names = [p.stem for p in list_designs(pdir)]
    close = difflib.get_close_matches(design, names, n=3)
    hint = f"did you mean {', '.join(close)}? " if close else ""
    avail = ", ".join(names) if names else "(none)"
    raise DesignNotFound(
        f"design '{design}' is not in {' or '.join(shown_path(d) + '/' for d in design_dirs(pdir))} "
        f"(available: {avail})\n"
        f"  fix:  {hint}use 'dashcad list', pass a path to a YAML file, or set --params DIR")


@dataclass
class Resolved:
    """The merged data of an extends chain, with the origin of every value."""

    data: dict[str, Any]
    origins: dict[KeyPath, tuple[str, int | None]]
    chain: list[Path]  # most basic first, the design itself last
    sources: dict[str, str] = field(default_factory=dict)  # shown path -> text (for comments)
    provenance: dict | None = None  # the design file's own provenance block, if any


def resolve(path: Path, pdir: Path) -> Resolved:
    """Load ``path`` and everything it extends; raise ParamsError listing every problem."""
    problems: list[Problem] = []
    out = _resolve(path, pdir, [], problems)
    if problems or out is None:
        raise ParamsError(problems)
    return out


def _lookup_parent(name: str, child: Path, pdir: Path) -> tuple[Path | None, list[Path]]:
    """The file ``extends: name`` means: beside the child, in the user's folder, in the
    shipped designs, in the templates; never the child itself (a user's own v7.yaml may
    extend the shipped v7)."""
    rel = Path(name)
    if rel.suffix not in (".yaml", ".yml"):
        rel = rel.with_name(rel.name + ".yaml")
    tried = []
    for base in _unique([child.parent, *design_dirs(pdir), *template_dirs(pdir)]):
        cand = rel if rel.is_absolute() else base / rel
        tried.append(cand)
        if cand.is_file() and (rel.is_absolute() or cand.resolve() != child.resolve()):
            return cand, tried
    return None, tried


def extends_target(name: str, child: Path, pdir: Path) -> Path | None:
    """The file ``extends: name`` in ``child`` would resolve to (None: none)."""
    return _lookup_parent(name, child, pdir)[0]

def outside_folder(path: Path, folder: Path) -> str | None:
    """Where ``path`` really leads when a symbolic link takes it out of ``folder``."""
    real, base = os.path.realpath(path), os.path.realpath(folder)
    return None if os.path.commonpath([real, base]) == base else real


def _resolve(path: Path, pdir: Path, stack: list[Path], problems: list[Problem]) -> Resolved | None:
    shown = shown_path(path)
    if len(stack) >= MAX_EXTENDS:
        chain = " -> ".join(p.stem for p in stack[:3]) + " -> ... -> " + path.stem
        problems.append(Problem(shown_path(stack[-1]), "extends", path.stem,
                                f"an extends chain may be at most {MAX_EXTENDS} files deep ({chain})",
                                "extend a design nearer the template (or copy the values you need)"))
        return None
    data, lines, found = load_yaml(path, shown)
    problems.extend(found)
    if data is None:
        return None
    if not isinstance(data, dict):
        kind = {"list": "a list", "str": "one line of text"}.get(type(data).__name__, f"a single {type(data).__name__}")
        problems.append(Problem(shown, "", MISSING, f"the top level must be a mapping of keys (this file holds {kind})",
                                "write 'key: value' lines, starting with 'schema_version: 1'", 1))
        return None
    version = data.pop("schema_version", MISSING)
    if version is MISSING:
        problems.append(Problem(shown, "schema_version", MISSING, "every parameter file names its schema version",
                                f"add 'schema_version: {SCHEMA_VERSION}' at the top", 1))
    elif version != SCHEMA_VERSION:
        problems.append(Problem(shown, "schema_version", version,
                                f"this dashcad reads schema version {SCHEMA_VERSION}",
                                f"set 'schema_version: {SCHEMA_VERSION}' (and check the keys against "
                                "templates/)", lines.get(("schema_version",))))
    _kind_and_provenance(data, shown, lines, problems)
    provenance = data.pop("provenance", None)
    origins = {k: (shown, v) for k, v in lines.items()
               if k and k[0] not in ("schema_version", "kind", "provenance")}
    parent_name = data.pop("extends", None)
    origins.pop(("extends",), None)
    chain = [path]
    merged: dict[str, Any] = data
    sources = {shown: _safe_text(path)}
    if parent_name is not None:
        line = lines.get(("extends",))
        if not isinstance(parent_name, str):
            problems.append(Problem(shown, "extends", parent_name, "extends names one design or template",
                                    "write 'extends: v6' or 'extends: dash-hand'", line))
            return None
        if not _usable_extends(parent_name):
            problems.append(Problem(shown, "extends", parent_name, "extends names one design or template "
                                    "(a name, or the path of a .yaml file)",
                                    "write 'extends: v6' or 'extends: dash-hand'", line))
            return None
        try:
            parent, tried = _lookup_parent(parent_name, path, pdir)
        except OSError as e:
            problems.append(Problem(shown, "extends", parent_name, f"cannot look it up ({e.strerror or e})",
                                    "write 'extends: v6' or 'extends: dash-hand'", line))
            return None
        if parent is None:
            where = ", ".join(dict.fromkeys(shown_path(t.parent) + "/" for t in tried))
            problems.append(Problem(shown, "extends", parent_name,
                                    f"the design it extends must exist (looked in {where})",
                                    "fix the name, or create the file (dashcad new NAME --from V)", line))
            return None
        escaped = None if _is_path(parent_name) else outside_folder(parent, parent.parent)
        if escaped is not None:
            problems.append(Problem(shown, "extends", parent_name,
                                    f"{parent} is a symbolic link to {escaped}, outside its folder",
                                    "copy the design into the folder, or write its path in extends", line))
            return None
        resolved_stack = [p.resolve() for p in stack + [path]]
        if parent.resolve() in resolved_stack:
            cycle = " -> ".join(p.stem for p in stack + [path, parent])
            problems.append(Problem(shown, "extends", parent_name, f"extends must not be circular ({cycle})",
                                    "make the oldest design extend a template in templates/", line))
            return None
        base = _resolve(parent, pdir, stack + [path], problems)
        if base is None:
            return None
        merged = merge(base.data, data)
        base_origins = {k: v for k, v in base.origins.items() if not _overridden(k, data)}
        base_origins.update(origins)
        origins = base_origins
        chain = base.chain + [path]
        sources = {**base.sources, **sources}
    return Resolved(merged, origins, chain, sources, provenance if isinstance(provenance, dict) else None)


def _kind_and_provenance(data: dict, shown: str, lines: dict, problems: list[Problem]) -> None:
    kind = data.pop("kind", DESIGN_KIND)
    if kind != DESIGN_KIND:
        problems.append(Problem(shown, "kind", kind, "this file is not a design (only designs build or extend)",
                                f"use it where a {kind} file is asked for (e.g. --space FILE), or remove 'kind:'",
                                lines.get(("kind",))))
    prov = data.get("provenance")
    if prov is not None and not isinstance(prov, dict):
        problems.append(Problem(shown, "provenance", prov, "provenance is a mapping (operation, parents, seed, ...)",
                                "write 'provenance: {operation: mutate, parents: [v7], seed: 0}' or remove it",
                                lines.get(("provenance",))))


def _usable_extends(name: str) -> bool:
    if _is_path(name):
        return len(name) <= 1024 and "\0" not in name
    return is_safe_name(name.removesuffix(".yaml").removesuffix(".yml"))


def _is_path(name: str) -> bool:
    return "/" in name or os.sep in name or Path(name).is_absolute()


def _overridden(path: KeyPath, child: dict) -> bool:
    """True when ``child`` replaces the value at ``path`` (or one of its ancestors)."""
    node: Any = child
    for key in path:
        if not isinstance(node, dict) or key not in node:
            return False
        node = node[key]
        if not isinstance(node, dict):
            return True
    return False


def merge(base: Any, child: Any) -> Any:
    """``child`` over ``base``: mappings merge key by key, anything else is replaced."""
    if isinstance(base, dict) and isinstance(child, dict):
        out = dict(base)
        for k, v in child.items():
            out[k] = merge(base[k], v) if k in base else v
        return out
    return child


def _safe_text(path: Path) -> str:
    text, _ = read_text(path, str(path))
    return text or ""
