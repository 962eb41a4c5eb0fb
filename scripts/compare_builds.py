#!/usr/bin/env python3
"""Build every design in params/ at two commits and compare the outputs file by file.

    python scripts/compare_builds.py OLD_COMMIT [NEW_COMMIT]   (NEW defaults to the work tree)

Each commit is checked out into a temporary git worktree and built there with this
interpreter (PYTHONPATH points at the worktree, so the installed dashcad is not used),
with one shared CoACD cache. Prints, per design, the files that differ (a design that
exists at one commit only is listed as such); manifest.json is compared key by key, so a
renamed field shows as such. Exit code 1 if anything differs. The temporary folder is
removed at the end.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def checkout(commit: str | None, where: Path) -> Path:
    if commit is None:
        return REPO
    r = subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(where), commit],
                       capture_output=True, text=True)
    if r.returncode:
        raise SystemExit(f"error: cannot check out {commit}: {r.stderr.strip().splitlines()[-1]}\n"
                         "  fix:  give a commit, branch or tag of this repository")
    return where


def build_all(tree: Path, out: Path, cache: Path) -> dict[str, dict[str, str]]:
    env = dict(os.environ, PYTHONPATH=str(tree), DASHCAD_CACHE=str(cache), MUJOCO_GL="egl")
    designs = sorted(p.stem for p in (tree / "params").glob("*.yaml") if not _other_kind(p))
    hashes = {}
    for name in designs:
        cmd = [sys.executable, "-m", "dashcad", "build", name, "--out", str(out), "-q", "-j", "2"]
        proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
        if proc.returncode:
            print(f"{tree.name}: build {name} failed:\n{proc.stderr}", file=sys.stderr)
            hashes[name] = {}
            continue
        root = out / name
        hashes[name] = {}
        for p in sorted(root.rglob("*")):
            if p.is_file():
                data = p.read_bytes()
                if p.name == "manifest.json":
                    data = neutral_sources(data, tree)
                    p.write_bytes(data)
                hashes[name][str(p.relative_to(root))] = hashlib.sha256(data).hexdigest()
    return hashes


def neutral_sources(manifest: bytes, tree: Path) -> bytes:
    """The manifest with its source paths in one form for every tree: absolute paths
    relative to the tree, and the shipped-design names (an editable install ships this
    checkout's params/, so the work tree's designs count as shipped and a worktree's do
    not; that depends on the installation, not on the commit) as params-folder names."""
    data = manifest.replace(str(tree).encode() + b"/", b"")
    return data.replace(b'"<dashcad>/designs/', b'"<params>/').replace(b'"<dashcad>/templates/',
                                                                       b'"<params>/../templates/')


def _other_kind(path: Path) -> bool:
    """A parameter file that is not a design (e.g. ``kind: design_space``)."""
    import re
    m = re.search(r"^kind:\s*(\S+)", path.read_text(), re.MULTILINE)
    return m is not None and m.group(1) != "design"


def flat(node, prefix=""):
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            out.update(flat(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: node}


def main() -> int:
    old = sys.argv[1]
    new = sys.argv[2] if len(sys.argv) > 2 else None
    tmp = Path(tempfile.mkdtemp(prefix="dashcad-compare-"))
    trees = []
    try:  # the worktrees and the temporary folder go, whatever happens (a failed checkout, Ctrl-C)
        trees = [checkout(old, tmp / "old"), checkout(new, tmp / "new")]
        a = build_all(trees[0], tmp / "out-old", tmp / "cache")
        b = build_all(trees[1], tmp / "out-new", tmp / "cache")
        return report(a, b, tmp)
    finally:
        for t in trees:
            if t != REPO:
                subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(t)], capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)


def report(a: dict, b: dict, tmp: Path) -> int:
    differ = 0
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            differ += 1
            print(f"{name:<24} only in {'the new tree' if name in b else 'the old tree'}")
            continue
        fa, fb = a[name], b[name]
        bad = sorted(k for k in set(fa) | set(fb) if fa.get(k) != fb.get(k))
        files = len(set(fa) | set(fb))
        if not bad:
            print(f"{name:<24} {files:4d} files identical")
            continue
        differ += 1
        print(f"{name:<24} {files:4d} files, {len(bad)} differ: {', '.join(bad[:8])}")
        if "manifest.json" in bad and "manifest.json" in fa and "manifest.json" in fb:
            ma = flat(json.loads((tmp / "out-old" / name / "manifest.json").read_text()))
            mb = flat(json.loads((tmp / "out-new" / name / "manifest.json").read_text()))
            for k in sorted(set(ma) | set(mb)):
                if ma.get(k) != mb.get(k) and not k.startswith("files.") and not k.endswith("sha256"):
                    print(f"    manifest {k}: {str(ma.get(k))[:60]} -> {str(mb.get(k))[:60]}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
