"""URDF of the same model: SI units, revolute/prismatic joints with limits and damping,
several collision elements per link, tip frames as links on fixed joints (the MJCF has
sites there), and a <mujoco> block so MuJoCo's URDF importer keeps the fixed root's mass
and the visual meshes (urdfdom, RViz and robot_state_publisher ignore it).

Every frame link carries a tiny inertial (FRAME_MASS_KG): PyBullet gives a link without
one 1 kg, which made the hand weigh 4.9 kg instead of 0.87 kg.

Mesh paths are relative to the URDF's folder (``meshes/visual/palm.stl``) in the build:
PyBullet, yourdfpy and MuJoCo read them as they are, Pinocchio with
``package_dirs=[the URDF's folder]``. :func:`with_mesh_uri` rewrites them for other
consumers: ``package://NAME/`` (ROS, Pinocchio with package_dirs, PyBullet, yourdfpy) or
absolute ``file://`` URIs (RViz, Pinocchio, PyBullet, yourdfpy; not MuJoCo, which cannot
open either scheme: give it the relative file or the MJCF).

What URDF cannot say, and where it is instead: flexure stiffness and spring rest angles
(the MJCF's joint stiffness/springref, sim/actuation.yaml), tendon coupling and the motors
on them (the MJCF's fixed tendons and actuators, sim/actuation.yaml), and loop closures:
URDF is a tree, so a model's loops are written as a pair of frames, one at each end of the
loop, named ``<loop>_a`` and ``<loop>_b`` (sim/loops.yaml lists them; the MJCF closes them
with equality constraints). The URDF is kinematics, masses, limits and damping only."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from dashcad import frames
from dashcad.export.simmeshes import Hull, collision_geoms
from dashcad.export.spec import SimOutput
from dashcad.export.xmlfmt import num, to_string, vec
from dashcad.model.model import Inertial, Link, Model, Site
from dashcad.units import deg_to_rad, g_mm2_to_kg_m2, g_to_kg, mm_to_m


def _origin(parent: ET.Element, T_mm: np.ndarray) -> None:
    ET.SubElement(parent, "origin", xyz=vec(mm_to_m(T_mm[:3, 3])), rpy=vec(frames.rpy(T_mm[:3, :3])))


FRAME_MASS_KG = 1e-6  # 1 mg: 16 frame links of a delta add 16 mg to its 257 g (0.006 %)
FRAME_INERTIA_KG_M2 = 1e-12  # 1 mg at 1 mm

# URDF requires an effort and a velocity limit on every joint. A joint no actuator drives
# gets PASSIVE_EFFORT; an actuator whose speed is not known gets UNKNOWN_SPEED.
PASSIVE_EFFORT = 1.0  # N*m or N
UNKNOWN_SPEED = 10.0  # rad/s or m/s


def joint_limits(model: Model) -> dict[str, tuple[float, float]]:
    """Effort (N*m or N) and velocity (rad/s or m/s) limits at each joint: the motor's
    torque and speed through the largest tendon coefficient acting on it."""
    out = {}
    for j in model.joints:
        coefs = [abs(t.coefs[j.name]) for t in model.tendons if j.name in t.coefs]
        acts = [a for a in model.actuators if a.target == j.name or
                any(t.name == a.target and j.name in t.coefs for t in model.tendons)]
        for c in model.cables:  # a cable: joint torque = motor torque * arm / pulley radius
            if j.name in c.arms_mm and c.arms_mm[j.name] > 0:
                a = next(a for a in model.actuators if a.name == c.motor)
                radius = abs(c.arms_mm[a.target])
                coefs.append(c.arms_mm[j.name] / radius)
                acts.append(a)
        torque = max((a.forcerange[1] for a in acts), default=PASSIVE_EFFORT)
        speed = max((a.max_speed for a in acts if a.max_speed is not None), default=UNKNOWN_SPEED)
        if coefs:
            out[j.name] = (torque * max(coefs), speed / max(coefs))
        else:
            out[j.name] = (torque, speed)
    return out


def urdf(model: Model, collisions: dict[str, list[Hull]]) -> str:
    """The URDF text; ``collisions``: collision mesh name -> its hulls (URDF has no flexure
    groups: every hull is a plain collision mesh)."""
    root = ET.Element("robot", name=model.name)
    root.append(ET.Comment(NOT_IN_URDF))
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", meshdir=".", strippath="false", discardvisual="false", fusestatic="false",
                  balanceinertia="false")
    for key, rgba in model.materials.items():
        m = ET.SubElement(root, "material", name=key)
        ET.SubElement(m, "color", rgba=vec(rgba))
    limits = joint_limits(model)
    for lk in model.links:
        if lk.sim_only:
            continue
        add_link(root, lk, collisions)
        if lk.joint is not None:
            add_joint(root, lk, limits[lk.joint.name])
        elif lk.parent is not None:
            add_fixed(root, f"{lk.name}_fixed", lk.parent, lk.name, lk.T_parent_link)
    for s in model.sites + loop_frames(model):
        add_frame_inertial(ET.SubElement(root, "link", name=s.name))
        add_fixed(root, f"{s.name}_frame", s.link, s.name, None, s.pos_mm)
    return to_string(root)


def add_link(root: ET.Element, lk: Link, collisions: dict[str, list[Hull]]) -> None:
    el = ET.SubElement(root, "link", name=lk.name)
    add_inertial(el, lk.inertial)
    for i, v in enumerate(lk.visuals):
        vis = ET.SubElement(el, "visual", name=f"{lk.name}_visual_{i}")
        _origin(vis, v.T_link_mesh)
        ET.SubElement(ET.SubElement(vis, "geometry"), "mesh", filename=f"meshes/visual/{v.mesh}.stl")
        ET.SubElement(vis, "material", name=v.material)
    for k, (h, T) in enumerate(collision_geoms(lk, collisions)):
        c = ET.SubElement(el, "collision", name=f"{lk.name}_collision_{k}")
        _origin(c, T)
        ET.SubElement(ET.SubElement(c, "geometry"), "mesh", filename=f"meshes/collision/{h.mesh}.stl")


def add_inertial(el: ET.Element, ine: Inertial) -> None:
    inertial = ET.SubElement(el, "inertial")
    ET.SubElement(inertial, "origin", xyz=vec(mm_to_m(ine.com_mm)), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=num(g_to_kg(ine.mass_g)))
    I = g_mm2_to_kg_m2(ine.inertia_g_mm2)
    ET.SubElement(inertial, "inertia", ixx=num(I[0, 0]), ixy=num(I[0, 1]), ixz=num(I[0, 2]),
                  iyy=num(I[1, 1]), iyz=num(I[1, 2]), izz=num(I[2, 2]))


def add_frame_inertial(el: ET.Element) -> None:
    """A tiny inertial for a frame link (a tip, a loop end): consumers that default a
    missing inertial to 1 kg (PyBullet) or drop massless links (KDL) get it right."""
    inertial = ET.SubElement(el, "inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=num(FRAME_MASS_KG))
    i = num(FRAME_INERTIA_KG_M2)
    ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)


def add_joint(root: ET.Element, lk: Link, limit: tuple[float, float]) -> None:
    j = lk.joint
    je = ET.SubElement(root, "joint", name=j.name, type="revolute" if j.kind == "hinge" else "prismatic")
    ET.SubElement(je, "parent", link=lk.parent)
    ET.SubElement(je, "child", link=lk.name)
    _origin(je, lk.T_parent_link)
    ET.SubElement(je, "axis", xyz=vec(j.axis))
    lo, hi = j.range
    conv = deg_to_rad if j.kind == "hinge" else mm_to_m
    effort, velocity = limit
    ET.SubElement(je, "limit", lower=num(conv(lo)), upper=num(conv(hi)), effort=num(effort), velocity=num(velocity))
    friction = j.frictionloss  # N m (SI in the model already, as the MJCF writes it)
    if j.damping or friction:
        ET.SubElement(je, "dynamics", damping=num(j.damping), friction=num(friction))


def add_fixed(root: ET.Element, name: str, parent: str, child: str, T_mm: np.ndarray | None,
              pos_mm=None) -> None:
    je = ET.SubElement(root, "joint", name=name, type="fixed")
    ET.SubElement(je, "parent", link=parent)
    ET.SubElement(je, "child", link=child)
    if T_mm is not None:
        _origin(je, T_mm)
    else:
        ET.SubElement(je, "origin", xyz=vec(mm_to_m(pos_mm)), rpy="0 0 0")


def loop_frames(model: Model) -> list[Site]:
    """Massless frames at both ends of every loop closure (``<loop>_a`` on link1,
    ``<loop>_b`` on link2): where a URDF consumer closes the loop."""
    out = []
    for c in model.connects:
        out += [Site(f"{c.name}_a", c.link1, c.pos1_mm), Site(f"{c.name}_b", c.link2, c.pos2_mm)]
    return out


def with_mesh_uri(text: str, base: str) -> str:
    """The URDF ``text`` with every relative mesh path prefixed by ``base``
    (``package://dash_v7_description/`` or ``file:///abs/sim/``); nothing else changes
    (the comments stay)."""
    root = ET.fromstring(text, parser=ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    for m in root.iter("mesh"):
        fn = m.get("filename", "")
        if "://" not in fn and not fn.startswith("/"):
            m.set("filename", base + fn)
    return to_string(root)


def mesh_files(text: str) -> list[str]:
    """The mesh filenames a URDF names, in order, each once."""
    return list(dict.fromkeys(m.get("filename", "") for m in ET.fromstring(text).iter("mesh")))


def write_urdf(out: SimOutput, collisions: dict[str, list[Hull]], sim: Path) -> dict[str, str]:
    (sim / f"{out.stem}.urdf").write_text(urdf(out.model, collisions))
    return {"urdf": f"sim/{out.stem}.urdf"}


NOT_IN_URDF = (" URDF cannot hold flexure stiffness, spring rest angles, tendons, the motors on them or loop "
               "closures: they are in the MJCF of the same name (.xml) and in actuation.yaml / loops.yaml beside it. "
               "Frame links (tips, loop ends) carry a 1 mg inertial. ")

WRITERS = {"urdf": write_urdf}
