# DASH hand template: every value the thesis does not give, as a documented default.
# Versions in params/ extend this file (v1 directly, later ones through the previous
# version) and override what the thesis states. Lengths in mm, angles in degrees,
# masses in g; every key names its unit.
#
# ASSUMPTION marks a value that is a design choice of this template, not a thesis fact.
schema_version: 1
family: dash_hand
description: DASH hand template (assumptions only)
design_space: table_7_1        # check Table 7.1's bounds; 'none' for designs outside them

palm:
  width_mm: 84                 # overridden by every version
  height_mm: 84
  thickness_mm: 36             # ASSUMPTION: room for finger sockets, the thumb socket and passages behind it
  finger_plane_mm: 10.5        # ASSUMPTION: finger centre plane from the back of the palm
  socket_clearance_mm: 0.2     # ASSUMPTION: press fit of a finger base into its socket
  socket_wall_mm: 2.0          # ASSUMPTION
  bolt_hole_mm: 2.6            # ASSUMPTION: M3 self-tapping into TPE, from the top plate
  bolt_depth_mm: 10            # ASSUMPTION

fingers:                       # Table 7.1 "ff" is "if" here; positions are (x, y) in the palm frame
  if: {position_mm: [28, 84], orientation_deg: 0}
  mf: {position_mm: [0, 84], orientation_deg: 0}
  rf: {position_mm: [-28, 84], orientation_deg: 0}

thumb:
  placement: bottom_corner     # bottom_corner (v1-v5) or bottom_centre (v6, v7)
  inset_mm: 20                 # ASSUMPTION: socket centre from the bottom (and side) edge. 20 (was 16) is the least
                               # whole mm at which the thumb tip reaches the tip it opposes (the pinch pose, found by
                               # the model) on v3-v7: at 16 v6/v7's thumb stops 1.4 mm short of the middle tip, at 18
                               # v4's 2.2 mm short of the index; v1/v2's thumb, turned 45 deg, reached no tip (all
                               # measured with the 16 mm finger and 53 deg MCP; with today's folding fingers v1's
                               # thumb reaches the middle tip and v2's the index too)
  angle_deg: 0

finger:                        # the four fingers (thumb included) are identical
  width_mm: 18                 # ASSUMPTION: Table 7.1 varies it but gives no values
  thickness_mm: 13.5           # ASSUMPTION: must exceed every fingertip thickness of Table 5.3 (13.22, v1/v2).
                               # 13.5 (was 16): a crease closes at 2 atan(w / (d + T)), so a thinner finger curls
                               # further for the same slot, which the fist (fingertips onto the palm) needs
  corner_radius_mm: 2.5        # ASSUMPTION
  base_height_mm: 10           # ASSUMPTION: the base that plugs into the palm socket
  base_standoff_mm: 15         # ASSUMPTION: the base stands this far above the socket rim, below the MCP. Set
                               # from Table 9.1 (crease below the palm to the middle fingertip): v2-v5 208 and
                               # v6/v7 204 mm need 16 and 14 mm over the finger's position, MCP height and
                               # phalanges; 15 puts every one of them within 1 mm (0.5 %). v1's Table 9.1 length
                               # (186) is shorter than its own palm height plus finger length (94 + 6 + 90 of
                               # Table 5.3, 190 mm, with no base at all): its tables disagree, see the README
  mcp:
    diameter_mm: 8
    height_mm: 8
    palmar_relief: true        # ASSUMPTION: the thesis's MCP tendon folds the finger "towards the palm" and the
                               # curl tendon curls it "completely into itself"; with square faces the base and
                               # the proximal meet at 2 atan(h / T) = 53 deg, which leaves curled fingertips
                               # 40 mm in front of the palm. Bevelled on planes through the mcp_fwd axis from
                               # the cylinder's palmar surface, the faces meet at atan(s1 / r) + atan(s2 / r)
                               # (s1, s2: the axis's distances to the two faces; r: the cylinder's radius):
                               # 87 deg for 8x8 (v5-v7), 75 for v4's 10 mm cylinder, 102 for v2/v3's 6 mm
                               # one. Table 5.3's MCP dimensions so decide the fold, as the thesis says
                               # (v4's stiff, thick MCP folds least). Extension keeps the square faces' limit.
  proximal_length_mm: 45
  middle_length_mm: 20
  distal_length_mm: 35
  pip_crease:
    width_mm: 17.0             # ASSUMPTION: the thesis gives only the DIP crease width. 17 (was 12) closes at
                               # 75 deg: with the MCP's 87 and the DIP's 61 (v5-v7) the curled fingertips reach
                               # the palm face (the fist; 16 leaves them 2.5 mm short). It needs a middle
                               # phalanx longer than 17 mm (v6/v7: 18)
    depth_mm: 8.5              # ASSUMPTION: leaves a 5 mm hinge web in a 13.5 mm finger
  dip_crease:
    width_mm: 10.3
    depth_mm: 8.5              # ASSUMPTION: as the PIP's
  crease_root_radius_mm: 1.0   # ASSUMPTION: rounded slot root against tearing
  fingertip:
    shape: round               # round | wedge | flat_pad
    edge_mm: 3.5
    thickness_mm: 13.2
    length_mm: 16              # ASSUMPTION: shaped zone at the end of the distal phalanx
  tendons:
    channel_diameter_mm: 1.5   # ASSUMPTION: for ~0.8 mm braided line
    lateral_offset_mm: 6.5     # ASSUMPTION: abduction/adduction pair at x = +-6.5
    flexion_offset_mm: 4.0     # ASSUMPTION: MCP flexion channel, palmar distance (v3 moves it out)
    flexion_lateral_mm: -3.0   # ASSUMPTION
    curl_offset_mm: 4.8        # ASSUMPTION: curl channel, palmar distance (1.2 mm of wall to the palmar face)
    curl_lateral_mm: 2.5       # ASSUMPTION
    lateral_anchor_mm: 6.0     # ASSUMPTION: anchors staggered so knot pockets do not merge
    flexion_anchor_mm: 12.0    # ASSUMPTION
    curl_anchor_mm: 10.0       # ASSUMPTION: past the DIP crease, before the fingertip zone
    knot_diameter_mm: 4.0      # ASSUMPTION: counterbore on the back of the finger
    knot_depth_mm: 2.0         # ASSUMPTION
    passage_clearance_mm: 0.25 # ASSUMPTION: palm passages are 0.5 mm wider than the channels

