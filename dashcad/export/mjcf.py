"""MJCF in mujoco_menagerie style: explicit radians and metres, one default class per
joint family, visual geoms in group 2 and collision geoms in group 3 (unique names),
explicit inertials, contact excludes between adjacent links, tendons, actuators,
jointpos/tendonpos sensors, a ``home`` keyframe; and a scene.xml that includes it."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from dashcad import frames
from dashcad.errors import ExportError
from dashcad.export.contactbits import contact_bits, hull_kind
from dashcad.export.mjcheck import compile_for_check
from dashcad.export.simmeshes import Hull, collision_geoms, has_flexures, visual_meshes
from dashcad.export.spec import SimOutput
from dashcad.export.xmlfmt import num, to_string, vec
from dashcad.model.model import CommandMap, Joint, JointTarget, Link, Model, MotorCommand
from dashcad.mujoco_env import load_mujoco
from dashcad.units import deg_to_rad, g_mm2_to_kg_m2, g_to_kg, mm_to_m, n_per_mm_to_n_per_m, nmm_to_nm


def _pose(el: ET.Element, T_mm: np.ndarray) -> None:
    p = mm_to_m(T_mm[:3, 3])
    if np.abs(p).max() > 1e-12:
        el.set("pos", vec(p))
    q = frames.quat_wxyz(T_mm[:3, :3])
    if abs(q[0] - 1.0) > 1e-12:
        el.set("quat", vec(q))


def _joint_value(j, v: float) -> float:
    return mm_to_m(v) if j.kind == "slide" else deg_to_rad(v)


def _joint_attrs(j) -> dict[str, str]:
    """A joint's attributes in MJCF units; its class holds the family's, the joint only
    what differs."""
    attrs = {"type": j.kind, "axis": vec(j.axis),
             "range": vec([_joint_value(j, j.range[0]), _joint_value(j, j.range[1])]),
             "damping": num(j.damping), "armature": num(j.armature)}
    if j.stiffness:
        k = nmm_to_nm(j.stiffness) if j.kind == "hinge" else n_per_mm_to_n_per_m(j.stiffness)
        attrs.update(stiffness=num(k), springref=num(_joint_value(j, j.springref)))
    if j.frictionloss:
        attrs["frictionloss"] = num(j.frictionloss)
    return attrs


def mjcf(model: Model, collisions: dict[str, list[Hull]]) -> str:
    """The MJCF text; ``collisions``: collision mesh name -> its hulls (mesh assets, flexure groups)."""
    return to_string(mjcf_tree(model, collisions))


def mjcf_tree(model: Model, collisions: dict[str, list[Hull]]) -> ET.Element:
    """The MJCF as an element tree (callers may add elements before writing it)."""
    root = ET.Element("mujoco", model=model.name)
    ET.SubElement(root, "compiler", angle="radian", meshdir="meshes", autolimits="true")
    ET.SubElement(root, "option", timestep=num(model.timestep_s), integrator="implicitfast",
                  solver=model.solver, cone="elliptic", impratio="10")
    families = joint_families(model)
    flexures = {lk.name for lk in model.links if has_flexures(lk, collisions)}
    bits = contact_bits(model, collisions)  # empty without flexures
    add_defaults(root, model, families, bool(bits))
    add_assets(root, model, collisions)
    world = ET.SubElement(root, "worldbody")
    bodies: dict[str, ET.Element] = {}
    for lk in model.links:
        bodies[lk.name] = add_body(world if lk.parent is None else bodies[lk.parent], lk, model, families,
                                   collisions, bits)
    add_constraints(root, model, flexures)
    add_actuators(root, model)
    add_sensors(root, model)
    add_keyframe(root, model)
    add_command_map(root, model)
    return root


def joint_families(model: Model) -> dict[str, Joint]:
    """The first joint of every joint class: its attributes become the class defaults."""
    families: dict[str, Joint] = {}
    for j in model.joints:
        families.setdefault(j.cls, j)
    return families


def add_defaults(root: ET.Element, model: Model, families: dict[str, Joint], flexures: bool = False) -> None:
    """Default classes; with ``flexures``, a ``flexure`` class under ``collision`` (its
    geoms' contact bits are their own: :mod:`dashcad.export.contactbits`)."""
    d0 = ET.SubElement(ET.SubElement(root, "default"), "default", {"class": model.name})
    ET.SubElement(d0, "geom", density="0")
    if model.limit_solref is not None:  # hard stops: the crease faces meet
        ET.SubElement(d0, "joint", solreflimit=vec(model.limit_solref), solimplimit="0.95 0.99 0.0001")
    ET.SubElement(d0, "site", size="0.002", group="4", rgba="1 0.2 0.2 1")
    vis = ET.SubElement(d0, "default", {"class": "visual"})
    ET.SubElement(vis, "geom", type="mesh", contype="0", conaffinity="0", group="2")
    col = ET.SubElement(d0, "default", {"class": "collision"})
    ET.SubElement(col, "geom", type="mesh", group="3", condim="3", friction="0.9 0.005 0.0001",
                  solref="0.004 1", solimp="0.95 0.99 0.001")
    if flexures:
        ET.SubElement(ET.SubElement(col, "default", {"class": "flexure"}), "geom", rgba="0.9 0.6 0.2 0.5")
    for cls, j in families.items():
        ET.SubElement(ET.SubElement(d0, "default", {"class": cls}), "joint", _joint_attrs(j))
    if model.actuators:
        a0 = model.actuators[0]
        d = ET.SubElement(d0, "default", {"class": "actuator"})
        ET.SubElement(d, "general", gaintype="fixed", biastype="affine", gainprm=num(a0.kp),
                      forcerange=vec(a0.forcerange))


def add_assets(root: ET.Element, model: Model, collisions: dict[str, list[Hull]]) -> None:
    asset = ET.SubElement(root, "asset")
    for key, rgba in model.materials.items():
        ET.SubElement(asset, "material", name=key, rgba=vec(rgba))
    seen = set()
    for name in visual_meshes(model):
        seen.add(name)
        ET.SubElement(asset, "mesh", name=name, file=f"visual/{name}.stl")
    for env in sorted(collisions):  # the same order whatever finished first or was cached
        for h in collisions[env]:
            if h.mesh not in seen:
                seen.add(h.mesh)
                ET.SubElement(asset, "mesh", name=h.mesh, file=f"collision/{h.mesh}.stl")


def add_body(parent: ET.Element, lk: Link, model: Model, families: dict[str, Joint],
             collisions: dict[str, list[Hull]], bits: dict | None = None) -> ET.Element:
    b = ET.SubElement(parent, "body", name=lk.name)
    if lk.parent is None:
        b.set("childclass", model.name)
    _pose(b, model.T_world_root @ lk.T_parent_link if lk.parent is None else lk.T_parent_link)
    ine = lk.inertial
    I = g_mm2_to_kg_m2(ine.inertia_g_mm2)
    ET.SubElement(b, "inertial", pos=vec(mm_to_m(ine.com_mm)), mass=num(g_to_kg(ine.mass_g)),
                  fullinertia=vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]))
    if lk.joint is not None:
        attrs = {"name": lk.joint.name, "class": lk.joint.cls}
        base = _joint_attrs(families[lk.joint.cls])
        attrs.update({k: v for k, v in _joint_attrs(lk.joint).items() if base.get(k) != v})
        ET.SubElement(b, "joint", attrs)
    for i, v in enumerate(lk.visuals):
        g = ET.SubElement(b, "geom", {"name": f"{lk.name}_visual_{i}", "class": "visual", "mesh": v.mesh,
                                      "material": v.material})
        _pose(g, v.T_link_mesh)
    for k, (h, T) in enumerate(collision_geoms(lk, collisions)):
        attrs = {"name": f"{lk.name}_collision_{k}", "class": "flexure" if h.flexure else "collision",
                 "mesh": h.mesh}
        if bits:
            attrs["contype"], attrs["conaffinity"] = (str(x) for x in bits[hull_kind(model, lk, h)])
        g = ET.SubElement(b, "geom", attrs)
        _pose(g, T)
    for s in model.sites:
        if s.link == lk.name:
            ET.SubElement(b, "site", name=s.name, pos=vec(mm_to_m(s.pos_mm)))
    return b


