"""Binary STL, written with numpy: fixed header, float32, no timestamps, so the same mesh
always gives the same bytes."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def stl_bytes(vertices: np.ndarray, faces: np.ndarray, header: str = "dashcad") -> bytes:
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    rec = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"] = n
    rec["v"] = tri
    head = header.encode("ascii", "replace")[:80].ljust(80, b" ")
    return head + np.uint32(len(f)).tobytes() + rec.tobytes()


def write_stl(path: Path, vertices: np.ndarray, faces: np.ndarray, header: str = "dashcad") -> bytes:
    data = stl_bytes(vertices, faces, header)
    path.write_bytes(data)
    return data
