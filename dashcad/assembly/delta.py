"""The compliant delta as a closed-chain model (and the two-delta gripper, and a reduced
Cartesian variant).

Tree per leg i: base -> carriage_i (slide along z) -> btail_i (side hinge u, bottom) ->
beamA_i, beamB_i (parallelogram hinges) ; beamA_i -> ttail_i (parallelogram hinge, top);
leg 0's ttail carries the platform (side hinge u', top). Loops close with connect
equalities: each parallelogram (beamB's top to ttail), and legs 1 and 2 at their top side
hinges (two points on the hinge axis, so they act as hinges). The bodies are the pieces
of the flat print cut at the hinge centres, placed at the home pose (every actuator at
half travel), so qpos = 0 is home and the constraints hold there.

Hinge stiffness k = E b t^3 / (12 l) per living hinge. The model has three of the four
parallelogram hinges as joints, so the top one counts twice; legs 1 and 2 have no
top-side-hinge joint (a connect closes them), so their bottom side hinge counts twice
(both turn by the same angle when the platform stays level).
"""

from __future__ import annotations

import math

import numpy as np

from dashcad import frames
from dashcad.assembly import physics
from dashcad.assembly.model import Actuator, Connect, Joint, Link, MeshRef, Model, Site
from dashcad.kinematics.delta import leg_angles
from dashcad.layout.delta import T_base_leg, delta_of, home_heights, home_position, leg_layout
from dashcad.params.delta import DeltaParams, TipShape
from dashcad.parts import delta as dparts
from dashcad.parts.primitives import box, cylinder_z, union
from dashcad.parts.solid import arrays, transform
from dashcad.units import mm_to_m

ACTUATOR_BODY_MM = 60.0  # visual length of an actuator body below the carriage's zero


