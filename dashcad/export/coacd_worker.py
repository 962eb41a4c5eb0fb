"""One CoACD decomposition in its own process: ``python -m dashcad.export.coacd_worker
IN.npz OUT.npz``. CoACD can abort the whole process on some inputs, so the parent only
ever sees an exit code. Keep the imports light (numpy and coacd only).

Testing hook: if DASHCAD_COACD_FAULT is set and is a substring of the job's name (or is
"all"), the worker aborts like a crashing CoACD would.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np


def main(src: str, dst: str) -> int:
    data = np.load(src, allow_pickle=False)
    settings = json.loads(str(data["settings"]))
    name = str(data["name"])
    fault = os.environ.get("DASHCAD_COACD_FAULT")
    if fault and (fault == "all" or fault in name):
        os.abort()
    import coacd
    coacd.set_log_level("error")
    mesh = coacd.Mesh(data["vertices"].astype(np.float64), data["faces"].astype(np.int32))
    parts = coacd.run_coacd(mesh, **settings)
    arrays = {}
    for i, (v, f) in enumerate(parts):
        arrays[f"v{i}"] = np.asarray(v, dtype=np.float64)
        arrays[f"f{i}"] = np.asarray(f, dtype=np.int32)
    np.savez(dst + ".tmp.npz", n=np.array(len(parts)), **arrays)
    os.replace(dst + ".tmp.npz", dst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