rigid:
  motor:                       # Dynamixel XC330-M288-T (thesis §5.3.2, §7.3); 20 x 34 x 26 from the issue
    model: XC330-M288-T
    size_mm: [20, 34, 26]      # width x height x depth
    mass_g: 23                 # ASSUMPTION: ROBOTIS e-Manual XC330-M288-T specifications: 23 g
    stall_torque_nm: 0.93      # ASSUMPTION: ROBOTIS e-Manual XC330-M288-T: 0.93 N m at 5.0 V (recommended), 1.80 A
    no_load_speed_rpm: 81      # ASSUMPTION: ROBOTIS e-Manual XC330-M288-T: 81 rev/min at 5.0 V (103 was the
                               # XL330-M288's figure)
    horn_offset_mm: 8          # ASSUMPTION: horn axis below the motor's top face
    reflected_inertia_kgm2: 8.0e-4  # ASSUMPTION: the datasheet gives none. Gear ratio 288.35 (e-Manual) squared
                               # times ~0.1 g cm^2, the rotor inertia of coreless DC motors of this size
    position_p_gain: 1100      # ASSUMPTION: e-Manual XC330-M288-T control table, Position P Gain (84) initial value
    p_gain_divisor: 128        # ASSUMPTION: e-Manual X-series position loop: KPP = KPP(TBL) / 128, the PWM output
                               # per pulse of position error. With 4096 pulses/rev and the PWM Limit (36) as full
                               # duty at stall, the servo is a spring of 1100/128 * 4096/(2 pi) / 885 * 0.93
                               # = 5.9 N m/rad that saturates at the stall torque 9 deg from its goal
    pwm_limit: 885             # ASSUMPTION: e-Manual control table, PWM Limit (36) initial value (100 % duty)
    ticks_per_rev: 4096        # XC330-M288-T datasheet: 4096 pulses per revolution (0.088 deg)
  housing:
    wall_mm: 2.5               # ASSUMPTION
    clearance_mm: 0.2          # ASSUMPTION
    floor_mm: 3.0              # ASSUMPTION: between the routing chamber and the pockets
    chamber_depth_mm: 10       # ASSUMPTION: open chamber where tendons converge onto pulleys
    pulley_space_mm: 7         # ASSUMPTION: room for the pulley in front of the horn
    tendon_hole_mm: 2.5        # ASSUMPTION
    corner_boss_mm: 9          # ASSUMPTION: bolt ears
    bolt_tap_mm: 2.5           # ASSUMPTION: M3 tapping
    bolt_depth_mm: 10          # ASSUMPTION
  top_plate:
    thickness_mm: 6            # ASSUMPTION
    bolt_clearance_mm: 3.4     # ASSUMPTION: M3 clearance
    head_diameter_mm: 6.0      # ASSUMPTION: M3 socket head counterbore
    head_depth_mm: 3.2         # ASSUMPTION
  pulley:
    core_diameter_mm: 12       # ASSUMPTION: sets the motor-angle per tendon-length ratio
    flange_diameter_mm: 18     # ASSUMPTION
    flange_mm: 1.2             # ASSUMPTION
    width_mm: 6                # ASSUMPTION
    bore_mm: 3.2               # ASSUMPTION
    horn_bolt_pcd_mm: 8        # ASSUMPTION: horn screw circle
    horn_bolt_mm: 2.2          # ASSUMPTION: M2 clearance
    tie_hole_mm: 1.2           # ASSUMPTION
  arm_mount:
    arm: xarm6                 # xarm6 (v1-v5) or xarm7 (v6, v7)
    thickness_mm: 10           # ASSUMPTION
    flange_pcd_mm: 50          # ASSUMPTION: xArm tool flange, 4 x M6 on a 50 mm circle
    flange_bolt_mm: 6.6        # ASSUMPTION: M6 clearance
    flange_head_mm: 11         # ASSUMPTION: M6 socket head counterbore
    flange_head_depth_mm: 6.5  # ASSUMPTION
    pilot_diameter_mm: 31.5    # ASSUMPTION: centring recess for the flange
    pilot_depth_mm: 2          # ASSUMPTION
    motor_screw_mm: 2.2        # ASSUMPTION: M2 clearance under each motor

