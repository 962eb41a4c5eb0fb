"""Schema of the DASH hand family (``family: dash_hand``).

Frames (millimetres, degrees):

* palm frame: origin at the centre of the palm's bottom edge on its dorsal face (the
  crease below the palm); x toward the index finger, y along the palm toward the fingers,
  z out of the palmar face. The palm spans x in [-W/2, W/2], y in [0, H], z in [0, T].
* finger frame: origin at the centre of the finger base's bottom face; z along the finger
  toward the tip, y dorsal (the finger curls toward -y), x = y cross z.
Table 7.1's finger positions are the points where each finger's base meets its MCP
cylinder (the top of its palm socket), in the palm plane; orientations turn a finger about
the palm normal, positive counter-clockwise (a positive index angle points it toward the
middle finger).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from dashcad.families.hand import fingertips
from dashcad.params.common import Covers, Material, Printer, PrintSettings
from dashcad.params.schema import fld


class ThumbPlacement(str, enum.Enum):
    BOTTOM_CORNER = "bottom_corner"
    BOTTOM_CENTRE = "bottom_centre"


class DesignSpace(str, enum.Enum):
    TABLE_7_1 = "table_7_1"
    NONE = "none"


class Arm(str, enum.Enum):
    XARM6 = "xarm6"
    XARM7 = "xarm7"


FINGER_IDS = ("if", "mf", "rf")  # index (ff in Table 7.1), middle, ring
ALL_FINGERS = ("th", "if", "mf", "rf")


@dataclass(frozen=True)
class Palm:
    width_mm: float = fld(unit="mm", min=40, max=200)
    height_mm: float = fld(unit="mm", min=40, max=200)
    thickness_mm: float = fld(unit="mm", min=10, max=80)
    finger_plane_mm: float = fld(unit="mm", gt=0, max=80, doc="finger centre plane, from the dorsal face")
    socket_clearance_mm: float = fld(unit="mm", min=0, max=1)
    socket_wall_mm: float = fld(unit="mm", gt=0, max=10)
    bolt_hole_mm: float = fld(unit="mm", gt=0, max=8, doc="blind holes for the top-plate screws")
    bolt_depth_mm: float = fld(unit="mm", gt=0, max=40)


@dataclass(frozen=True)
class FingerMount:
    position_mm: tuple[float, float] = fld(unit="mm", min=-200, max=300, doc="(x, y) in the palm frame")
    orientation_deg: float = fld(unit="deg", min=-90, max=90)


@dataclass(frozen=True)
class Thumb:
    placement: ThumbPlacement = fld()
    inset_mm: float = fld(unit="mm", gt=0, max=100, doc="socket centre from the palm's bottom (and side) edge")
    angle_deg: float = fld(unit="deg", min=-60, max=60, doc="curl plane turned toward the ring finger")


@dataclass(frozen=True)
class Mcp:
    diameter_mm: float = fld(unit="mm", gt=0, max=40)
    height_mm: float = fld(unit="mm", gt=0, max=40)
    palmar_relief: bool = fld(doc="bevel the palmar edges of the faces either side of the cylinder, so the "
                                  "finger folds until the bevels meet (2 planes through the mcp_fwd axis)")


@dataclass(frozen=True)
class Crease:
    width_mm: float = fld(unit="mm", gt=0, max=60, doc="along the finger, at the palmar surface")
    depth_mm: float = fld(unit="mm", gt=0, max=60, doc="from the palmar surface toward the back")


@dataclass(frozen=True)
class Fingertip:
    shape: str = fld(choices=fingertips.names, doc="a shape in dashcad/families/hand/fingertips/")
    edge_mm: float = fld(unit="mm", gt=0, max=40, doc="wedge: end thickness; flat_pad: end rounding")
    thickness_mm: float = fld(unit="mm", gt=0, max=60)
    length_mm: float = fld(unit="mm", gt=0, max=80, doc="shaped zone at the end of the distal phalanx")


@dataclass(frozen=True)
class Tendons:
    channel_diameter_mm: float = fld(unit="mm", gt=0, max=6)
    lateral_offset_mm: float = fld(unit="mm", gt=0, max=30, doc="x of the abduction/adduction pair (+-)")
    flexion_offset_mm: float = fld(unit="mm", gt=0, max=30, doc="palmar distance of the MCP flexion channel")
    flexion_lateral_mm: float = fld(unit="mm", min=-30, max=30, doc="x of the MCP flexion channel")
    curl_offset_mm: float = fld(unit="mm", gt=0, max=30, doc="palmar distance of the curl channel")
    curl_lateral_mm: float = fld(unit="mm", min=-30, max=30, doc="x of the curl channel")
    lateral_anchor_mm: float = fld(unit="mm", gt=0, max=200, doc="anchor depth into the proximal phalanx")
    flexion_anchor_mm: float = fld(unit="mm", gt=0, max=200, doc="anchor depth into the proximal phalanx")
    curl_anchor_mm: float = fld(unit="mm", gt=0, max=200, doc="anchor depth into the distal phalanx")
    knot_diameter_mm: float = fld(unit="mm", gt=0, max=10, doc="counterbore on the back for the knot")
    knot_depth_mm: float = fld(unit="mm", gt=0, max=10)
    passage_clearance_mm: float = fld(unit="mm", min=0, max=2, doc="palm passages: channel + 2x this")


@dataclass(frozen=True)
class Finger:
    width_mm: float = fld(unit="mm", min=4, max=60)
    thickness_mm: float = fld(unit="mm", min=4, max=60)
    corner_radius_mm: float = fld(unit="mm", min=0, max=20)
    base_height_mm: float = fld(unit="mm", gt=0, max=40, doc="the base's length inside the palm socket")
    base_standoff_mm: float = fld(unit="mm", min=0, max=60,
                                  doc="the base's length standing above the socket rim, below the MCP")
    mcp: Mcp = fld()
    proximal_length_mm: float = fld(unit="mm", gt=0, max=200)
    middle_length_mm: float = fld(unit="mm", gt=0, max=200)
    distal_length_mm: float = fld(unit="mm", gt=0, max=200)
    pip_crease: Crease = fld()
    dip_crease: Crease = fld()
    crease_root_radius_mm: float = fld(unit="mm", min=0, max=5)
    fingertip: Fingertip = fld()
    tendons: Tendons = fld()


@dataclass(frozen=True)
class Motor:
    model: str = fld()
    size_mm: tuple[float, float, float] = fld(unit="mm", min=5, max=200, doc="width x height x depth")
    mass_g: float = fld(unit="g", gt=0, max=2000)
    stall_torque_nm: float = fld(unit="N*m", gt=0, max=100)
    no_load_speed_rpm: float = fld(unit="rpm", gt=0, max=100_000)
    horn_offset_mm: float = fld(unit="mm", gt=0, max=100, doc="horn axis below the motor's top face")
    reflected_inertia_kgm2: float = fld(unit="kg*m^2", gt=0, max=1, doc="rotor inertia x gear ratio^2, at the horn")
    position_p_gain: float = fld(gt=0, max=16_383, doc="control table Position P Gain, as the servo runs")
    p_gain_divisor: float = fld(gt=0, max=100_000, doc="KPP = Position P Gain / divisor (PWM per pulse of error)")
    pwm_limit: float = fld(gt=0, max=100_000, doc="control table PWM Limit: full duty")
    ticks_per_rev: int | None = fld(None, min=2, max=1_000_000,
                                    doc="position resolution (goal ticks per turn), datasheet")


@dataclass(frozen=True)
class Housing:
    wall_mm: float = fld(unit="mm", gt=0, max=20)
    clearance_mm: float = fld(unit="mm", min=0, max=2)
    floor_mm: float = fld(unit="mm", gt=0, max=20)
    chamber_depth_mm: float = fld(unit="mm", gt=0, max=60)
    pulley_space_mm: float = fld(unit="mm", gt=0, max=40)
    tendon_hole_mm: float = fld(unit="mm", gt=0, max=6)
    corner_boss_mm: float = fld(unit="mm", gt=0, max=30)
    bolt_tap_mm: float = fld(unit="mm", gt=0, max=8)
    bolt_depth_mm: float = fld(unit="mm", gt=0, max=40)


@dataclass(frozen=True)
class TopPlate:
    thickness_mm: float = fld(unit="mm", gt=0, max=30)
    bolt_clearance_mm: float = fld(unit="mm", gt=0, max=10)
    head_diameter_mm: float = fld(unit="mm", gt=0, max=20)
    head_depth_mm: float = fld(unit="mm", gt=0, max=20)


@dataclass(frozen=True)
class Pulley:
    core_diameter_mm: float = fld(unit="mm", gt=0, max=60)
    flange_diameter_mm: float = fld(unit="mm", gt=0, max=80)
    flange_mm: float = fld(unit="mm", gt=0, max=10)
    width_mm: float = fld(unit="mm", gt=0, max=40)
    bore_mm: float = fld(unit="mm", gt=0, max=20)
    horn_bolt_pcd_mm: float = fld(unit="mm", gt=0, max=40)
    horn_bolt_mm: float = fld(unit="mm", gt=0, max=6)
    tie_hole_mm: float = fld(unit="mm", gt=0, max=4)


@dataclass(frozen=True)
class ArmMount:
    arm: Arm = fld()
    thickness_mm: float = fld(unit="mm", gt=0, max=40)
    flange_pcd_mm: float = fld(unit="mm", gt=0, max=200)
    flange_bolt_mm: float = fld(unit="mm", gt=0, max=20)
    flange_head_mm: float = fld(unit="mm", gt=0, max=30)
    flange_head_depth_mm: float = fld(unit="mm", gt=0, max=30)
    pilot_diameter_mm: float = fld(unit="mm", gt=0, max=200)
    pilot_depth_mm: float = fld(unit="mm", gt=0, max=20)
    motor_screw_mm: float = fld(unit="mm", gt=0, max=6)


@dataclass(frozen=True)
class Rigid:
    motor: Motor = fld()
    housing: Housing = fld()
    top_plate: TopPlate = fld()
    pulley: Pulley = fld()
    arm_mount: ArmMount = fld()


class CalibrationModel(str, enum.Enum):
    THESIS = "thesis"  # eq. 5.1, 5.2
    RICH = "rich"  # eq. 5.2 plus the MCP terms on motor 2 (w7, w8): the curl tendon crosses the MCP


@dataclass(frozen=True)
class FingerWeights:
    """One finger's weights of a per-finger fit (same meaning as the calibration block's)."""

    w1: float = fld(min=-10, max=10)
    w2: float = fld(min=-10, max=10)
    w3: float = fld(min=-10, max=10)
    w4: float = fld(min=-10, max=10)
    w5: float = fld(min=-10, max=10)
    w6: float = fld(min=-10, max=10)
    b1: float = fld(min=-10, max=10)
    b2: float = fld(min=-10, max=10)
    b3: float = fld(min=-10, max=10)
    b4: float = fld(min=-10, max=10)
    w7: float = fld(0.0, min=-10, max=10)
    w8: float = fld(0.0, min=-10, max=10)


@dataclass(frozen=True)
class Calibration:
    """Table 5.1: normalised joint angles -> normalised motor angles (Eq. 5.1, 5.2); a
    block written by ``dashcad calibrate fit --write`` adds the rich model's w7, w8 and
    its provenance."""

    w1: float = fld(min=-10, max=10)
    w2: float = fld(min=-10, max=10)
    w3: float = fld(min=-10, max=10)
    w4: float = fld(min=-10, max=10)
    w5: float = fld(min=-10, max=10)
    w6: float = fld(min=-10, max=10)
    b1: float = fld(min=-10, max=10)
    b2: float = fld(min=-10, max=10)
    b3: float = fld(min=-10, max=10)
    b4: float = fld(min=-10, max=10)
    source: str = fld(doc="where the weights come from")
    w7: float = fld(0.0, min=-10, max=10, doc="rich model: mcp_side on motor 2")
    w8: float = fld(0.0, min=-10, max=10, doc="rich model: mcp_fwd on motor 2")
    fingers: dict[str, FingerWeights] | None = fld(None, doc="per-finger weights; other fingers use the block's")
    model: CalibrationModel | None = fld(None, doc="the fitted model (fitted blocks only)")
    per_finger: bool = fld(False, doc="fitted per finger (then the block's own weights are the pooled fit)")
    data_sha256: str | None = fld(None, doc="sha256 of the data file the weights were fitted to")
    data_file: str | None = fld(None, doc="the data file's name, as given")
    rows: int | None = fld(None, min=1, max=100_000_000, doc="data rows fitted")
    units: str | None = fld(None, doc="units of the data as read (norm, deg, rad, ticks)")
    b34: float | None = fld(None, min=-20, max=20, doc="fitted b3 + b4: the data determine only the sum")
    r2: tuple[float, float, float] | None = fld(None, min=-1e6, max=1, doc="R^2 of motors 0, 1, 2 over all rows")
    rmse: tuple[float, float, float] | None = fld(None, min=0, max=1e6,
                                                  doc="rms residual of motors 0, 1, 2 (normalised)")


@dataclass(frozen=True)
class TeleopJoint:
    scale: float = fld(min=-10, max=10, doc="glove angle multiplier (> 1 exaggerates the motion)")
    offset_deg: float = fld(unit="deg", min=-90, max=90, doc="added after scaling")


@dataclass(frozen=True)
class TeleopFinger:
    """One finger's own mapping (joints not given use the hand's)."""

    mcp_side: TeleopJoint | None = fld(None)
    mcp_fwd: TeleopJoint | None = fld(None)
    pip: TeleopJoint | None = fld(None)
    dip: TeleopJoint | None = fld(None)


@dataclass(frozen=True)
class Teleop:
    """Glove -> hand joint targets, before the calibration model: q = scale * glove +
    offset_deg, per joint, clamped to the hand's joint range."""

    mcp_side: TeleopJoint = fld()
    mcp_fwd: TeleopJoint = fld()
    pip: TeleopJoint = fld()
    dip: TeleopJoint = fld()
    fingers: dict[str, TeleopFinger] = fld({}, doc="per-finger overrides, e.g. the thumb")


