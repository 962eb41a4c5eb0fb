"""Memoised solids change no byte: designs built one after another in one process (as a
sweep's worker builds them, sharing parts where their inputs are equal) give the same
meshes as each built with memoisation off."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys

import pytest
from conftest import PARAMS

from dashcad.families import load_design
from dashcad.geometry import memo
from dashcad.geometry.identity import solid_hash
from dashcad.geometry.solid import arrays


def digests(d) -> dict[str, str]:
    s = d.family.session(d)
    out = {f"part:{k}": _h(*arrays(p.solid)) for k, p in s.parts().items()}
    out.update({f"mesh:{k}": _h(v, f) for k, (v, f) in s.meshes().items()})
    return out


def _h(v, f) -> str:
    return hashlib.sha256(v.tobytes() + f.tobytes()).hexdigest()


def test_designs_built_in_any_order_match_fresh_builds(tmp_path, monkeypatch):
    # p47 shares v7's distal link and rigid parts; wide shares its fingers
    (tmp_path / "p47.yaml").write_text("schema_version: 1\nextends: v7\nfinger: {proximal_length_mm: 47}\n")
    (tmp_path / "wide.yaml").write_text("schema_version: 1\nextends: v7\npalm: {width_mm: 96}\n")
    # tip changes only what the palm does not read (its fingertip and a crease): the palm is shared
    (tmp_path / "tip.yaml").write_text("schema_version: 1\nextends: v7\n"
                                       "finger: {fingertip: {thickness_mm: 10.0}, dip_crease: {width_mm: 11.0}}\n")
    names = ["v7", str(tmp_path / "p47.yaml"), "v7-wedge", str(tmp_path / "wide.yaml"), str(tmp_path / "tip.yaml")]
    designs = [load_design(n, PARAMS) for n in names]
    monkeypatch.setenv("DASHCAD_MEMO", "0")
    fresh = [digests(d) for d in designs]
    monkeypatch.setenv("DASHCAD_MEMO", "1")
    memo.clear()
    for i in (0, 1, 2, 3, 4, 1, 0):
        assert digests(designs[i]) == fresh[i], designs[i].name
    assert memo.SOLIDS.stats.hits > 0 and memo.SHARED.stats.hits > 0


def test_a_fingertip_change_reuses_the_palm_and_a_finger_section_change_does_not(tmp_path):
    """The palm's memo key names what the palm reads: a change of the fingertip or a
    crease gets the very same palm solid back, a wider finger (wider sockets) a new one."""
    (tmp_path / "tip.yaml").write_text("schema_version: 1\nextends: v7\n"
                                       "finger: {fingertip: {thickness_mm: 10.0}, dip_crease: {width_mm: 11.0}}\n")
    (tmp_path / "wider.yaml").write_text("schema_version: 1\nextends: v7\nfinger: {width_mm: 17.0}\n")
    memo.clear()

    def palm_of(name):
        d = load_design(name, PARAMS)
        return d.family.session(d).parts()["palm"].solid
    v7 = palm_of("v7")
    assert palm_of(str(tmp_path / "tip.yaml")) is v7
    wider = palm_of(str(tmp_path / "wider.yaml"))
    assert wider is not v7 and solid_hash(wider) != solid_hash(v7)


def test_a_phalanx_is_built_once_whatever_the_other_phalanges_and_the_fingertip(tmp_path):
    """A link's memo key names what the link reads: another distal length or fingertip gets
    the very same base, knuckle, proximal and middle solids back (and covers), a new distal."""
    from dashcad.families.hand.layout import hand_layout
    from dashcad.families.hand.parts.finger import link_cover, link_solid
    (tmp_path / "d33.yaml").write_text("schema_version: 1\nextends: v7\n"
                                       "finger: {distal_length_mm: 33, fingertip: {thickness_mm: 10.0}}\n")
    memo.clear()
    a, b = (hand_layout(load_design(n, PARAMS).params).finger for n in ("v7", str(tmp_path / "d33.yaml")))
    for link in ("base", "knuckle", "proximal", "middle"):
        assert link_solid(b, link) is link_solid(a, link) and link_cover(b, link) is link_cover(a, link), link
    assert solid_hash(link_solid(b, "distal")) != solid_hash(link_solid(a, "distal"))


IMPORTS = {"main thread": "import dashcad\n",
           "another thread": "import threading\n"
                             "t = threading.Thread(target=lambda: __import__('dashcad')); t.start(); t.join()\n"}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="thread count read from /proc")
@pytest.mark.parametrize("where", sorted(IMPORTS))
def test_the_geometry_kernel_starts_no_threads_so_bytes_do_not_depend_on_the_schedule(where):
    # manifold3d's parallel sorts order equal keys by the thread schedule (a flat face then
    # comes out triangulated the other way); importing dashcad fixes the kernel to one thread
    script = (
        "import os\n" + IMPORTS[where] +
        "from manifold3d import Manifold\n"
        "a = Manifold.sphere(10, 256)\n"
        "assert (a - a.translate((5, 0, 0))).num_tri() > 10000\n"
        "print(len(os.listdir('/proc/self/task')), len(os.sched_getaffinity(0)))\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    threads, cpus = map(int, out.stdout.split())
    assert threads == 1
    assert cpus == len(os.sched_getaffinity(0))  # the other CPUs are given back


def test_importing_dashcad_where_cpu_affinity_is_forbidden_still_works():
    script = (
        "import os\n"
        "def forbidden(*a):\n"
        "    raise PermissionError(1, 'Operation not permitted')\n"
        "os.sched_setaffinity = forbidden\n"
        "import dashcad\n"
        "print('ok')\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