soft_material: ninjaflex_edge_83a   # fingers and palm (thesis §5.3.2)
rigid_material: pla                 # plate, housing, mount, pulleys (thesis §5.3.2)
materials:
  ninjaflex_edge_83a:
    name: NinjaFlex Edge 83A
    density_g_cm3: 1.19        # ASSUMPTION: manufacturer's data for NinjaFlex TPE
    modulus_mpa: 10            # ASSUMPTION: order of the manufacturer's tensile modulus; thesis gives none
    flow_mm3_s: 0.9            # ASSUMPTION: calibrated so v5's four fingers print in ~24 h (§5.4.5)
    color: [0.92, 0.91, 0.86, 1.0]
  pla:
    name: PLA
    density_g_cm3: 1.24        # ASSUMPTION: typical PLA
    modulus_mpa: 2346.5        # overridden in params/v1.yaml from the thesis (§4.3)
    flow_mm3_s: 8.0            # ASSUMPTION: typical bowden printer at 0.2 mm layers
    color: [0.28, 0.29, 0.32, 1.0]

print:
  printer: ender3_s1_plus      # §5.3.2 (v1-v5)
  nozzle_mm: 0.4               # ASSUMPTION
  layer_height_mm: 0.2         # ASSUMPTION
  line_width_mm: 0.45          # ASSUMPTION
  perimeters: 3                # ASSUMPTION
  infill: 0.25                 # ASSUMPTION: the thesis notes more infill stiffens the fingers
  layer_time_s: 3              # ASSUMPTION: per-layer overhead (travel, retraction)
  travel_overhead: 1.25        # ASSUMPTION
  part_spacing_mm: 8           # ASSUMPTION: gap between parts on a 3MF plate
  bed_margin_mm: 5             # ASSUMPTION: parts keep 5 mm from the bed's edge (room for the 3 mm skirt)
printers:
  ender3_s1_plus: {name: Creality Ender-3 S1 Plus, build_volume_mm: [300, 300, 300], min_line_mm: 0.3}
  flashforge_creator_pro_2: {name: FlashForge Creator Pro 2, build_volume_mm: [200, 148, 150], min_line_mm: 0.3}
  ultimaker_s5: {name: Ultimaker S5, build_volume_mm: [330, 240, 300], min_line_mm: 0.3}

