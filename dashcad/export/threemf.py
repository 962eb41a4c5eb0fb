"""Slicer-ready 3MF beds, written with the standard library, deterministically.

One file is one bed. Build items sit in the slicer's bed frame (origin at the bed corner,
the frame its bed shape is given in), each turned 90 degrees about z or not. Besides the
3MF core (one object per part with its base material and colour, one build item per copy,
so a slicer sees the real quantities) the file carries PrusaSlicer's own metadata, which
PrusaSlicer (and its forks) apply on load:

* ``Metadata/Slic3r_PE_model.config``: per-object settings (layer height, perimeters,
  infill, solid layers, thin walls), which beat the user's profile;
* ``Metadata/Slic3r_PE.config``: the whole-print profile (bed shape, nozzle, line widths,
  filament density and flow), which the user's own printer profile may override.

Two details of PrusaSlicer 2.5 matter: a model that does not declare
``slic3rpe:Version3mf`` has every multi-copy object split into one object per copy
*before* the per-object settings are applied (copies 2..n would print with the profile's
settings), and the first line of ``Slic3r_PE.config`` is never read (it holds a comment).

Every attribute value is escaped (names come from parameter files); fixed zip timestamps,
sorted entries and no random identifiers make the same bed always give the same bytes.
"""

from __future__ import annotations

import hashlib
import io
import re
import xml.etree.ElementTree as ET
import zipfile
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

CORE_NS = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
SLIC3RPE_NS = "http://schemas.slic3r.org/3mf/2017/06"
CONTENT_TYPES = """<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
 <Default Extension="config" ContentType="text/xml"/>
 <Override PartName="/Metadata/Slic3r_PE.config" ContentType="text/plain"/>
</Types>
"""
RELS = """<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"""
TURNED = "0 1 0 -1 0 0 0 0 1"  # +90 degrees about z (3MF row-vector convention: x' = -y, y' = x)
STRAIGHT = "1 0 0 0 1 0 0 0 1"