@dataclass(frozen=True)
class DriveFinger:
    zero_tick: tuple[float, float, float] | None = fld(None, min=-2**31, max=2**31 - 1,
                                                      doc="motors 0, 1, 2 of this finger")
    direction: tuple[int, int, int] | None = fld(None, min=-1, max=1)


@dataclass(frozen=True)
class Drive:
    """How the servos are commanded (position mode): goal tick = zero_tick + direction *
    motor angle * ticks_per_rev / (2 pi), the motor angle measured from normalised 0."""

    zero_tick: tuple[float, float, float] = fld(min=-2**31, max=2**31 - 1,
                                                doc="goal position at normalised motor angle 0, motors 0, 1, 2")
    direction: tuple[int, int, int] = fld(min=-1, max=1,
                                          doc="+1 where the tick count grows as the motor reels its tendon in")
    tick_limits: tuple[int, int] = fld(min=-2**31, max=2**31 - 1, doc="goal positions the servos accept")
    fingers: dict[str, DriveFinger] = fld({}, doc="per-finger zero ticks and directions (as assembled)")


@dataclass(frozen=True)
class Coacd:
    threshold: float = fld(gt=0, max=1)
    mcts_iterations: int = fld(min=1, max=1000)
    mcts_max_depth: int = fld(min=1, max=10)
    mcts_nodes: int = fld(min=1, max=100)
    preprocess_resolution: int = fld(min=10, max=200)
    resolution: int = fld(min=100, max=20000)
    seed: int = fld(min=0, max=2**31 - 1)
    max_hulls: int = fld(min=1, max=64, doc="hull budget per link, enforced by merging")
    timeout_s: float = fld(unit="s", gt=0, max=3600)


