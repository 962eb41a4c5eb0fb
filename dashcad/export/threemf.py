"""3MF plates written with the standard library, deterministically.

Common writers (trimesh's among them) put random UUIDs into every file and write no
materials; this one writes one object per part with its base material and colour, one
build item per copy (so a slicer sees the real quantities), fixed zip timestamps and no
random identifiers: the same plate always gives the same bytes.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

CONTENT_TYPES = """<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
</Types>
"""
RELS = """<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"""


@dataclass(frozen=True)
class PlateObject:
    name: str
    vertices: np.ndarray  # print frame, mm
    faces: np.ndarray
    positions: tuple[tuple[float, float], ...]  # (x, y) of every copy on the bed


def _hex(rgba) -> str:
    return "#" + "".join(f"{int(round(max(0.0, min(1.0, c)) * 255)):02X}" for c in rgba)


def model_xml(title: str, application: str, material_name: str, rgba, objects: list[PlateObject]) -> str:
    out = io.StringIO()
    w = out.write
    w('<?xml version="1.0" encoding="UTF-8"?>\n')
    w('<model unit="millimeter" xml:lang="en-US" '
      'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">\n')
    w(f' <metadata name="Title">{escape(title)}</metadata>\n')
    w(f' <metadata name="Application">{escape(application)}</metadata>\n')
    w(' <resources>\n')
    w(f'  <basematerials id="1">\n   <base name="{escape(material_name)}" displaycolor="{_hex(rgba)}"/>\n'
      '  </basematerials>\n')
    for i, obj in enumerate(objects):
        w(f'  <object id="{i + 2}" type="model" name="{escape(obj.name)}" pid="1" pindex="0">\n')
        w('   <mesh>\n    <vertices>\n')
        for x, y, z in np.asarray(obj.vertices, dtype=np.float64):
            w(f'     <vertex x="{x:.5f}" y="{y:.5f}" z="{z:.5f}"/>\n')
        w('    </vertices>\n    <triangles>\n')
        for a, b, c in np.asarray(obj.faces, dtype=np.int64):
            w(f'     <triangle v1="{a}" v2="{b}" v3="{c}"/>\n')
        w('    </triangles>\n   </mesh>\n  </object>\n')
    w(' </resources>\n <build>\n')
    for i, obj in enumerate(objects):
        for x, y in obj.positions:
            w(f'  <item objectid="{i + 2}" transform="1 0 0 0 1 0 0 0 1 {x:.4f} {y:.4f} 0"/>\n')
    w(' </build>\n</model>\n')
    return out.getvalue()


def write_3mf(path: Path, title: str, application: str, material_name: str, rgba,
              objects: list[PlateObject]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, text in (("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS),
                           ("3D/3dmodel.model", model_xml(title, application, material_name, rgba, objects))):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            info.create_system = 3
            z.writestr(info, text.encode("utf-8"), compresslevel=6)
    data = buf.getvalue()
    path.write_bytes(data)
    return data