@dataclass(frozen=True)
class BedObject:
    """One part on a bed: its mesh (print frame, mm, footprint centred on x = y = 0), the
    slicer settings it is printed with, and where each copy goes."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    copies: tuple[tuple[float, float, bool], ...]  # (x, y, turned) in the bed frame, mm
    settings: dict[str, str] = field(default_factory=dict)  # PrusaSlicer per-object keys


@dataclass(frozen=True)
class Bed:
    title: str
    application: str
    material_name: str
    rgba: tuple[float, float, float, float]
    objects: tuple[BedObject, ...]
    profile: dict[str, str] = field(default_factory=dict)  # PrusaSlicer print-profile keys


def num(x: float) -> str:
    """Fixed formatting (no '-0', no trailing zeros): the same value, the same bytes."""
    s = f"{float(x):.5f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _hex(rgba) -> str:
    return "#" + "".join(f"{int(round(max(0.0, min(1.0, c)) * 255)):02X}" for c in rgba)


def escape(text: str) -> str:
    """XML character data: &, < and > escaped (xml.sax.saxutils.escape, whose import pulls
    in urllib and the email package)."""
    return text.replace("&", "&amp;").replace(">", "&gt;").replace("<", "&lt;")


def quoteattr(text: str) -> str:
    """An XML attribute value with its quotes, as xml.sax.saxutils.quoteattr writes it."""
    text = escape(text).replace("\n", "&#10;").replace("\r", "&#13;").replace("\t", "&#9;")
    if '"' not in text:
        return f'"{text}"'
    if "'" not in text:
        return f"'{text}'"
    return '"{}"'.format(text.replace('"', "&quot;"))


def _attrs(**kw) -> str:
    return "".join(f" {k}={quoteattr(str(v))}" for k, v in kw.items())


_TRAILING = re.compile(r"(?:(\.\d*?[1-9])|\.)0*(?=\n)")  # 1.50000 -> 1.5, 2.00000 -> 2
_NEG_ZERO = re.compile(r"^-0$", re.MULTILINE)


def nums(values: np.ndarray) -> list[str]:
    """:func:`num` of every value, formatted in one pass (the same strings)."""
    flat = np.asarray(values, dtype=np.float64).ravel()
    if not len(flat):
        return []
    text = ("%.5f\n" * len(flat)) % tuple(flat.tolist())
    text = _NEG_ZERO.sub("0", _TRAILING.sub(r"\1", text))
    return text.split("\n")[:-1]


_MESH_TEXT: OrderedDict[bytes, str] = OrderedDict()  # the last meshes' XML, by content
MESH_TEXTS_KEPT = 32


def mesh_text(vertices: np.ndarray, faces: np.ndarray) -> str:
    """A mesh's <mesh> element. The text of the last few meshes is kept by their bytes'
    digest: a process that writes the beds again after a change (``build --watch``)
    formats only the meshes that changed."""
    v, f = np.ascontiguousarray(vertices, dtype=np.float64), np.ascontiguousarray(faces, dtype=np.int64)
    key = hashlib.blake2b(v.tobytes() + b"|" + f.tobytes(), digest_size=20).digest() + bytes(str(v.shape), "ascii")
    if key in _MESH_TEXT:
        _MESH_TEXT.move_to_end(key)
        return _MESH_TEXT[key]
    s = nums(v)
    text = ("   <mesh>\n    <vertices>\n"
            + "".join(f'     <vertex x="{x}" y="{y}" z="{z}"/>\n' for x, y, z in zip(s[0::3], s[1::3], s[2::3],
                                                                                       strict=True))
            + "    </vertices>\n    <triangles>\n"
            + ('     <triangle v1="%d" v2="%d" v3="%d"/>\n' * len(f)) % tuple(f.ravel().tolist())
            + "    </triangles>\n   </mesh>\n")
    _MESH_TEXT[key] = text
    if len(_MESH_TEXT) > MESH_TEXTS_KEPT:
        _MESH_TEXT.popitem(last=False)
    return text


def model_xml(bed: Bed) -> str:
    """3D/3dmodel.model: objects ids 2.. (1 is the base material), one item per copy."""
    out = io.StringIO()
    w = out.write
    w('<?xml version="1.0" encoding="UTF-8"?>\n')
    w(f'<model{_attrs(unit="millimeter")} xml:lang="en-US"{_attrs(xmlns=CORE_NS)}'
      f'{_attrs(**{"xmlns:slic3rpe": SLIC3RPE_NS})}>\n')
    w(' <metadata name="slic3rpe:Version3mf">1</metadata>\n')
    w(f' <metadata name="Title">{escape(bed.title)}</metadata>\n')
    w(f' <metadata name="Application">{escape(bed.application)}</metadata>\n')
    w(' <resources>\n')
    w(f'  <basematerials id="1">\n   <base{_attrs(name=bed.material_name, displaycolor=_hex(bed.rgba))}/>\n'
      '  </basematerials>\n')
    for i, obj in enumerate(bed.objects):
        w(f'  <object{_attrs(id=i + 2, type="model", name=obj.name, pid=1, pindex=0)}>\n')
        w(mesh_text(obj.vertices, obj.faces))
        w('  </object>\n')
    w(' </resources>\n <build>\n')
    for i, obj in enumerate(bed.objects):
        for x, y, turned in obj.copies:
            w(f'  <item{_attrs(objectid=i + 2, transform=f"{TURNED if turned else STRAIGHT} {num(x)} {num(y)} 0")}/>\n')
    w(' </build>\n</model>\n')
    return out.getvalue()


def model_config_xml(bed: Bed) -> str:
    """Metadata/Slic3r_PE_model.config: each object's settings (``id`` is its id in the
    model; one volume spans all its triangles)."""
    root = ET.Element("config")
    for i, obj in enumerate(bed.objects):
        o = ET.SubElement(root, "object", id=str(i + 2), instances_count=str(len(obj.copies)))
        ET.SubElement(o, "metadata", type="object", key="name", value=obj.name)
        for k in sorted(obj.settings):
            ET.SubElement(o, "metadata", type="object", key=k, value=str(obj.settings[k]))
        v = ET.SubElement(o, "volume", firstid="0", lastid=str(len(obj.faces) - 1))
        ET.SubElement(v, "metadata", type="volume", key="name", value=obj.name)
        ET.SubElement(v, "metadata", type="volume", key="volume_type", value="ModelPart")
    ET.indent(root, space=" ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def profile_text(profile: dict[str, str]) -> str:
    """Metadata/Slic3r_PE.config: PrusaSlicer's '; key = value' lines (as at the end of its
    G-code). The first line is a comment: PrusaSlicer skips it. Keys not listed keep the
    user's (or PrusaSlicer's default) values."""
    head = "; dashcad print profile for PrusaSlicer; keys not listed keep your profile's values\n"
    body = "".join(f"; {k} = {' '.join(str(profile[k]).split())}\n" for k in sorted(profile))
    return head + body


def bed_bytes(bed: Bed) -> bytes:
    """The bed's 3MF, deflated at level 1: every build writes its beds, and level 6 took
    three times as long (40 against 14 ms for v7's) for files a fifth smaller."""
    files = [("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS), ("3D/3dmodel.model", model_xml(bed)),
             ("Metadata/Slic3r_PE_model.config", model_config_xml(bed))]
    if bed.profile:
        files.append(("Metadata/Slic3r_PE.config", profile_text(bed.profile)))
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, text in files:
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            info.create_system = 3
            z.writestr(info, text.encode("utf-8"), compresslevel=1)
    return buf.getvalue()


def write_3mf(path: Path, bed: Bed) -> bytes:
    data = bed_bytes(bed)
    path.write_bytes(data)
    return data
