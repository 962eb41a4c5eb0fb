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

import dataclasses
import math

import numpy as np

from dashcad import frames
from dashcad.fabrication.printed import fill_factor
from dashcad.families.hand import cables, poses
from dashcad.families.hand.calibration.command import command_map
from dashcad.families.hand.layout import HandLayout, hand_layout
from dashcad.families.hand.layout.finger import LINKS, FingerLayout
from dashcad.families.hand.layout.palm import thumb_position
from dashcad.families.hand.parts import T_housing_pulleys, envelope, hand_parts, palm_envelope_cover
from dashcad.families.hand.parts import finger as finger_part
from dashcad.families.hand.schema import ALL_FINGERS, HandParams
from dashcad.families.hand.tendons import (
    JOINTS,
    deg_ranges_to_rad,
    geometric_coefs,
    motor_spans,
)
from dashcad.geometry.memo import exact_key, memoised
from dashcad.geometry.primitives import box, union
from dashcad.geometry.solid import arrays, transform
from dashcad.model import physics
from dashcad.model.model import (
    Actuator,
    Cable,
    CommandMap,
    Inertial,
    Joint,
    Keyframe,
    Link,
    MeshRef,
    Model,
    MotorCommand,
    Site,
    Transmission,
)
from dashcad.units import nmm_to_nm

FINGER_LINKS = ("knuckle", "proximal", "middle", "distal")
JOINT_OF = {"knuckle": "mcp_side", "proximal": "mcp_fwd", "middle": "pip", "distal": "dip"}
# palm frame -> world: fingers up (+z), palmar face toward -y
R_WORLD_PALM = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
FLOAT_ABOVE_FLOOR_MM = 5.0  # the arm mount hangs this far above the scene's floor
MOTOR_RGBA = (0.1, 0.1, 0.12, 1.0)
CABLES = "cables: one rotor per motor, fixed tendons that only pull, moment arms of the channel geometry"

# meshes decomposed with CoACD (link envelopes) and rigid blocks used as one hull each
COLLISION_MESHES = ("palm_envelope",) + tuple(f"finger_{k}_envelope" for k in FINGER_LINKS)
HULL_MESHES = ("top_plate", "motor_housing_envelope", "arm_mount")


def joint_specs(p: HandParams, lay: HandLayout) -> dict[str, Joint]:
    """Range and stiffness of each joint family, from the flexures' geometry."""
    f, sim, E = p.finger, p.sim, p.soft.modulus_mpa
    side = physics.mcp_range_deg(f.mcp.height_mm, f.width_mm / 2)
    fwd = lay.finger.mcp_square_faces_deg
    fold = lay.finger.mcp_fwd_closing_deg
    k_mcp = physics.mcp_stiffness_nmm(E, f.mcp.diameter_mm, f.mcp.height_mm)
    out = {
        "mcp_side": Joint("mcp_side", "hinge", (0.0, 1.0, 0.0), (-side, side), "mcp_side", k_mcp,
                          derivation=f"range +-2 atan(h / W) = +-{side:.1f} deg "
                                     f"(h = {f.mcp.height_mm}, W = {f.width_mm}); "
                                     f"k = E pi d^4 / (64 h) = {k_mcp:.1f} N mm/rad"),
        "mcp_fwd": Joint("mcp_fwd", "hinge", (1.0, 0.0, 0.0), (-fwd, fold), "mcp_fwd", k_mcp,
                         derivation=f"extension 2 atan(h / T) = {fwd:.1f} deg; flexion {fold:.1f} deg "
                                    f"({'the palmar reliefs meet' if f.mcp.palmar_relief else 'as extension'}); "
                                    "k as mcp_side"),
    }
    for c in lay.finger.creases:
        hi = c.closing_deg
        k = physics.crease_stiffness_nmm(E, f.width_mm, c.web_mm, c.width_mm)
        out[c.name] = Joint(c.name, "hinge", (1.0, 0.0, 0.0), (-sim.extension_deg, hi), c.name, k,
                            derivation=f"closes at 2 atan(w / (d + T)) = {hi:.1f} deg "
                                       f"(w = {c.width_mm}, d = {c.depth_mm}); "
                                       f"k = E W t^3 / (12 w) = {k:.1f} N mm/rad (web t = {c.web_mm})")
    return out