@dataclass(frozen=True)
class Sim:
    timestep_s: float = fld(unit="s", gt=0, max=0.01)
    damping_ratio: float = fld(min=0, max=5, doc="joint damping as a fraction of critical, with the joint's inertia")
    armature_kgm2: float = fld(unit="kg*m^2", min=0, max=1)
    actuator_kv_nms: float = fld(unit="N*m*s/rad", min=0, max=100, doc="servo damping beyond the motor's back-EMF")
    cable_rest_slack_mm: float = fld(unit="mm", min=0, max=50,
                                     doc="slack of the flexion and curl cables at the motors' rest command")
    cable_timeconst_s: float = fld(unit="s", gt=0, max=1, doc="a taut cable's stiffness (limit time constant)")
    limit_timeconst_s: float = fld(unit="s", gt=0, max=1, doc="joint limits' stiffness (limit time constant)")
    tendon_friction_n: float = fld(unit="N", min=0, max=100, doc="dry friction of a cable in its channels")
    mcp_side_at: float = fld(gt=0, max=1, doc="mcp_side axis, fraction of the cylinder height")
    mcp_fwd_at: float = fld(gt=0, max=1, doc="mcp_fwd axis, fraction of the cylinder height")
    extension_deg: float = fld(unit="deg", min=0, max=45, doc="crease hyper-extension allowed")
    coacd: Coacd = fld()
    covers: Covers = fld()