sim:
  timestep_s: 0.001            # ASSUMPTION
  damping_ratio: 1.0           # ASSUMPTION: soft-material hysteresis, lumped as viscous damping c = 2 z sqrt(k J),
                               # J the links a joint carries: critical, so a released finger springs back to rest
                               # without swinging past it (at 0.7 the PIP swung 1.4 deg past rest as the MCP
                               # stopped); the thesis gives no figure
  armature_kgm2: 1.0e-6        # ASSUMPTION: floor of every finger joint (the motors' inertia is on their rotors)
  actuator_kv_nms: 0.0         # ASSUMPTION: no servo damping beyond the motor's back-EMF (stall torque / no-load
                               # speed on the rotor, which also caps its speed at the no-load speed)
  cable_rest_slack_mm: 3.0     # ASSUMPTION: at their rest command the flexion and curl cables hang 3 mm slack, so
                               # the lateral pair can swing a finger through its side range (the cables sit up to
                               # 3 mm off the finger's centre: 3 mm x 0.84 rad = 2.5 mm) without pulling them
  cable_timeconst_s: 0.002     # ASSUMPTION: braided line barely stretches: a taut cable is as stiff as the
                               # timestep allows (MuJoCo limit time constant, >= 2 timesteps)
  limit_timeconst_s: 0.002     # ASSUMPTION: a joint stops hard where its crease (or MCP) faces meet: as stiff as
                               # the timestep allows, so a stalled motor presses a joint < 1 deg past its limit
  tendon_friction_n: 0.0       # ASSUMPTION: none. MuJoCo's tendon friction also acts on a slack cable, which
                               # would hold a released finger; the channels are smooth printed bores
  mcp_side_at: 0.333           # ASSUMPTION: the two MCP axes at 1/3 and 2/3 of the cylinder height
  mcp_fwd_at: 0.667
  extension_deg: 5             # ASSUMPTION: creases hyper-extend at most this much
  coacd:                       # measured trade-off, see README "Collision meshes"
    threshold: 0.1
    mcts_iterations: 60
    mcts_max_depth: 2
    mcts_nodes: 10
    preprocess_resolution: 50
    resolution: 2000
    seed: 0
    max_hulls: 8
    timeout_s: 120
  covers:                      # collision from construction, see README "Collision meshes"
    max_pieces: 12             # ASSUMPTION (was 8, CoACD's max_hulls): the palm's exact cover is 12 pieces on v6/v7
                               # (block, 3 socket bosses, and per finger its base's standoff prism and MCP stub), 9-10
                               # on v1-v5; merged to 8 it stood 1.9 mm proud and fell back to CoACD. The middle link's 9
                               # pieces now stay exact (merged to 8 they stood 0.13 mm proud)
    deviation_mm: 0.5          # ASSUMPTION: about a nozzle width: below what a printed part's surface holds to, and below MuJoCo's contact margin effects at this scale
    volume_pct: 1.0            # ASSUMPTION: 1 % of a link's volume; exact covers differ by rounding (1e-12 %), a merged one by 0.05 %
    sample_spacing_mm: 0.2     # ASSUMPTION: difference regions sampled at about a point per 0.04 mm^2 (plus every corner), finer than the 0.5 mm being checked
    max_samples: 1500          # ASSUMPTION: per difference region (area samples, and as many corners): bounds the time of measuring a bad cover or a CoACD or hull result (tenths of a second); a good cover's regions are far smaller

reference: {}                  # published results per version (not inputs)
calibration: null              # Table 5.1 weights, set from v1 on

teleop:                        # glove angle -> joint target: q = scale * glove + offset_deg (before eq. 5.1, 5.2)
  mcp_side: {scale: 1.5, offset_deg: 0}   # ASSUMPTION: abduction exaggerated (thesis §7.6: "adduction-abduction
                                          # motions ... exaggerated from human hand motion"; no factor given)
  mcp_fwd: {scale: 1.0, offset_deg: 0}    # ASSUMPTION: joint-to-joint, one to one (§5.3.3)
  pip: {scale: 1.0, offset_deg: 0}        # ASSUMPTION: one to one
  dip: {scale: 1.0, offset_deg: 0}        # ASSUMPTION: one to one
  fingers: {}                  # per-finger overrides, e.g. th: {mcp_side: {scale: 1.0, offset_deg: 10}}

drive:                         # Dynamixel goal position = zero_tick + direction * motor angle * ticks_per_rev / 2 pi
  zero_tick: [0, 0, 0]         # ASSUMPTION: servos homed so the present position reads 0 at normalised motor angle 0
  direction: [1, 1, 1]         # ASSUMPTION: ticks grow as each motor reels its tendon in (motors 0, 1, 2)
  tick_limits: [-1048575, 1048575]  # XC330 datasheet, extended position (multi-turn) mode: motor 2's travel is
                               # 0.8-0.97 turn (v1-v7), which position mode's 0 .. 4095 cannot hold from an arbitrary zero
  fingers: {}                  # per-finger zero ticks / directions as assembled, e.g. th: {zero_tick: [2000, 2100, 1980]}