def add_constraints(root: ET.Element, model: Model, flexures: set[str] = frozenset()) -> None:
    """Contact excludes (a flexure pair only where a link's flexure pieces are not geoms
    of their own), loop-closure equalities and fixed tendons."""
    excludes = list(model.excludes) + [(a, b) for a, b in model.flexure_excludes
                                       if not (a in flexures and b in flexures)]
    if excludes:
        contact = ET.SubElement(root, "contact")
        for a, b in excludes:
            ET.SubElement(contact, "exclude", body1=a, body2=b)
    if model.connects:
        eq = ET.SubElement(root, "equality")
        for c in model.connects:
            ET.SubElement(eq, "connect", name=c.name, body1=c.link1, body2=c.link2,
                          anchor=vec(mm_to_m(c.pos1_mm)), solref=vec(model.eq_solref),
                          solimp=vec(model.eq_solimp))
    if model.tendons or model.cables:
        ten = ET.SubElement(root, "tendon")
        for t in model.tendons:
            f = ET.SubElement(ten, "fixed", name=t.name)
            for j, c in t.coefs.items():
                ET.SubElement(f, "joint", joint=j, coef=num(c))
        for c in model.cables:
            add_cable(ten, c)


# a cable's slack may grow without bound: the range's upper end is never reached
CABLE_MAX_SLACK_M = 10.0


