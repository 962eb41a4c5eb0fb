"""Self-penetration of built hands over a 5^4 joint grid per finger (the figures in the
README's "Contacts"): ``python scripts/self_penetration.py v1 v2 ... [--out DIR]``.

Builds each design's simulation model (``--only sim``) into DIR (default: a temporary
folder) and prints, per design, the worst penetration in mm of each class over the four
fingers (dashcad/families/hand/selfcollision.py says what the classes are)."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from dashcad import families
from dashcad.build import BuildOptions, build
from dashcad.families.hand.selfcollision import CLASSES, self_penetration


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("designs", nargs="+")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="dashcad-selfpen-"))
    print("design  " + "  ".join(f"{c:>10}" for c in CLASSES) + "   (worst mm over the four fingers)")
    for name in args.designs:
        res = build(families.load_design(name), BuildOptions(out_dir=out, only="sim", preview=False, report=False))
        mjcf = res.out / res.manifest["targets"]["sim"]["model"]
        rep = self_penetration(mjcf)
        print(f"{name:<8}" + "  ".join(f"{max(r[c][0] for r in rep.values()):10.2f}" for c in CLASSES))


if __name__ == "__main__":
    main()