def joint_dynamics(p: HandParams, specs: dict[str, Joint], carried_kgm2: dict[str, float]) -> dict[str, Joint]:
    """Armature and damping of each joint family: armature = the floor; damping
    c = 2 zeta sqrt(k J) with k the flexure's stiffness and J the links the joint carries
    about its axis (soft-material hysteresis lumped as viscous damping). The motors' inertia
    sits on their own rotors, behind cables that only pull."""
    sim = p.sim
    out = {}
    for fam, j in specs.items():
        J = sim.armature_kgm2 + carried_kgm2[fam]
        damping = 2.0 * sim.damping_ratio * math.sqrt(nmm_to_nm(j.stiffness) * J)
        out[fam] = Joint(j.name, j.kind, j.axis, j.range, j.cls, j.stiffness, 0.0, damping, sim.armature_kgm2,
                         j.derivation + f"; carries {J:.3g} kg m^2, damping {damping:.3g} N m s/rad")
    return out


def carried_inertia(lay: HandLayout, inertials: dict[str, Inertial]) -> dict[str, float]:
    """kg m^2 about each joint family's axis of the links it carries, finger straight."""
    fl, out = lay.finger, {}
    for i, link in enumerate(FINGER_LINKS):
        spec = JOINT_OF[link]
        axis = np.array((0.0, 1.0, 0.0) if spec == "mcp_side" else (1.0, 0.0, 0.0))
        o = fl.link_origin(link)
        J = 0.0
        for other in FINGER_LINKS[i:]:
            ine = physics.moved(inertials[other], frames.translation(*(fl.link_origin(other) - o)))
            d = np.asarray(ine.com_mm) - axis * (axis @ np.asarray(ine.com_mm))
            J += axis @ ine.inertia_g_mm2 @ axis + ine.mass_g * (d @ d)
        out[spec] = J * 1e-9  # g mm^2 -> kg m^2
    return out


def T_link_segment(lay: HandLayout, link: str) -> np.ndarray:
    """Segment frame (where the link mesh is built) in the link frame."""
    o = lay.finger.link_origin(link)
    return frames.translation(0.0, -o[1], 0.0)