def add_cable(parent: ET.Element, c) -> None:
    """A cable as a fixed tendon (length = slack, m) limited to [0, CABLE_MAX_SLACK_M]:
    the limit constraint acts only at zero slack, so the cable pulls and never pushes."""
    attrs = {"name": c.name, "range": vec([0.0, CABLE_MAX_SLACK_M]),
             "solreflimit": vec([c.timeconst_s, 1.0]), "solimplimit": "0.95 0.99 0.0001"}
    if c.frictionloss_n:
        attrs["frictionloss"] = num(c.frictionloss_n)
    f = ET.SubElement(parent, "fixed", attrs)
    for j, a in c.arms_mm.items():
        ET.SubElement(f, "joint", joint=j, coef=num(mm_to_m(a)))


def add_actuators(root: ET.Element, model: Model) -> None:
    if not model.actuators:
        return
    act = ET.SubElement(root, "actuator")
    a0 = model.actuators[0]
    for a in model.actuators:
        attrs = {"name": a.name, "class": "actuator", a.on: a.target, "ctrlrange": vec(a.ctrlrange),
                 "biasprm": vec([-a.kp * a.bias_offset, -a.kp, -a.kv])}
        if a.kp != a0.kp:
            attrs["gainprm"] = num(a.kp)
        if a.forcerange != a0.forcerange:
            attrs["forcerange"] = vec(a.forcerange)
        ET.SubElement(act, "general", attrs)


def add_sensors(root: ET.Element, model: Model) -> None:
    sens = ET.SubElement(root, "sensor")
    for j in model.joints:
        ET.SubElement(sens, "jointpos", name=f"{j.name}_pos", joint=j.name)
    for t in model.tendons:
        ET.SubElement(sens, "tendonpos", name=f"{t.name}_pos", tendon=t.name)
    for c in model.cables:
        ET.SubElement(sens, "tendonpos", name=f"{c.name}_slack", tendon=c.name)


COMMAND_MAP_DOC = ("command_map:<actuator> numeric = [offset_rad, span_rad, zero_tick, direction, c_1 .. c_n] and "
                   "tuple = the joints j_1 .. j_n (prm c_i): motor_rad = offset_rad + sum(c_i * q_i); goal tick = "
                   "zero_tick + direction * motor_rad * ticks_per_rev / (2 pi); command_map:ticks = [ticks_per_rev, "
                   "lo, hi]; teleop:<joint> = [scale, offset_rad, lo_rad, hi_rad]: q = scale * glove + offset_rad")


SIM_COMMAND_MAP = "sim_command_map"  # the model's own calibration (the transmission's inverse)


def add_command_map(root: ET.Element, model: Model) -> None:
    """The joint -> motor command maps as ``<custom>`` data a controller reads
    (``m.numeric('command_map:if_m0').data``), independent of the tendons' physics; the
    simulated hand's own (``sim_command_map:...``, same layout) where the model has one."""
    if model.command_map is None and model.sim_command_map is None:
        return
    custom = ET.SubElement(root, "custom")
    for prefix, cm in (("command_map", model.command_map), (SIM_COMMAND_MAP, model.sim_command_map)):
        if cm is not None:
            add_map(custom, cm, prefix)
    cm = model.command_map or model.sim_command_map
    for t in cm.joints:
        ET.SubElement(custom, "numeric", name=f"teleop:{t.joint}",
                      data=vec([t.scale, t.offset_rad, *t.range_rad]))


def add_map(custom: ET.Element, cm: CommandMap, prefix: str) -> None:
    ET.SubElement(custom, "text", name=prefix, data=f"{cm.source}. {COMMAND_MAP_DOC}")
    ET.SubElement(custom, "numeric", name=f"{prefix}:ticks", data=vec([cm.ticks_per_rev, *cm.tick_limits]))
    for m in cm.motors:
        ET.SubElement(custom, "numeric", name=f"{prefix}:{m.actuator}",
                      data=vec([m.offset_rad, m.span_rad, m.zero_tick, m.direction, *m.coefs.values()]))
        tup = ET.SubElement(custom, "tuple", name=f"{prefix}:{m.actuator}")
        for j, c in m.coefs.items():
            ET.SubElement(tup, "element", objtype="joint", objname=j, prm=num(c))


