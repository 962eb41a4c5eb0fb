"""The DASH hand as one kinematic model, from the same parameters and part geometry as
the print files.

Per finger (th, if, mf, rf): links knuckle (between the two MCP axes), proximal, middle,
distal; joints <f>_mcp_side (about the finger's y), <f>_mcp_fwd, <f>_pip, <f>_dip (about
its x, positive = toward the palm). Link frames sit on their joint axis with the finger
frame's orientation; the PIP and DIP axes run through the middle of the crease webs.
The palm link carries the palm, the four finger bases (the part of each finger below the
mcp_side axis), the rigid parts, 12 pulleys and 12 motors. Link meshes are the printed
finger cut at its joint planes, so the links together are the print geometry.
"""

from __future__ import annotations

import math

import numpy as np

from dashcad import frames
from dashcad.assembly import physics
from dashcad.assembly.model import Actuator, Joint, Link, MeshRef, Model, Site, Tendon
from dashcad.assembly.tendons import JOINTS, ctrl_range, deg_ranges_to_rad, tendon_map
from dashcad.layout.finger import LINKS
from dashcad.params.hand import ALL_FINGERS, HandParams
from dashcad.parts import finger as finger_part
from dashcad.parts.hand import HandLayout, T_housing_pulleys, envelope, hand_layout, hand_parts
from dashcad.parts.primitives import box, union
from dashcad.parts.solid import arrays, transform
from dashcad.units import nmm_to_nm

FINGER_LINKS = ("knuckle", "proximal", "middle", "distal")
JOINT_OF = {"knuckle": "mcp_side", "proximal": "mcp_fwd", "middle": "pip", "distal": "dip"}
# palm frame -> world: fingers up (+z), palmar face toward -y
R_WORLD_PALM = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


def joint_specs(p: HandParams, lay: HandLayout) -> dict[str, Joint]:
    f, sim, E = p.finger, p.sim, p.soft.modulus_mpa
    side = physics.mcp_range_deg(f.mcp.height_mm, f.width_mm / 2)
    fwd = physics.mcp_range_deg(f.mcp.height_mm, f.thickness_mm / 2)
    k_mcp = physics.mcp_stiffness_nmm(E, f.mcp.diameter_mm, f.mcp.height_mm)
    out = {
        "mcp_side": Joint("mcp_side", "hinge", (0.0, 1.0, 0.0), (-side, side), "mcp_side", k_mcp,
                          derivation=f"range +-2 atan(h / W) = +-{side:.1f} deg "
                                     f"(h = {f.mcp.height_mm}, W = {f.width_mm}); "
                                     f"k = E pi d^4 / (64 h) = {k_mcp:.1f} N mm/rad"),
        "mcp_fwd": Joint("mcp_fwd", "hinge", (1.0, 0.0, 0.0), (-fwd, fwd), "mcp_fwd", k_mcp,
                         derivation=f"range +-2 atan(h / T) = +-{fwd:.1f} deg; k as mcp_side"),
    }
    for key, name in (("pip_crease", "pip"), ("dip_crease", "dip")):
        c = getattr(f, key)
        hi = physics.crease_range_deg(c.width_mm, c.depth_mm, f.thickness_mm)
        k = physics.crease_stiffness_nmm(E, f.width_mm, f.thickness_mm - c.depth_mm, c.width_mm)
        out[name] = Joint(name, "hinge", (1.0, 0.0, 0.0), (-sim.extension_deg, hi), name, k,
                          derivation=f"closes at 2 atan(w / (d + T)) = {hi:.1f} deg "
                                     f"(w = {c.width_mm}, d = {c.depth_mm}); "
                                     f"k = E W t^3 / (12 w) = {k:.1f} N mm/rad (web t = {f.thickness_mm - c.depth_mm})")
    return out


def joint_dynamics(p: HandParams, specs: dict[str, Joint], coefs: dict[int, dict[str, float]]) -> dict[str, Joint]:
    """Armature and damping of each joint family.

    armature J = floor + sum_k coef_k^2 J_motor: the motors' reflected inertia seen
    through every tendon that crosses the joint (cross-couplings neglected);
    damping c = 2 zeta sqrt(k_total J), k_total = flexure stiffness + servo stiffness
    sum_k coef_k^2 kp: soft-material hysteresis lumped as viscous damping."""
    m, sim = p.rigid.motor, p.sim
    out = {}
    for fam, j in specs.items():
        c2 = sum(c.get(fam, 0.0) ** 2 for c in coefs.values())
        J = sim.armature_kgm2 + c2 * m.reflected_inertia_kgm2
        k_total = nmm_to_nm(j.stiffness) + c2 * sim.actuator_kp_nm
        damping = 2.0 * sim.damping_ratio * math.sqrt(k_total * J)
        out[fam] = Joint(j.name, j.kind, j.axis, j.range, j.cls, j.stiffness, 0.0, damping, J,
                         j.derivation + f"; armature {J:.3g} kg m^2, damping {damping:.3g} N m s/rad")
    return out