@dataclass(frozen=True)
class Reference:
    """Published figures that are results, not inputs; metrics and diff compare to them."""

    finger_length_mm: float | None = fld(None, unit="mm", gt=0, max=1000)
    finger_strength_n: float | None = fld(None, unit="N", gt=0, max=10_000)
    hand_length_mm: float | None = fld(None, unit="mm", gt=0, max=2000)
    hand_index: float | None = fld(None, gt=0, max=1000)
    palm_width_mm: float | None = fld(None, unit="mm", gt=0, max=1000)
    iteration_print_hours: float | None = fld(None, unit="h", gt=0, max=10_000,
                                              doc="printing time of that iteration (§5.4)")
    sim_auc: dict[str, float] | None = fld(None, min=0, max=1,
                                           doc="simulation AUC per object at scale 1x (Table 7.4, eq. 7.2)")


@dataclass(frozen=True)
class HandParams:
    family: str = fld()
    description: str = fld()
    design_space: DesignSpace = fld()
    palm: Palm = fld()
    fingers: dict[str, FingerMount] = fld()
    thumb: Thumb = fld()
    finger: Finger = fld()
    rigid: Rigid = fld()
    soft_material: str = fld(doc="key into materials: fingers and palm")
    rigid_material: str = fld(doc="key into materials: plate, housing, mount, pulleys")
    materials: dict[str, Material] = fld()
    print: PrintSettings = fld()
    printers: dict[str, Printer] = fld()
    sim: Sim = fld()
    reference: Reference = fld()
    calibration: Calibration | None = fld(None)
    teleop: Teleop | None = fld(None, doc="glove -> joint targets (teleoperation)")
    drive: Drive | None = fld(None, doc="servo goal positions from motor angles")

    @property
    def soft(self) -> Material:
        return self.materials[self.soft_material]

    @property
    def rigid_mat(self) -> Material:
        return self.materials[self.rigid_material]

    @property
    def printer(self) -> Printer:
        return self.printers[self.print.printer]