def read_command_map(m, prefix: str = "command_map") -> CommandMap | None:
    """The command map of a compiled MuJoCo model (``mujoco.MjModel``), as a controller
    reads it back from the ``<custom>`` data (None if the model has none); ``prefix``
    SIM_COMMAND_MAP reads the simulated hand's own calibration."""
    names = [m.numeric(i).name for i in range(m.nnumeric)]
    if f"{prefix}:ticks" not in names:
        return None
    tpr, lo, hi = (int(v) for v in m.numeric(f"{prefix}:ticks").data)
    motors = []
    for a in range(m.nu):
        act = m.actuator(a).name
        if f"{prefix}:{act}" not in names:
            continue
        data, tup = m.numeric(f"{prefix}:{act}").data, m.tuple(f"{prefix}:{act}")
        joints = [m.joint(int(j)).name for j in tup.objid]
        motors.append(MotorCommand(act, dict(zip(joints, map(float, data[4:]), strict=True)), float(data[0]),
                                   float(data[1]), float(data[2]), int(data[3])))
    targets = [JointTarget(n.removeprefix("teleop:"), *(float(v) for v in m.numeric(n).data[:2]),
                           tuple(float(v) for v in m.numeric(n).data[2:4])) for n in names
               if n.startswith("teleop:")]
    mujoco = load_mujoco()
    t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXT, prefix)
    text = m.text_data[m.text_adr[t]:m.text_adr[t] + m.text_size[t] - 1].decode() if t >= 0 else ""
    return CommandMap(text.split(". command_map:")[0], tuple(motors), tuple(targets), tpr, (lo, hi))


def add_keyframe(root: ET.Element, model: Model) -> None:
    keys = ET.SubElement(root, "keyframe")
    qpos = [_joint_value(j, model.home_qpos.get(j.name, 0.0)) for j in model.joints]
    attrs = {"name": "home", "qpos": vec(qpos)}
    if model.actuators:
        attrs["ctrl"] = vec(model.home_ctrl())
    ET.SubElement(keys, "key", attrs)
    for k in model.keyframes:
        ET.SubElement(keys, "key", name=k.name, qpos=vec([_joint_value(j, k.qpos.get(j.name, 0.0))
                                                         for j in model.joints]), ctrl=vec(k.ctrl))


def scene(model_file: str, name: str, T_world_root: np.ndarray, extent_m: float) -> str:
    root = ET.Element("mujoco", model=f"{name} scene")
    ET.SubElement(root, "include", file=model_file)
    centre = mm_to_m(T_world_root[:3, 3]) + np.array([0, 0, extent_m / 4])
    ET.SubElement(root, "statistic", center=vec(centre), extent=num(extent_m))
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "headlight", diffuse="0.6 0.6 0.6", ambient="0.3 0.3 0.3", specular="0 0 0")
    ET.SubElement(visual, "rgba", haze="0.15 0.25 0.35 1")
    ET.SubElement(visual, "global", azimuth="150", elevation="-20")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", type="skybox", builtin="gradient", rgb1="0.3 0.5 0.7", rgb2="0 0 0",
                  width="512", height="3072")
    ET.SubElement(asset, "texture", type="2d", name="groundplane", builtin="checker", mark="edge",
                  rgb1="0.2 0.3 0.4", rgb2="0.1 0.2 0.3", markrgb="0.8 0.8 0.8", width="300", height="300")
    ET.SubElement(asset, "material", name="groundplane", texture="groundplane", texuniform="true",
                  texrepeat="5 5", reflectance="0.2")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 1.5", dir="0 0 -1", directional="true")
    ET.SubElement(world, "geom", name="floor", size="0 0 0.05", type="plane", material="groundplane")
    return to_string(root)


def check_scene(path: Path, steps: int = 200) -> None:
    """Compile the scene and step it at the home keyframe: no MuJoCo warnings, no NaN."""
    mujoco = load_mujoco()
    try:
        m = compile_for_check(path)
    except ValueError as e:
        raise ExportError(f"MuJoCo rejects {path.name}: {e}") from e
    d = mujoco.MjData(m)
    if m.nkey:
        mujoco.mj_resetDataKeyframe(m, d, 0)
    for _ in range(steps):
        mujoco.mj_step(m, d)
    bad = [mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number]
    if bad or not np.all(np.isfinite(d.qpos)):
        raise ExportError(f"{path.name} compiles but simulating it gives {', '.join(bad) or 'NaN'}")


def write_mjcf(out: SimOutput, collisions: dict[str, list[Hull]], sim: Path) -> dict[str, str]:
    """sim/<stem>.xml and its scene, compiled and stepped before the build is accepted."""
    (sim / f"{out.stem}.xml").write_text(mjcf(out.model, collisions))
    path = sim / out.scene
    path.write_text(scene(f"{out.stem}.xml", out.model.name, out.model.T_world_root, out.extent_m))
    check_scene(path)
    files = {out.role: f"sim/{out.stem}.xml"}
    if out.role == "model":
        files["scene"] = f"sim/{out.scene}"
    return files


WRITERS = {"mjcf": write_mjcf}