def T_link_segment(lay: HandLayout, link: str) -> np.ndarray:
    """Segment frame (where the link mesh is built) in the link frame."""
    o = lay.finger.link_origin(link)
    return frames.translation(0.0, -o[1], 0.0)


def _fill(part, params) -> float:
    from dashcad.export.printfiles import part_estimate
    return part_estimate(part, params)[1].fill_factor


# meshes decomposed with CoACD (link envelopes) and rigid blocks used as one hull each
COLLISION_MESHES = ("palm_envelope",) + tuple(f"finger_{k}_envelope" for k in FINGER_LINKS)
HULL_MESHES = ("top_plate", "motor_housing_envelope", "arm_mount")


def hand_meshes(p: HandParams, lay: HandLayout, parts: dict,
                known: dict | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every mesh the model uses, by name (mm): link meshes, their envelopes, rigid parts
    (``known`` ones are taken as given)."""
    fl = lay.finger
    meshes: dict[str, tuple[np.ndarray, np.ndarray]] = dict(known or {})
    for link in LINKS:
        meshes[f"finger_{link}"] = arrays(finger_part.link_solid(fl, link))
        if f"finger_{link}_envelope" not in meshes:
            meshes[f"finger_{link}_envelope"] = arrays(finger_part.link_solid(fl, link, cavities=False))
    for key in ("palm", "top_plate", "motor_housing", "arm_mount", "pulley"):
        meshes[key] = arrays(parts[key].solid)
    meshes["motor_housing_envelope"] = arrays(envelope(p, "motor_housing", lay))
    m = p.rigid.motor
    meshes["xc330"] = arrays(box(-m.size_mm[0] / 2, m.size_mm[0] / 2, -m.size_mm[1] / 2, m.size_mm[1] / 2,
                                 -m.size_mm[2] / 2, m.size_mm[2] / 2))
    # the palm's collision envelope includes the finger bases sitting in their sockets
    base_env = finger_part.link_solid(fl, "base", cavities=False)
    env = union([envelope(p, "palm", lay)] + [transform(base_env, lay.palm.T_palm_finger[f]) for f in ALL_FINGERS])
    meshes["palm_envelope"] = arrays(env)
    return meshes


def hand_model(p: HandParams, name: str, lay: HandLayout | None = None, parts: dict | None = None,
               meshes: dict | None = None) -> Model:
    lay = lay or hand_layout(p)
    parts = parts or hand_parts(p, lay)
    fl = lay.finger
    meshes = meshes or hand_meshes(p, lay, parts)
    soft, hard = p.soft_material, p.rigid_material
    fill = {k: _fill(v, p) for k, v in parts.items()}
    m = p.rigid.motor

    def inertial_of(key, density_key, fill_factor, T=None):
        T = np.eye(4) if T is None else T
        v, f = meshes[key]
        ine = physics.mass_properties(v, f, p.materials[density_key].density_g_cm3, fill_factor)
        return physics.moved(ine, T)

    # ---- palm link: palm, finger bases, rigid parts, pulleys, motors
    T_h = lay.rigid.T_palm_housing
    T_arm = parts["arm_mount"].placements[0]
    visuals = [MeshRef("palm", np.eye(4), soft, "palm")]
    palm_parts = [inertial_of("palm", soft, fill["palm"])]
    for fid in ALL_FINGERS:
        T = lay.palm.T_palm_finger[fid]
        visuals.append(MeshRef("finger_base", T, soft, "finger"))
        palm_parts.append(inertial_of("finger_base", soft, fill["finger"], T))
    for key, T in (("top_plate", np.eye(4)), ("motor_housing", T_h), ("arm_mount", T_arm)):
        visuals.append(MeshRef(key, T, hard, key))
        palm_parts.append(inertial_of(key, hard, fill[key], T))
    for T in T_housing_pulleys(p, lay.rigid):
        visuals.append(MeshRef("pulley", T_h @ T, hard, "pulley"))
        palm_parts.append(inertial_of("pulley", hard, fill["pulley"], T_h @ T))
    h = p.rigid.housing
    pocket_top = -(h.chamber_depth_mm + h.floor_mm)
    _, _, zc = lay.rigid.pulley_centre_local(p)
    body_z = zc - h.pulley_space_mm / 2 - m.size_mm[2] / 2
    for s in lay.rigid.slots:
        c, si = math.cos(math.radians(s.yaw_deg)), math.sin(math.radians(s.yaw_deg))
        R = np.array([[c, 0.0, -si], [0.0, 1.0, 0.0], [si, 0.0, c]])
        T_slot = frames.from_rotation(R, (s.x, 0.0, s.z))
        T = T_h @ T_slot @ frames.translation(0.0, pocket_top - m.size_mm[1] / 2, body_z)
        visuals.append(MeshRef("xc330", T, "motor"))
        palm_parts.append(physics.moved(physics.box_inertial(m.size_mm, m.mass_g, (0, 0, 0)), T))
    links = [Link("palm", None, np.eye(4), None, physics.combined(palm_parts), tuple(visuals), "palm_envelope",
                  np.eye(4), HULL_MESHES, (np.eye(4), T_h, T_arm))]

    # ---- joints, tendons and motors (the tendon map sets the joints' reflected inertia)
    specs = joint_specs(p, lay)
    ranges = deg_ranges_to_rad({j: specs[j].range for j in JOINTS})
    tm = tendon_map(fl, p.rigid.pulley.core_diameter_mm / 2, ranges, p.calibration)
    specs = joint_dynamics(p, specs, tm.coefs)
    for fid in ALL_FINGERS:
        parent, T_parent_prev = "palm", lay.palm.T_palm_finger[fid]
        prev_origin = np.zeros(3)
        for link in FINGER_LINKS:
            origin = fl.link_origin(link)
            T_pl = T_parent_prev @ frames.translation(*(origin - prev_origin))
            js = specs[JOINT_OF[link]]
            joint = Joint(f"{fid}_{js.name}", js.kind, js.axis, js.range, js.cls, js.stiffness, js.springref,
                          js.damping, js.armature, js.derivation)
            Ts = T_link_segment(lay, link)
            ine = inertial_of(f"finger_{link}", soft, fill["finger"], Ts)
            links.append(Link(f"{fid}_{link}", parent, T_pl, joint, ine,
                              (MeshRef(f"finger_{link}", Ts, soft, "finger"),), f"finger_{link}_envelope", Ts))
            parent, T_parent_prev, prev_origin = f"{fid}_{link}", np.eye(4), origin
    tip = fl.tip_point - fl.link_origin("distal")
    sites = [Site(f"{fid}_tip", f"{fid}_distal", tuple(float(x) for x in tip)) for fid in ALL_FINGERS]
    tendons, actuators = [], []
    for fid in ALL_FINGERS:
        for k in (0, 1, 2):
            coefs = {f"{fid}_{j}": c for j, c in tm.coefs[k].items()}
            t = Tendon(f"{fid}_t{k}", coefs, tm.offsets[k])
            tendons.append(t)
            lo, hi = ctrl_range(tm.coefs[k], tm.offsets[k], ranges)
            actuators.append(Actuator(f"{fid}_m{k}", t.name, "tendon", (lo, hi), p.sim.actuator_kp_nm,
                                      p.sim.actuator_kv_nms, (-m.stall_torque_nm, m.stall_torque_nm), t.offset_rad))
    excludes = []
    for fid in ALL_FINGERS:
        chain = ["palm"] + [f"{fid}_{k}" for k in FINGER_LINKS]
        excludes += list(zip(chain[:-1], chain[1:], strict=True)) + [("palm", f"{fid}_proximal")]
    materials = {soft: tuple(p.soft.color), hard: tuple(p.rigid_mat.color), "motor": (0.1, 0.1, 0.12, 1.0)}
    T_world = frames.from_rotation(R_WORLD_PALM, (0.0, 0.0, 0.0))
    lowest = min(frames.apply(vis.T_link_mesh, meshes[vis.mesh][0])[:, 1].min() for vis in links[0].visuals)
    T_world[2, 3] = -lowest + 5.0  # mm: the arm mount floats 5 mm above the floor
    return Model(name, links, meshes, materials, sites, tendons, actuators, excludes,
                 T_world_root=T_world, timestep_s=p.sim.timestep_s, solver="Newton",
                 metadata={"tendon_source": tm.source, "spans_rad": tm.spans, "ranges_rad": ranges,
                           "pulley_radius_mm": p.rigid.pulley.core_diameter_mm / 2,
                           "motor": m.model, "stall_torque_nm": m.stall_torque_nm,
                           "derivations": {j: specs[j].derivation for j in JOINTS}})
