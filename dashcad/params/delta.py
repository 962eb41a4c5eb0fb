"""Schema of the compliant delta (``family: delta``) and of parallelogram coupon studies
(``family: coupon_study``), thesis chapters 3 and 4.

Delta base frame (mm): origin at the centre of the actuator triangle at carriage height 0;
z up along the actuators; actuator i stands at angle 90 + 120 i degrees (actuator 0 on +y).
The platform is above the carriages (z > h): no actuator passes the end-effector.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from dashcad.params.common import Material, Printer, PrintSettings
from dashcad.params.schema import Ctx, fld


class TipShape(str, enum.Enum):
    PLANAR = "planar"
    SPHERICAL = "spherical"


@dataclass(frozen=True)
class DeltaKinematics:
    leg_length_mm: float = fld(unit="mm", gt=0, max=500, doc="L: side-hinge axis to side-hinge axis")
    actuator_spacing_mm: float = fld(unit="mm", gt=0, max=500, doc="s_b: distance between actuators")
    platform_spacing_mm: float = fld(unit="mm", gt=0, max=500, doc="s_p: distance between leg attachments")
    joint_offset_mm: float = fld(unit="mm", min=0, max=50, doc="k: offset between the two axes of a U-joint")


@dataclass(frozen=True)
class LinearActuator:
    model: str = fld()
    stroke_mm: float = fld(unit="mm", gt=0)
    usable_mm: float = fld(unit="mm", gt=0, doc="travel used, so no actuator passes the platform")
    max_force_n: float = fld(unit="N", gt=0)
    body_mm: tuple[float, float] = fld(unit="mm", doc="body cross-section (radial, tangential)")
    rod_diameter_mm: float = fld(unit="mm", gt=0)
    moving_mass_g: float = fld(unit="g", gt=0)


@dataclass(frozen=True)
class Leg:
    beam_thickness_mm: float = fld(unit="mm", gt=0, max=20)
    beam_spacing_mm: float = fld(unit="mm", gt=0, max=60, doc="centre to centre")
    beam_depth_mm: float = fld(unit="mm", gt=0, max=30)
    hinge_thickness_mm: float = fld(unit="mm", gt=0, max=10)
    hinge_length_mm: float = fld(unit="mm", gt=0, max=20)
    side_hinge_thickness_mm: float = fld(unit="mm", gt=0, max=10)
    tail_margin_mm: float = fld(unit="mm", gt=0, max=20, doc="tail bar beyond the outer beam faces")
    tab_length_mm: float = fld(unit="mm", gt=0, max=50, doc="carriage-end tab")
    max_shear_deg: float = fld(unit="deg", gt=0, max=90, doc="largest parallelogram shear the hinges allow")


@dataclass(frozen=True)
class Platform:
    margin_mm: float = fld(unit="mm", gt=0, max=50, doc="triangle beyond the leg attachments")
    boss_diameter_mm: float = fld(unit="mm", gt=0, max=60)
    screw_mm: float = fld(unit="mm", gt=0, max=10)


@dataclass(frozen=True)
class DeltaFingertip:
    shape: TipShape = fld()
    material: str = fld(doc="key into materials")
    infill: float = fld(min=0, max=1, doc="thesis §4.3.3: 10 %")
    pad_mm: tuple[float, float] = fld(unit="mm", doc="planar: pad width x height")
    thickness_mm: float = fld(unit="mm", gt=0, max=30)
    foam_recess_mm: float = fld(unit="mm", min=0, max=10, doc="planar: pocket for the foam pad")
    sphere_diameter_mm: float = fld(unit="mm", gt=0, max=80)
    stem_length_mm: float = fld(unit="mm", gt=0, max=80)


@dataclass(frozen=True)
class CarriageMount:
    length_mm: float = fld(unit="mm", gt=0, max=80)
    wall_mm: float = fld(unit="mm", gt=0, max=20)
    screw_mm: float = fld(unit="mm", gt=0, max=10)
    clearance_mm: float = fld(unit="mm", min=0, max=2)


@dataclass(frozen=True)
class BasePlate:
    thickness_mm: float = fld(unit="mm", gt=0, max=40)
    margin_mm: float = fld(unit="mm", gt=0, max=60)
    clearance_mm: float = fld(unit="mm", min=0, max=2)
    screw_mm: float = fld(unit="mm", gt=0, max=10)


@dataclass(frozen=True)
class Gripper:
    deltas: int = fld(min=1, max=2, doc="1: one delta; 2: the thesis's two-delta gripper")
    spacing_mm: float = fld(unit="mm", gt=0, max=500, doc="between the two deltas' axes")


@dataclass(frozen=True)
class DeltaSim:
    timestep_s: float = fld(unit="s", gt=0, max=0.01)
    actuator_kp_n_m: float = fld(unit="N/m", gt=0)
    actuator_kv_ns_m: float = fld(unit="N*s/m", min=0)
    damping_ratio: float = fld(min=0, max=5)
    hinge_damping_nms: float = fld(unit="N*m*s/rad", min=0)
    equality_timeconst_s: float = fld(unit="s", gt=0, max=0.1)


@dataclass(frozen=True)
class DeltaReference:
    beam_length_mm: float | None = fld(None, unit="mm", doc="thesis §4.3.2: beams 37 long")
    leg_length_measured_mm: float | None = fld(None, unit="mm")
    k_study_mean_deviation_mm: float | None = fld(None, unit="mm", doc="thesis §4.4.1 at k = 5")
    rigid_model_error_mm: float | None = fld(None, unit="mm", doc="thesis §4.4.2, before learning")
    learned_model_error_mm: float | None = fld(None, unit="mm", doc="thesis §4.4.2, after learning")


@dataclass(frozen=True)
class DeltaParams:
    family: str = fld()
    description: str = fld()
    material: str = fld(doc="key into materials: legs and platform (the compliant print)")
    mount_material: str = fld(doc="key into materials: carriage mounts and base plate")
    kinematics: DeltaKinematics = fld()
    actuator: LinearActuator = fld()
    leg: Leg = fld()
    platform: Platform = fld()
    fingertip: DeltaFingertip = fld()
    carriage: CarriageMount = fld()
    base: BasePlate = fld()
    gripper: Gripper = fld()
    materials: dict[str, Material] = fld()
    print: PrintSettings = fld()
    printers: dict[str, Printer] = fld()
    sim: DeltaSim = fld()
    reference: DeltaReference = fld()

    @property
    def printer(self) -> Printer:
        return self.printers[self.print.printer]


@dataclass(frozen=True)
class CouponSpec:
    beam_length_mm: float = fld(unit="mm", gt=0, max=200)
    beam_depth_mm: float = fld(unit="mm", gt=0, max=30)
    hinge_length_mm: float = fld(unit="mm", gt=0, max=20)
    beam_spacing_mm: float = fld(unit="mm", gt=0, max=80, doc="centre to centre")
    tail_length_mm: float = fld(unit="mm", gt=0, max=40)
    tab_length_mm: float = fld(unit="mm", gt=0, max=60)
    hole_mm: float = fld(unit="mm", gt=0, max=10, doc="mounting holes for the rig")


@dataclass(frozen=True)
class Sweep:
    beam_thickness_mm: list[float] = fld(unit="mm")
    hinge_thickness_mm: list[float] = fld(unit="mm")
    material: list[str] = fld()


@dataclass(frozen=True)
class CouponStudy:
    family: str = fld()
    description: str = fld()
    coupon: CouponSpec = fld()
    sweep: Sweep = fld()
    materials: dict[str, Material] = fld()
    print: PrintSettings = fld()
    printers: dict[str, Printer] = fld()

    @property
    def printer(self) -> Printer:
        return self.printers[self.print.printer]


def _common(p, ctx: Ctx, materials: list[tuple[tuple, str]]) -> None:
    for path, name in materials:
        if name not in p.materials:
            ctx.problem(path, name, "must name one of the materials", f"use one of: {', '.join(p.materials)}")
    if p.print.printer not in p.printers:
        ctx.problem(("print", "printer"), p.print.printer, "must name one of the printers",
                    f"use one of: {', '.join(p.printers)}")


def _hinge_printable(ctx: Ctx, p, path: tuple, t: float) -> None:
    if p.print.printer in p.printers and t < p.printer.min_line_mm:
        ctx.problem(path, t, f"a living hinge thinner than the printer's narrowest line "
                             f"({p.printer.min_line_mm} mm) cannot be printed",
                    f"use at least {p.printer.min_line_mm} mm or a printer/nozzle with a finer line")


def check_delta(p: DeltaParams, ctx: Ctx) -> None:
    _common(p, ctx, [(("material",), p.material), (("mount_material",), p.mount_material),
                     (("fingertip", "material"), p.fingertip.material)])
    k, L = p.kinematics.joint_offset_mm, p.kinematics.leg_length_mm
    lg = p.leg
    if L - 2 * k - lg.hinge_length_mm < 2 * lg.hinge_length_mm:
        ctx.problem(("kinematics", "joint_offset_mm"), k,
                    f"the beams must keep a rigid length between their hinges (L - 2k - hinge = "
                    f"{L - 2 * k - lg.hinge_length_mm:.2f} mm)", "reduce k or lengthen the legs")
    if k - lg.hinge_length_mm < 1.0 and k > 0:
        ctx.problem(("kinematics", "joint_offset_mm"), k,
                    f"the tail between a side hinge and the beam hinges needs k > hinge length + 1 mm "
                    f"({lg.hinge_length_mm + 1.0} mm)", "increase k or shorten the hinges")
    if k == 0:
        ctx.problem(("kinematics", "joint_offset_mm"), k, "a printed leg needs an offset between its two hinge "
                    "axes (k = 0 is the ideal delta; use 'dashcad delta ... --k 0' to study it)",
                    "use the measured k (5 mm in the thesis)")
    if lg.beam_spacing_mm - lg.beam_thickness_mm < 2 * p.print.nozzle_mm:
        ctx.problem(("leg", "beam_spacing_mm"), lg.beam_spacing_mm, "the two beams must not touch",
                    f"space them more than {lg.beam_thickness_mm + 2 * p.print.nozzle_mm:.2f} mm apart")
    if lg.hinge_thickness_mm >= lg.beam_thickness_mm:
        ctx.problem(("leg", "hinge_thickness_mm"), lg.hinge_thickness_mm,
                    "a living hinge is a local thinning: thinner than the beam", "thin the hinge or thicken the beam")
    if lg.side_hinge_thickness_mm >= lg.beam_depth_mm:
        ctx.problem(("leg", "side_hinge_thickness_mm"), lg.side_hinge_thickness_mm,
                    "a side hinge is a local thinning of the tail: thinner than the beam depth", "thin it")
    _hinge_printable(ctx, p, ("leg", "hinge_thickness_mm"), lg.hinge_thickness_mm)
    _hinge_printable(ctx, p, ("leg", "side_hinge_thickness_mm"), lg.side_hinge_thickness_mm)
    a = p.actuator
    if a.usable_mm > a.stroke_mm:
        ctx.problem(("actuator", "usable_mm"), a.usable_mm, f"cannot exceed the stroke ({a.stroke_mm} mm)",
                    "reduce it")
    ks = p.kinematics
    import math
    rb, rp = ks.actuator_spacing_mm / math.sqrt(3), ks.platform_spacing_mm / math.sqrt(3)
    if abs(rb - rp) >= L:
        ctx.problem(("kinematics", "leg_length_mm"), L, "the legs must reach from the actuators to the platform",
                    f"use legs longer than {abs(rb - rp):.1f} mm")
    half_body = max(a.body_mm) / 2
    if ks.actuator_spacing_mm < 2 * half_body + 2 * p.base.clearance_mm + 2:
        ctx.problem(("kinematics", "actuator_spacing_mm"), ks.actuator_spacing_mm,
                    f"the actuator bodies ({a.body_mm[0]} x {a.body_mm[1]} mm) must fit side by side",
                    "space the actuators further apart or use smaller actuators")


def check_study(p: CouponStudy, ctx: Ctx) -> None:
    _common(p, ctx, [(("sweep", "material"), m) for m in p.sweep.material])
    for t in p.sweep.hinge_thickness_mm:
        _hinge_printable(ctx, p, ("sweep", "hinge_thickness_mm"), t)
        if t >= min(p.sweep.beam_thickness_mm):
            ctx.problem(("sweep", "hinge_thickness_mm"), t, "every hinge must be thinner than every beam",
                        "remove the value or thicken the beams")
    if p.coupon.beam_spacing_mm - max(p.sweep.beam_thickness_mm) < 2 * p.print.nozzle_mm:
        ctx.problem(("coupon", "beam_spacing_mm"), p.coupon.beam_spacing_mm, "the beams must not touch",
                    "space them further apart")