def delta_meshes(p: DeltaParams, parts: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The model's meshes (mm): the flat print cut at the hinge centres, and the printed
    mounts and fingertip as they are (taken from ``parts``, not built again)."""
    lay = leg_layout(p)
    h = lay.h
    m: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    # pieces in the leg's flat frame, cut at the hinge centres
    m["leg_tab"] = arrays(dparts.leg_piece(lay, lay.L, lay.end) - dparts.tab_hole(p, lay))
    m["leg_btail"] = arrays(dparts.leg_piece(lay, lay.L - lay.k, lay.L))
    beams = dparts.leg_piece(lay, lay.k, lay.L - lay.k)
    m["leg_beamA"] = arrays(beams.trim_by_plane((-1.0, 0.0, 0.0), 0.0))
    m["leg_beamB"] = arrays(beams.trim_by_plane((1.0, 0.0, 0.0), 0.0))
    m["leg_ttail"] = arrays(dparts.leg_piece(lay, 0.0, lay.k))
    tw = lay.tail_w / 2
    root = box(-tw, tw, -h / 2 - 1.0, -h / 2, 0.0, lay.depth)
    halves = [transform(union([root, dparts.leg_piece(lay, -h / 2, 0.0)]), dparts.T_top_leg(p, i)) for i in range(3)]
    m["platform"] = arrays(union([dparts.platform_solid(p, lay)] + halves))
    for key in ("fingertip", "carriage_mount", "base_plate"):
        m[key] = arrays(parts[key].solid)
    bw, bt = p.actuator.body_mm
    m["actuator_body"] = arrays(box(-bw / 2, bw / 2, -bt / 2, bt / 2, -ACTUATOR_BODY_MM, 0.0))
    m["actuator_rod"] = arrays(cylinder_z(p.actuator.rod_diameter_mm, -p.actuator.usable_mm - 5.0, 0.0))
    return m


def delta_model(p: DeltaParams, name: str, prefix: str = "", T_world_base: np.ndarray | None = None,
                meshes: dict | None = None, parts: dict | None = None) -> Model:
    from dashcad.export.printfiles import part_estimate
    parts = parts or dparts.delta_parts(p)
    meshes = meshes or delta_meshes(p, parts)
    lay = leg_layout(p)
    d = delta_of(p)
    pos0 = home_position(p)
    h0 = home_heights(p)
    soft, rigid = p.material, p.mount_material
    fill_top, fill_mount, fill_tip = (part_estimate(parts[k], p)[1].fill_factor
                                      for k in ("delta_top", "carriage_mount", "fingertip"))
    E = p.materials[soft].modulus_mpa
    k_n = physics.living_hinge_stiffness_nmm(E, lay.depth, lay.hinge_t, lay.h)
    k_s = physics.living_hinge_stiffness_nmm(E, lay.tail_w, lay.side_t, lay.h)
    sim = p.sim
    P = prefix

    def ine(mesh, material, fill, T=None):
        T = np.eye(4) if T is None else T
        v, f = meshes[mesh]
        return physics.moved(physics.mass_properties(v, f, p.materials[material].density_g_cm3, fill), T)

    def hinge(jname, axis, k, rng=None):
        lo, hi = rng or (-p.leg.max_shear_deg, p.leg.max_shear_deg)
        return Joint(P + jname, "hinge", tuple(axis), (lo, hi), "living_hinge", k, 0.0, sim.hinge_damping_nms,
                     1e-7, f"living hinge k = E b t^3 / (12 l) = {k:.3f} N mm/rad")

    links: list[Link] = []
    base_vis = [MeshRef("base_plate", frames.translation(0.0, 0.0, -ACTUATOR_BODY_MM - p.base.thickness_mm), rigid,
                        "base_plate")]
    for i in range(3):
        b = d.base_point(i)
        T = frames.from_rotation(frames.rot_z(math.degrees(math.atan2(b[1], b[0]))), b)
        base_vis.append(MeshRef("actuator_body", T, "actuator"))
    base_ine = physics.combined([ine("base_plate", rigid, fill_mount, base_vis[0].T_link_mesh)]
                                + [physics.moved(physics.box_inertial((*p.actuator.body_mm, ACTUATOR_BODY_MM), 60.0,
                                                                      (0, 0, -ACTUATOR_BODY_MM / 2)), v.T_link_mesh)
                                   for v in base_vis[1:]])
    links.append(Link(P + "base", None, np.eye(4) if T_world_base is None else T_world_base, None, base_ine,
                      tuple(base_vis), None))
    connects = []
    y_mid = lay.depth / 2
    for i in range(3):
        Tl = T_base_leg(p, i, pos0)  # flat leg frame in the base frame
        R = Tl[:3, :3]
        C = Tl @ np.array([0.0, lay.L, y_mid, 1.0])  # bottom side hinge point
        T_base_car = frames.from_rotation(R, C[:3])
        T_car_flat = frames.translation(0.0, -lay.L, -y_mid)
        slide_axis = R.T @ np.array([0.0, 0.0, 1.0])
        car = Joint(f"{P}act{i}", "slide", tuple(slide_axis), (-h0[i], p.actuator.usable_mm - h0[i]), "carriage",
                    0.0, 0.0, 0.0, 0.0, "linear actuator carriage")
        # the mount caps the rod: rod axis is the base z; the mount sits on the tab's end
        T_car_mount = frames.from_rotation(R.T, (0.0, 0.0, 0.0)) @ frames.translation(0.0, 0.0, -p.carriage.length_mm)
        vis = (MeshRef("leg_tab", T_car_flat, soft, "delta_top"), MeshRef("carriage_mount", T_car_mount, rigid,
                                                                        "carriage_mount"),
               MeshRef("actuator_rod", T_car_mount, "actuator"))
        car_ine = physics.combined([ine("leg_tab", soft, fill_top, T_car_flat),
                                    ine("carriage_mount", rigid, fill_mount, T_car_mount),
                                    physics.moved(physics.box_inertial((5, 5, 40), p.actuator.moving_mass_g,
                                                                       (0, 0, -20)), T_car_mount)])
        links.append(Link(f"{P}carriage{i}", P + "base", T_base_car, car, car_ine, vis, "leg_tab", T_car_flat))
        k_u = k_s * (1 if i == 0 else 2)
        links.append(Link(f"{P}btail{i}", f"{P}carriage{i}", np.eye(4),
                          hinge(f"u{i}", (1, 0, 0), k_u, (-80.0, 80.0)),
                          ine("leg_btail", soft, fill_top, T_car_flat),
                          (MeshRef("leg_btail", T_car_flat, soft, "delta_top"),), "leg_btail", T_car_flat))
        for side, x in zip("AB", lay.beam_x, strict=True):
            T_pl = frames.translation(x, -lay.k, 0.0)
            T_mesh = frames.translation(-x, -(lay.L - lay.k), -y_mid)
            links.append(Link(f"{P}beam{side}{i}", f"{P}btail{i}", T_pl, hinge(f"n{side}{i}", (0, 0, 1), k_n),
                              ine(f"leg_beam{side}", soft, fill_top, T_mesh),
                              (MeshRef(f"leg_beam{side}", T_mesh, soft, "delta_top"),), f"leg_beam{side}", T_mesh))
        xa, xb = lay.beam_x
        T_pl = frames.translation(0.0, -(lay.L - 2 * lay.k), 0.0)
        T_mesh = frames.translation(-xa, -lay.k, -y_mid)
        links.append(Link(f"{P}ttail{i}", f"{P}beamA{i}", T_pl, hinge(f"nt{i}", (0, 0, 1), 2 * k_n),
                          ine("leg_ttail", soft, fill_top, T_mesh),
                          (MeshRef("leg_ttail", T_mesh, soft, "delta_top"),), "leg_ttail", T_mesh))
        connects.append(Connect(f"{P}parallelogram{i}", f"{P}beamB{i}", (0.0, -(lay.L - 2 * lay.k), 0.0),
                                f"{P}ttail{i}", (xb - xa, 0.0, 0.0)))
        if i > 0:
            T_base_tt = Tl @ frames.translation(xa, lay.k, y_mid)
            T_base_plat = frames.translation(*(pos0 + d.platform_point(0)))
            for sgn in (-1, 1):
                a = np.array([sgn * lay.tail_w / 2 - xa, -lay.k, 0.0])
                b = frames.apply(frames.inverse(T_base_plat) @ T_base_tt, [a])[0]
                connects.append(Connect(f"{P}top_hinge{i}{'ab'[sgn > 0]}", f"{P}ttail{i}", tuple(a), P + "platform",
                                        tuple(float(x) for x in b)))
    # platform: child of leg 0's top tail, axes aligned with the base, its frame on leg 0's
    # top side-hinge axis (the joint), the platform centre at -q0
    q0 = d.platform_point(0)
    Tl0 = T_base_leg(p, 0, pos0)
    T_base_tt0 = Tl0 @ frames.translation(lay.beam_x[0], lay.k, y_mid)
    T_base_plat = frames.translation(*(pos0 + q0))
    T_tt_plat = frames.inverse(T_base_tt0) @ T_base_plat
    T_plat_mesh = frames.translation(-q0[0], -q0[1], -y_mid)
    tip_z = lay.depth + 3.0 - y_mid
    T_plat_tip = frames.translation(-q0[0], -q0[1], tip_z)
    if p.fingertip.shape is TipShape.SPHERICAL:
        contact = p.fingertip.stem_length_mm + 1.8 * p.fingertip.sphere_diameter_mm / 2
    else:
        contact = p.fingertip.stem_length_mm + p.fingertip.thickness_mm
    u0 = d.tangential(0)
    plat_ine = physics.combined([ine("platform", soft, fill_top, T_plat_mesh),
                                 ine("fingertip", p.fingertip.material, fill_tip, T_plat_tip)])
    links.append(Link(P + "platform", f"{P}ttail0", T_tt_plat, hinge("u0t", tuple(u0), k_s, (-80.0, 80.0)), plat_ine,
                      (MeshRef("platform", T_plat_mesh, soft, "delta_top"),
                       MeshRef("fingertip", T_plat_tip, p.fingertip.material, "fingertip")), "platform", T_plat_mesh,
                      ("fingertip",), (T_plat_tip,)))
    sites = [Site(P + "ee", P + "platform", (-q0[0], -q0[1], 0.0)),
             Site(P + "tip", P + "platform", (-q0[0], -q0[1], tip_z + contact))]
    actuators = [Actuator(f"{P}act{i}", f"{P}act{i}", "joint", (0.0, mm_to_m(p.actuator.usable_mm)),
                          sim.actuator_kp_n_m, sim.actuator_kv_ns_m, (-p.actuator.max_force_n, p.actuator.max_force_n),
                          mm_to_m(float(h0[i]))) for i in range(3)]
    excludes = []
    names = [lk.name for lk in links]
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            excludes.append((names[a], names[b]))
    materials = {soft: tuple(p.materials[soft].color), rigid: tuple(p.materials[rigid].color),
                 p.fingertip.material: tuple(p.materials[p.fingertip.material].color), "actuator": (0.2, 0.2, 0.22, 1)}
    md = {"home_position_mm": [float(x) for x in pos0], "home_heights_mm": [float(x) for x in h0],
          "hinge_stiffness_nmm": {"parallelogram": k_n, "side": k_s},
          "leg_angles_home_rad": [list(a) for a in leg_angles(d, pos0)]}
    lift = frames.translation(0.0, 0.0, ACTUATOR_BODY_MM + p.base.thickness_mm + 5.0)
    return Model(name, links, meshes, materials, sites, [], actuators, excludes, connects,
                 T_world_root=lift, timestep_s=sim.timestep_s, solver="Newton", metadata=md,
                 eq_solref=(max(sim.equality_timeconst_s, 2 * sim.timestep_s), 1.0))


def merged(name: str, parts: list[Model]) -> Model:
    """Several models side by side in one (each keeps its own root pose)."""
    out = Model(name, [], {}, {}, timestep_s=parts[0].timestep_s, solver=parts[0].solver, metadata={},
                eq_solref=parts[0].eq_solref, eq_solimp=parts[0].eq_solimp)
    for m in parts:
        out.links += m.links
        out.meshes.update(m.meshes)
        out.materials.update(m.materials)
        out.sites += m.sites
        out.actuators += m.actuators
        out.excludes += m.excludes
        out.connects += m.connects
    return out


def gripper_model(p: DeltaParams, name: str, meshes: dict, parts: dict) -> Model:
    """Two deltas facing each other along their axes, ``gripper.spacing_mm`` apart."""
    a = delta_model(p, name, "a_", np.eye(4), meshes, parts)
    T_b = frames.from_rotation(frames.rot_x(180.0), (0.0, 0.0, p.gripper.spacing_mm))
    b = delta_model(p, name, "b_", T_b, meshes, parts)
    out = merged(name, [a, b])
    out.T_world_root = a.T_world_root
    out.metadata = {"a": a.metadata, "b": b.metadata, "spacing_mm": p.gripper.spacing_mm}
    return out


def cartesian_model(p: DeltaParams, name: str, meshes: dict, parts: dict) -> Model:
    """Reduced model for fast learning: the platform moved directly by three position-
    controlled slides (x, y, z, base frame), limited to the workspace's widest disc and
    its height range. Same visuals and tip site as the full model."""
    from dashcad.kinematics.delta import widest_z, z_range
    full = delta_model(p, name, meshes=meshes, parts=parts)
    d = delta_of(p)
    pos0 = home_position(p)
    z0, z1 = z_range(d)
    _, radius = widest_z(d)
    tiny = physics.box_inertial((5, 5, 5), 1.0, (0, 0, 0))
    plat = full.link("platform")
    q0 = d.platform_point(0)
    T_move = frames.translation(*q0)  # platform link frame sits at leg 0's hinge; move to the centre
    ranges = {"x": (-radius, radius), "y": (-radius, radius), "z": (z0 - pos0[2], z1 - pos0[2])}
    links = [Link("base", None, np.eye(4), None, full.links[0].inertial, full.links[0].visuals, None)]
    parent, T0 = "base", frames.translation(*pos0)
    for axis, vec in zip("xyz", np.eye(3), strict=True):
        last = axis == "z"
        visuals = tuple(MeshRef(v.mesh, T_move @ v.T_link_mesh, v.material, v.part)
                        for v in plat.visuals) if last else ()
        links.append(Link(f"ee_{axis}", parent, T0, Joint(axis, "slide", tuple(vec), ranges[axis], "cartesian",
                                                          0.0, 0.0, 0.0, 0.0, "reduced Cartesian model"),
                          physics.moved(plat.inertial, T_move) if last else tiny, visuals,
                          "platform" if last else None, T_move @ plat.collision_T))
        parent, T0 = f"ee_{axis}", np.eye(4)
    sites = [Site(s.name, "ee_z", tuple(np.asarray(s.pos_mm) + q0)) for s in full.sites]
    force = 3 * p.actuator.max_force_n
    acts = [Actuator(axis, axis, "joint",
                     (mm_to_m(float(pos0[j] + ranges[axis][0])), mm_to_m(float(pos0[j] + ranges[axis][1]))),
                     p.sim.actuator_kp_n_m, p.sim.actuator_kv_ns_m, (-force, force), mm_to_m(float(pos0[j])))
            for j, axis in enumerate("xyz")]
    return Model(name, links, meshes, full.materials, sites, [], acts,
                 [("base", "ee_x"), ("base", "ee_y"), ("base", "ee_z"), ("ee_x", "ee_z")],
                 T_world_root=full.T_world_root, timestep_s=p.sim.timestep_s, solver="Newton",
                 metadata={"workspace": {"z_range_mm": [z0, z1], "disc_radius_mm": radius}})


def joint_values(p: DeltaParams, target_mm, prefix: str = "") -> dict[str, float]:
    """Joint values (deg, mm; relative to home) that put the platform at ``target_mm``,
    every loop closed: the delta's IK and leg angles mapped onto the model's joints."""
    from dashcad.kinematics.delta import ik as delta_ik
    d = delta_of(p)
    pos0 = home_position(p)
    h0, h = home_heights(p), delta_ik(d, target_mm)
    a0, a = leg_angles(d, pos0), leg_angles(d, target_mm)
    q = {}
    for i in range(3):
        dalpha, beta = math.degrees(a[i][0] - a0[i][0]), math.degrees(a[i][1])
        q[f"{prefix}act{i}"] = float(h[i] - h0[i])
        q[f"{prefix}u{i}"] = dalpha
        q[f"{prefix}nA{i}"] = q[f"{prefix}nB{i}"] = -beta
        q[f"{prefix}nt{i}"] = beta
    q[f"{prefix}u0t"] = -math.degrees(a[0][0] - a0[0][0])
    return q


def named_target(p: DeltaParams, pose: str) -> np.ndarray:
    """home; reach (70 % out on the widest disc, toward actuator 0); low / high (on the axis)."""
    from dashcad.kinematics.delta import widest_z, z_range
    d = delta_of(p)
    z0, z1 = z_range(d)
    z, r = widest_z(d)
    return {"home": home_position(p), "reach": np.array([0.0, 0.7 * r, z]),
            "side": np.array([0.7 * r, 0.0, z]), "low": np.array([0.0, 0.0, z0 + 0.1 * (z1 - z0)]),
            "high": np.array([0.0, 0.0, z1 - 0.1 * (z1 - z0)])}[pose]


DELTA_POSES = ("home", "reach", "side", "low", "high")
