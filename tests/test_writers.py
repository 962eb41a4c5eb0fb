"""The URDF and MJCF writers on a small hand-made model: every element they write, in the
units of the format, checked against the model's numbers."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
import yaml

from dashcad import frames
from dashcad.export import WRITERS
from dashcad.export.mjcf import mjcf
from dashcad.export.simmeshes import Hull, write_mesh_m
from dashcad.export.spec import SimOutput
from dashcad.export.urdf import joint_limits, loop_frames, urdf
from dashcad.geometry.primitives import box
from dashcad.geometry.solid import arrays
from dashcad.model import physics
from dashcad.model.model import Actuator, Connect, Joint, Link, MeshRef, Model, Site, Tendon, Transmission

CUBE = arrays(box(-5, 5, -5, 5, -5, 5))  # mm


def two_link_model() -> Model:
    """A 10 mm cube on a hinge (0.2 N mm/rad spring) driven through a tendon, a tip site."""
    ine = physics.mass_properties(*CUBE, 1.0, 1.0)  # 1 g/cm^3 -> 1 g
    base = Link("base", None, np.eye(4), None, physics.box_inertial((10, 10, 10), 100.0, (0, 0, 0)),
                (MeshRef("cube", np.eye(4), "grey"),), "cube")
    hinge = Joint("bend", "hinge", (1.0, 0.0, 0.0), (-10.0, 90.0), "bend", stiffness=200.0, damping=0.01,
                  armature=1e-6, derivation="test")
    arm = Link("arm", "base", frames.translation(0, 0, 20), hinge, ine,
               (MeshRef("cube", frames.translation(0, 0, 5), "grey"),), "cube", frames.translation(0, 0, 5))
    t = Tendon("pull", {"bend": 0.5}, 0.1, "g", 0)
    act = Actuator("motor", "pull", "tendon", (-1.0, 1.0), 2.0, 0.1, (-0.5, 0.5), 0.1, max_speed=6.0)
    return Model("toy", [base, arm], {"cube": CUBE}, {"grey": (0.5, 0.5, 0.5, 1.0)},
                 [Site("tip", "arm", (0.0, 0.0, 10.0))], [t], [act], [("base", "arm")],
                 home_qpos={"bend": 30.0},
                 transmission=Transmission("test", "toy motor", 5.0, {0: 1.0}))


COLLISIONS = {"cube": [Hull("cube_c0")]}


def test_urdf_elements_are_si():
    root = ET.fromstring(urdf(two_link_model(), COLLISIONS))
    links = {e.get("name"): e for e in root.findall("link")}
    assert set(links) == {"base", "arm", "tip"}
    mass = float(links["arm"].find("inertial/mass").get("value"))
    assert mass == pytest.approx(1.0e-3, rel=1e-9)  # 1000 mm^3 of 1 g/cm^3 = 1 g
    ixx = float(links["arm"].find("inertial/inertia").get("ixx"))
    assert ixx == pytest.approx(1e-3 * (0.01 ** 2 + 0.01 ** 2) / 12, rel=1e-6)  # m (a^2 + b^2) / 12, SI
    j = root.find("joint[@name='bend']")
    assert j.get("type") == "revolute"
    assert j.find("origin").get("xyz") == "0 0 0.02"
    lim = j.find("limit")
    assert float(lim.get("lower")) == pytest.approx(math.radians(-10)) and float(lim.get("upper")) == pytest.approx(
        math.radians(90))
    # motor torque and speed through the tendon: effort = 0.5 N m x 0.5, velocity = 6 rad/s / 0.5
    assert float(lim.get("effort")) == pytest.approx(0.25) and float(lim.get("velocity")) == pytest.approx(12.0)
    assert joint_limits(two_link_model())["bend"] == pytest.approx((0.25, 12.0))
    assert links["arm"].find("collision/geometry/mesh").get("filename") == "meshes/collision/cube_c0.stl"
    assert links["arm"].find("collision/origin").get("xyz") == "0 0 0.005"
    tip = root.find("joint[@name='tip_frame']")
    assert tip.get("type") == "fixed" and tip.find("origin").get("xyz") == "0 0 0.01"


def test_urdf_writes_loop_closures_as_frame_pairs():
    model = two_link_model()
    model.connects.append(Connect("loop", "arm", (1.0, 2.0, 3.0), "base", (4.0, 5.0, 6.0)))
    names = [s.name for s in loop_frames(model)]
    assert names == ["loop_a", "loop_b"]
    root = ET.fromstring(urdf(model, COLLISIONS))
    a = root.find("joint[@name='loop_a_frame']")
    assert a.find("parent").get("link") == "arm" and a.find("origin").get("xyz") == "0.001 0.002 0.003"
    assert model.sites == [Site("tip", "arm", (0.0, 0.0, 10.0))]  # the writer added nothing to the model


def test_mjcf_compiles_with_the_models_numbers(tmp_path):
    model = two_link_model()
    write_mesh_m(tmp_path / "meshes/visual/cube.stl", *CUBE)
    write_mesh_m(tmp_path / "meshes/collision/cube_c0.stl", *CUBE)
    (tmp_path / "toy.xml").write_text(mjcf(model, COLLISIONS))
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "toy.xml"))
    j = m.joint("bend")
    assert j.stiffness[0] == pytest.approx(0.2)  # 200 N mm/rad -> 0.2 N m/rad
    assert j.range == pytest.approx(np.radians([-10, 90]))
    assert m.body("arm").mass[0] == pytest.approx(1e-3, rel=1e-9)
    assert m.body("arm").pos == pytest.approx([0, 0, 0.02])
    t = m.tendon("pull")
    assert m.wrap_prm[m.tendon_adr[t.id]] == pytest.approx(0.5)
    a = m.actuator("motor")
    assert a.gainprm[0] == pytest.approx(2.0) and a.biasprm[:3] == pytest.approx([-2.0 * 0.1, -2.0, -0.1])
    assert a.forcerange == pytest.approx([-0.5, 0.5])
    key = m.key("home")
    assert key.qpos[0] == pytest.approx(math.radians(30))
    assert key.ctrl[0] == pytest.approx(0.5 * math.radians(30) + 0.1)  # home_ctrl: coef q + offset
    groups = {m.geom(g).name: m.geom_group[g] for g in range(m.ngeom)}
    assert groups == {"base_visual_0": 2, "base_collision_0": 3, "arm_visual_0": 2, "arm_collision_0": 3}
    assert m.nexclude == 1 and m.nsite == 1 and m.nsensor == 2


def test_writers_in_the_registry_return_their_manifest_entries(tmp_path):
    out = SimOutput(two_link_model(), "toy", ("mjcf", "urdf", "actuation"), "scene.xml", 0.2)
    write_mesh_m(tmp_path / "meshes/visual/cube.stl", *CUBE)
    write_mesh_m(tmp_path / "meshes/collision/cube_c0.stl", *CUBE)
    files = {}
    for key in out.writers:
        files.update(WRITERS[key](out, COLLISIONS, tmp_path))
    assert files == {"model": "sim/toy.xml", "scene": "sim/scene.xml", "urdf": "sim/toy.urdf",
                     "actuation": "sim/actuation.yaml"}
    act = yaml.safe_load((tmp_path / "actuation.yaml").read_text())
    assert act["motors"][0]["finger"] == "g" and act["motors"][0]["coefficients"] == [0.5]
    assert {"mjcf", "urdf", "actuation", "loops"} <= set(WRITERS)


def test_flexure_pieces_replace_the_exclude_and_stay_out_of_their_own_links_contacts():
    import dataclasses
    model = dataclasses.replace(two_link_model(), excludes=[], flexure_excludes=[("base", "arm")],
                                flexure_groups={"arm": "hinge"})

    def geoms(collisions):
        root = ET.fromstring(mjcf(model, collisions))
        excl = {(e.get("body1"), e.get("body2")) for e in root.iter("exclude")}
        return excl, {g.get("name"): g for g in root.iter("geom") if g.get("mesh", "").startswith("cube_")}
    excl, _ = geoms(COLLISIONS)  # no flexure pieces: the pair is excluded
    assert excl == {("base", "arm")}
    excl, g = geoms({"cube": [Hull("cube_c0"), Hull("cube_c1", "hinge")]})
    assert excl == set()
    assert g["arm_collision_1"].get("class") == "flexure" and g["arm_collision_0"].get("class") == "collision"

    def collide(a, b):
        ta, aa, tb, ab = (int(g[n].get(k)) for n in (a, b) for k in ("contype", "conaffinity"))
        return bool(ta & ab or tb & aa)
    # the hinge's flexure touches neither the links it joins nor itself, and touches the rest
    assert not collide("arm_collision_1", "arm_collision_0") and not collide("base_collision_1", "arm_collision_1")
    assert collide("base_collision_0", "arm_collision_1") and collide("base_collision_0", "arm_collision_0")
    for n in g:  # and the world's default geoms (type 1, affinity 1)
        assert int(g[n].get("conaffinity")) & 1