def hand_meshes(p: HandParams, lay: HandLayout, parts: dict,
                known: dict | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every mesh the model uses, by name (mm): link meshes, their envelopes, rigid parts
    (``known`` ones, made from the same parameters, are taken as given)."""
    return dict(_hand_meshes(p, lay, parts, known))


@memoised(lambda p, lay, parts, known=None: exact_key(p))
def _hand_meshes(p: HandParams, lay: HandLayout, parts: dict,
                 known: dict | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    fl = lay.finger
    meshes: dict[str, tuple[np.ndarray, np.ndarray]] = dict(known or {})
    for link in LINKS:
        meshes[f"finger_{link}"] = arrays(finger_part.link_solid(fl, link))
        if f"finger_{link}_envelope" not in meshes:
            meshes[f"finger_{link}_envelope"] = arrays(finger_part.link_envelope(fl, link))
    for key in ("palm", "top_plate", "motor_housing", "arm_mount", "pulley"):
        meshes[key] = arrays(parts[key].solid)
    meshes["motor_housing_envelope"] = arrays(envelope(p, "motor_housing", lay))
    sx, sy, sz = p.rigid.motor.size_mm
    meshes["xc330"] = arrays(box(-sx / 2, sx / 2, -sy / 2, sy / 2, -sz / 2, sz / 2))
    # the palm's collision envelope includes the finger bases sitting in their sockets
    base_env = finger_part.link_solid(fl, "base", cavities=False)
    env = union([envelope(p, "palm", lay)] + [transform(base_env, lay.palm.T_palm_finger[f]) for f in ALL_FINGERS])
    meshes["palm_envelope"] = arrays(env)
    return meshes


class _Inertials:
    """Mass properties of a mesh placed in a link, from the design's materials."""

    def __init__(self, p: HandParams, meshes: dict):
        self.p, self.meshes = p, meshes
        self._done: dict = {}  # a mesh placed several times (4 finger bases, 12 pulleys) is integrated once

    def __call__(self, key: str, material: str, fill: float, T: np.ndarray | None = None) -> Inertial:
        if (key, material, fill) not in self._done:
            v, f = self.meshes[key]
            self._done[(key, material, fill)] = physics.mass_properties(v, f, self.p.materials[material].density_g_cm3,
                                                                        fill)
        return physics.moved(self._done[(key, material, fill)], np.eye(4) if T is None else T)


def motor_placements(p: HandParams, lay: HandLayout) -> list[np.ndarray]:
    """T_palm_motor of the 12 motors' bodies in their pockets."""
    out = []
    for s in lay.rigid.slots:
        c, si = math.cos(math.radians(s.yaw_deg)), math.sin(math.radians(s.yaw_deg))
        R = np.array([[c, 0.0, -si], [0.0, 1.0, 0.0], [si, 0.0, c]])
        T_slot = frames.from_rotation(R, (s.x, 0.0, s.z))
        out.append(lay.rigid.T_palm_housing @ T_slot @ frames.translation(*lay.rigid.motor_centre_local))
    return out


def palm_link(p: HandParams, lay: HandLayout, parts: dict, inertial: _Inertials) -> Link:
    """The palm link: palm, finger bases, rigid parts, pulleys and motors."""
    soft, hard = p.soft_material, p.rigid_material
    fill = {k: fill_factor(v, p) for k, v in parts.items()}
    T_h = lay.rigid.T_palm_housing
    T_arm = parts["arm_mount"].placements[0]
    visuals = [MeshRef("palm", np.eye(4), soft, "palm")]
    pieces = [inertial("palm", soft, fill["palm"])]
    for fid in ALL_FINGERS:
        T = lay.palm.T_palm_finger[fid]
        visuals.append(MeshRef("finger_base", T, soft, "finger"))
        pieces.append(inertial("finger_base", soft, fill["finger"], T))
    for key, T in (("top_plate", np.eye(4)), ("motor_housing", T_h), ("arm_mount", T_arm)):
        visuals.append(MeshRef(key, T, hard, key))
        pieces.append(inertial(key, hard, fill[key], T))
    for T in T_housing_pulleys(p, lay.rigid):
        visuals.append(MeshRef("pulley", T_h @ T, hard, "pulley"))
        pieces.append(inertial("pulley", hard, fill["pulley"], T_h @ T))
    m = p.rigid.motor
    for T in motor_placements(p, lay):
        visuals.append(MeshRef("xc330", T, "motor"))
        pieces.append(physics.moved(physics.box_inertial(m.size_mm, m.mass_g, (0, 0, 0)), T))
    return Link("palm", None, np.eye(4), None, physics.combined(pieces), tuple(visuals), "palm_envelope",
                np.eye(4), HULL_MESHES, (np.eye(4), T_h, T_arm))


def finger_inertials(p: HandParams, lay: HandLayout, fill: float, inertial: _Inertials) -> dict[str, Inertial]:
    """Mass properties of each finger link in its link frame."""
    return {link: inertial(f"finger_{link}", p.soft_material, fill, T_link_segment(lay, link)) for link in FINGER_LINKS}


def finger_links(p: HandParams, lay: HandLayout, fid: str, specs: dict[str, Joint],
                 inertials: dict[str, Inertial]) -> list[Link]:
    """One finger's chain: knuckle, proximal, middle, distal, each on its joint."""
    fl = lay.finger
    links = []
    parent, T_parent_prev, prev_origin = "palm", lay.palm.T_palm_finger[fid], np.zeros(3)
    for link in FINGER_LINKS:
        origin = fl.link_origin(link)
        T_pl = T_parent_prev @ frames.translation(*(origin - prev_origin))
        js = specs[JOINT_OF[link]]
        joint = Joint(f"{fid}_{js.name}", js.kind, js.axis, js.range, js.cls, js.stiffness, js.springref,
                      js.damping, js.armature, js.derivation)
        Ts = T_link_segment(lay, link)
        links.append(Link(f"{fid}_{link}", parent, T_pl, joint, inertials[link],
                          (MeshRef(f"finger_{link}", Ts, p.soft_material, "finger"),), f"finger_{link}_envelope", Ts))
        parent, T_parent_prev, prev_origin = f"{fid}_{link}", np.eye(4), origin
    return links


# 1 mg: the rotor's mass is in its motor's (on the palm), its inertia in the joint's armature
ROTOR_INERTIAL = Inertial(1e-3, (0.0, 0.0, 0.0), np.eye(3) * 1e-3)


def rotor_links(p: HandParams, lay: HandLayout, sv: cables.Servo) -> list[Link]:
    """One rotor per motor, on the axis of its pulley: a hinge with the motor's reflected
    inertia and its back-EMF as damping (MJCF only)."""
    T_h = lay.rigid.T_palm_housing
    out = []
    for s, T in zip(lay.rigid.slots, T_housing_pulleys(p, lay.rigid), strict=True):
        name = f"{s.finger}_rotor{s.tendon}"
        j = Joint(name, "hinge", (0.0, 0.0, 1.0), (-ROTOR_TRAVEL_DEG, ROTOR_TRAVEL_DEG), "rotor", 0.0, 0.0,
                  sv.back_emf_nms, sv.rotor_inertia_kgm2,
                  f"{p.rigid.motor.model} output shaft: armature {sv.rotor_inertia_kgm2:g} kg m^2 (reflected rotor), "
                  f"damping stall / no-load speed = {sv.back_emf_nms:.4f} N m s/rad (back-EMF)")
        out.append(Link(name, "palm", T_h @ T, j, ROTOR_INERTIAL, (), None, sim_only=True))
    return sorted(out, key=lambda lk: (ALL_FINGERS.index(lk.name[:2]), lk.name))


ROTOR_TRAVEL_DEG = 3600.0  # ten turns either way: extended position mode, never reached


def finger_cables(p: HandParams, fl: FingerLayout, fid: str) -> list[Cable]:
    r = p.rigid.pulley.core_diameter_mm / 2
    out = []
    for c in cables.cable_specs(fl):
        arms = {f"{fid}_rotor{c.motor}": -c.winding * r}
        arms.update({f"{fid}_{j}": a for j, a in c.arms_mm.items() if a})
        out.append(Cable(f"{fid}_{c.name}", arms, f"{fid}_m{c.motor}", fid, c.motor, p.sim.tendon_friction_n,
                         p.sim.cable_timeconst_s))
    return out


def rest_angles_deg(p: HandParams) -> dict[int, float]:
    """Each motor's rest command: the lateral pair centred, the flexors paid out by the rest slack."""
    slack = math.degrees(p.sim.cable_rest_slack_mm / (p.rigid.pulley.core_diameter_mm / 2))
    return {0: 0.0, 1: -slack, 2: -slack}


def motors(p: HandParams, fl: FingerLayout, ranges: dict, sv: cables.Servo) -> list[Actuator]:
    """A position servo on every rotor; its range spans the rest command to the angle that
    pulls every crossed joint to its limit, and saturates the servo there."""
    r = p.rigid.pulley.core_diameter_mm / 2
    taut = cables.motor_arms(cables.cable_specs(fl), r)
    rest = rest_angles_deg(p)
    out = []
    for fid in ALL_FINGERS:
        for k in (0, 1, 2):
            hi = sum(max(c * ranges[j][0], c * ranges[j][1]) for j, c in taut[k].items()) + 2 * sv.saturation_rad
            lo = -hi if k == 0 else math.radians(rest[k])
            out.append(Actuator(f"{fid}_m{k}", f"{fid}_rotor{k}", "joint", (lo, hi), sv.kp_nm_rad,
                                p.sim.actuator_kv_nms, (-sv.stall_torque_nm, sv.stall_torque_nm), 0.0,
                                sv.no_load_speed_rad_s))
    return out


def hand_model(p: HandParams, name: str, lay: HandLayout | None = None, parts: dict | None = None,
               meshes: dict | None = None) -> Model:
    lay = lay or hand_layout(p)
    parts = parts or hand_parts(p, lay)
    meshes = meshes or hand_meshes(p, lay, parts)
    inertial = _Inertials(p, meshes)
    links = [palm_link(p, lay, parts, inertial)]
    # joints, tendons and motors (the tendon map sets the joints' reflected inertia)
    specs = joint_specs(p, lay)
    ranges = deg_ranges_to_rad({j: specs[j].range for j in JOINTS})
    fin = finger_inertials(p, lay, fill_factor(parts["finger"], p), inertial)
    specs = joint_dynamics(p, specs, carried_inertia(lay, fin))
    for fid in ALL_FINGERS:
        links += finger_links(p, lay, fid, specs, fin)
    sv = cables.servo(p.rigid.motor)
    links += rotor_links(p, lay, sv)
    tip = lay.finger.tip_point - lay.finger.link_origin("distal")
    sites = [Site(f"{fid}_tip", f"{fid}_distal", tuple(float(x) for x in tip)) for fid in ALL_FINGERS]
    cabs = [c for fid in ALL_FINGERS for c in finger_cables(p, lay.finger, fid)]
    actuators = motors(p, lay.finger, ranges, sv)
    home = {f"{fid}_rotor{k}": a for fid in ALL_FINGERS for k, a in rest_angles_deg(p).items()}
    excludes = []
    for fid in ALL_FINGERS:
        chain = ["palm"] + [f"{fid}_{k}" for k in FINGER_LINKS]
        excludes += list(zip(chain[:-1], chain[1:], strict=True))
    # the MCP cylinder (base, knuckle and proximal pieces) is one printed flexure that bends
    flexure_excludes = [("palm", f"{fid}_proximal") for fid in ALL_FINGERS]
    flexure_groups = {f"{fid}_{k}": fid for fid in ALL_FINGERS for k in ("knuckle", "proximal")}
    materials = {p.soft_material: tuple(p.soft.color), p.rigid_material: tuple(p.rigid_mat.color),
                 "motor": MOTOR_RGBA}
    T_world = frames.from_rotation(R_WORLD_PALM, (0.0, 0.0, 0.0))
    lowest = min(frames.apply(vis.T_link_mesh, meshes[vis.mesh][0])[:, 1].min() for vis in links[0].visuals)
    T_world[2, 3] = -lowest + FLOAT_ABOVE_FLOOR_MM
    cm = command_map(p, lay.finger, ranges)
    spans = motor_spans(geometric_coefs(lay.finger, p.rigid.pulley.core_diameter_mm / 2), ranges)
    transmission = Transmission(CABLES, p.rigid.motor.model, p.rigid.pulley.core_diameter_mm / 2, spans)
    model = Model(name, links, meshes, materials, sites, [], actuators, excludes, cables=cabs, home_qpos=home,
                  limit_solref=(p.sim.limit_timeconst_s, 1.0),
                  T_world_root=T_world, timestep_s=p.sim.timestep_s, solver="Newton", transmission=transmission,
                  command_map=cm, sim_command_map=sim_command_map(p, lay.finger, specs, sv, cm),
                  groups=ALL_FINGERS, group_symbol="f", flexure_excludes=flexure_excludes,
                  flexure_groups=flexure_groups)
    statics = dict.fromkeys(ALL_FINGERS, finger_statics(p, lay.finger, specs, ranges, sv))  # four identical fingers
    found = poses.find_poses(model, statics, thumb_position(p), pose_shapes(p, lay))
    return dataclasses.replace(model, keyframes=[Keyframe(k.name, k.qpos_deg, k.ctrl) for k in found])


def pose_shapes(p: HandParams, lay: HandLayout) -> poses.Shapes:
    """The convex pieces the pose search keeps apart: a finger's middle and distal links
    (link frames) and the palm with the finger bases (the palm link's frame)."""
    links = {link: link_pose_pieces(lay.finger, link, T_link_segment(lay, link)) for link in ("middle", "distal")}
    palm = [pc.points for pc in palm_envelope_cover(p, lay).pieces]
    return poses.Shapes(links, poses.Placed.of(poses.with_planes(palm)))


@memoised(lambda fl, link, T: (finger_part.outer_inputs(fl, link), exact_key(T)), shared=True)
def link_pose_pieces(fl: FingerLayout, link: str, T_link_segment: np.ndarray) -> poses.Placed:
    """A finger link's construction cover in its link frame, as the pose search takes it
    (shared by every design with the same link)."""
    cover = finger_part.link_cover(fl, link)
    return poses.Placed.of(poses.with_planes([frames.apply(T_link_segment, pc.points) for pc in cover.pieces]))


def hand_statics(p: HandParams, lay: HandLayout) -> poses.FingerStatics:
    """One finger's statics (the four are identical), from the parameters alone."""
    specs = joint_specs(p, lay)
    ranges = deg_ranges_to_rad({j: specs[j].range for j in JOINTS})
    return finger_statics(p, lay.finger, specs, ranges, cables.servo(p.rigid.motor))


def finger_statics(p: HandParams, fl: FingerLayout, specs: dict[str, Joint], ranges: dict,
                   sv: cables.Servo) -> poses.FingerStatics:
    """A finger's cables, flexures and servo in SI, for the pose search."""
    by = {c.name: c for c in cables.cable_specs(fl)}
    arms = np.array([[by[n].arms_mm.get(j, 0.0) / 1000.0 for j in JOINTS] for n in ("t0p", "t1", "t2")])
    r_m = p.rigid.pulley.core_diameter_mm / 2000.0
    rest = rest_angles_deg(p)
    return poses.FingerStatics(arms, np.array([nmm_to_nm(specs[j].stiffness) for j in JOINTS]),
                               np.array([ranges[j][0] for j in JOINTS]), np.array([ranges[j][1] for j in JOINTS]),
                               r_m, sv.kp_nm_rad, tuple(math.radians(rest[k]) for k in (0, 1, 2)),
                               poses.SERVO_USE * sv.stall_torque_nm / r_m)


SIM_CALIBRATION = ("cable model: quasi-static inverse (each cable taut at the joint targets, plus its servo's "
                   "deflection under the tension the flexures need)")


def sim_command_map(p: HandParams, fl: FingerLayout, specs: dict[str, Joint], sv: cables.Servo,
                    cm: CommandMap) -> CommandMap:
    """The simulated hand's own calibration, in the command map's form (its teleop and
    drive as the design's): the motor commands that hold joint targets in free air."""
    k = {j: nmm_to_nm(specs[j].stiffness) for j in JOINTS}
    inv = cables.inverse_coefs(cables.cable_specs(fl), k, p.rigid.pulley.core_diameter_mm / 2, sv)
    motors = tuple(MotorCommand(mc.actuator, {f"{mc.group}_{j}": float(c) for j, c in inv[mc.index].items()}, 0.0,
                                mc.span_rad, mc.zero_tick, mc.direction, mc.group, mc.index) for mc in cm.motors)
    return CommandMap(SIM_CALIBRATION, motors, cm.joints, cm.ticks_per_rev, cm.tick_limits)
