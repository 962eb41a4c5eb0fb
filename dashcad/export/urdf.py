"""URDF of the same model: SI units, revolute/prismatic joints with limits, several
collision elements per link, relative mesh paths, tip frames as massless links on fixed
joints (the MJCF has sites there), and a <mujoco> block so MuJoCo's URDF importer finds
the meshes. Joint stiffness has no URDF element; it is in the MJCF and actuation.yaml."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from dashcad import frames
from dashcad.assembly.model import Model
from dashcad.export.xmlfmt import num, to_string, vec
from dashcad.units import deg_to_rad, g_mm2_to_kg_m2, g_to_kg, mm_to_m


def _origin(parent: ET.Element, T_mm: np.ndarray) -> None:
    ET.SubElement(parent, "origin", xyz=vec(mm_to_m(T_mm[:3, 3])), rpy=vec(frames.rpy(T_mm[:3, :3])))


def joint_limits(model: Model) -> dict[str, tuple[float, float]]:
    """Effort (N*m or N) and velocity (rad/s or m/s) limits at each joint: the motor's
    torque and speed through the largest tendon coefficient acting on it."""
    out = {}
    for j in model.joints:
        coefs = [abs(t.coefs[j.name]) for t in model.tendons if j.name in t.coefs]
        acts = [a for a in model.actuators if a.target == j.name or
                any(t.name == a.target and j.name in t.coefs for t in model.tendons)]
        torque = max((a.forcerange[1] for a in acts), default=1.0)
        speed = model.metadata.get("motor_speed", 10.0)
        if coefs:
            out[j.name] = (torque * max(coefs), speed / max(coefs))
        else:
            out[j.name] = (torque, speed)
    return out


def urdf(model: Model, collisions: dict[str, list[str]], sidecar_comment: str = "") -> str:
    root = ET.Element("robot", name=model.name)
    if sidecar_comment:
        root.append(ET.Comment(sidecar_comment))
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", meshdir=".", strippath="false", discardvisual="false", fusestatic="false",
                  balanceinertia="false")
    for key, rgba in model.materials.items():
        m = ET.SubElement(root, "material", name=key)
        ET.SubElement(m, "color", rgba=vec(rgba))
    limits = joint_limits(model)
    for lk in model.links:
        el = ET.SubElement(root, "link", name=lk.name)
        ine = lk.inertial
        inertial = ET.SubElement(el, "inertial")
        ET.SubElement(inertial, "origin", xyz=vec(mm_to_m(ine.com_mm)), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=num(g_to_kg(ine.mass_g)))
        I = g_mm2_to_kg_m2(ine.inertia_g_mm2)
        ET.SubElement(inertial, "inertia", ixx=num(I[0, 0]), ixy=num(I[0, 1]), ixz=num(I[0, 2]),
                      iyy=num(I[1, 1]), iyz=num(I[1, 2]), izz=num(I[2, 2]))
        for i, v in enumerate(lk.visuals):
            vis = ET.SubElement(el, "visual", name=f"{lk.name}_visual_{i}")
            _origin(vis, v.T_link_mesh)
            ET.SubElement(ET.SubElement(vis, "geometry"), "mesh", filename=f"meshes/visual/{v.mesh}.stl")
            ET.SubElement(vis, "material", name=v.material)
        k = 0
        sources = ([(lk.collision_mesh, lk.collision_T)] if lk.collision_mesh else []) + list(
            zip(lk.extra_hulls, lk.extra_hull_T, strict=True))
        for env, T in sources:
            for h in collisions.get(env, []):
                c = ET.SubElement(el, "collision", name=f"{lk.name}_collision_{k}")
                _origin(c, T)
                ET.SubElement(ET.SubElement(c, "geometry"), "mesh", filename=f"meshes/collision/{h}.stl")
                k += 1
        if lk.joint is not None:
            j = lk.joint
            kind = "revolute" if j.kind == "hinge" else "prismatic"
            je = ET.SubElement(root, "joint", name=j.name, type=kind)
            ET.SubElement(je, "parent", link=lk.parent)
            ET.SubElement(je, "child", link=lk.name)
            _origin(je, lk.T_parent_link)
            ET.SubElement(je, "axis", xyz=vec(j.axis))
            lo, hi = j.range
            conv = deg_to_rad if j.kind == "hinge" else mm_to_m
            effort, velocity = limits[j.name]
            ET.SubElement(je, "limit", lower=num(conv(lo)), upper=num(conv(hi)), effort=num(effort),
                          velocity=num(velocity))
            ET.SubElement(je, "dynamics", damping=num(j.damping), friction="0")
        elif lk.parent is not None:
            je = ET.SubElement(root, "joint", name=f"{lk.name}_fixed", type="fixed")
            ET.SubElement(je, "parent", link=lk.parent)
            ET.SubElement(je, "child", link=lk.name)
            _origin(je, lk.T_parent_link)
    for s in model.sites:
        ET.SubElement(root, "link", name=s.name)
        je = ET.SubElement(root, "joint", name=f"{s.name}_frame", type="fixed")
        ET.SubElement(je, "parent", link=s.link)
        ET.SubElement(je, "child", link=s.name)
        ET.SubElement(je, "origin", xyz=vec(mm_to_m(s.pos_mm)), rpy="0 0 0")
    return to_string(root)
