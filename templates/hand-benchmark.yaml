# The hand benchmark of thesis §7.5 (`dashcad evaluate`): six objects at three scales,
# picked from a table and held while an unknown external force of random, fixed direction
# acts on the object; the score is the area under the success-rate-versus-force curve
# (eq. 7.2). Lengths in mm, angles in degrees, times in s, forces in N.
#
# The thesis gives the object names, the scales, F_max and the metric; it shows the objects
# only in a figure (Figure 7.1) and gives no sizes, masses or task timings. Every other
# number below is a documented default, marked ASSUMPTION.
schema_version: 1

objects:
  scales: [0.75, 1.0, 1.25]    # §7.5.1: every object at 0.75x, 1x and 1.25x (18 instances)
  density_g_cm3: 0.6           # ASSUMPTION: printed PLA (1.24 g/cm3) with walls and sparse infill, ~50 % solid
  friction: [1.0, 0.005, 0.0001]  # ASSUMPTION: sliding, torsional, rolling; §7.6 tapes the objects (grip and foam tape)
  barbell:                     # ASSUMPTION: a bar with a disc weight at each end (Figure 7.1)
    bar_diameter_mm: 14
    bar_length_mm: 110         # between the discs
    weight_diameter_mm: 40
    weight_length_mm: 16
  board:                       # ASSUMPTION: a plank lying flat, grasped across its width
    size_mm: [120, 50, 20]
  cross3d:                     # ASSUMPTION: three square bars crossing at their middles; §7.6: the smallest object
    arm_length_mm: 56          # tip to tip
    arm_width_mm: 14
  pen:                         # ASSUMPTION: a cylinder lying on the table
    diameter_mm: 12
    length_mm: 140
  ring:                        # ASSUMPTION: a torus lying flat, built of straight capsules around a polygon
    diameter_mm: 70            # of the tube's centre line
    tube_diameter_mm: 12
    segments: 16
  sphere:
    diameter_mm: 60            # ASSUMPTION

table:
  size_mm: [500, 500, 20]      # ASSUMPTION: a table top larger than any reach of the hand
  friction: 0.5                # ASSUMPTION: laminate against printed plastic

task:
  timestep_s: 0.002              # ASSUMPTION: 0 = the design's own timestep (its MJCF's)
  settle_s: 0.1                # ASSUMPTION: the object settles on the table, the hand waits above it
  approach_mm: 50              # ASSUMPTION: the hand starts this far above its grasp pose
  approach_s: 0.35             # ASSUMPTION
  close_s: 0.45                # ASSUMPTION: joint targets ramp from the pre-shape to the synergy
  squeeze_s: 0.25              # ASSUMPTION: the grasp settles before the lift
  lift_mm: 100                 # ASSUMPTION
  lift_s: 0.4                  # ASSUMPTION: 0.25 m/s, an xArm's comfortable tool speed
  hold_s: 0.6                  # ASSUMPTION: held, force still on, until the end (drops under a force happen early)
  tolerance_mm: 20             # ASSUMPTION: success: the object stays this close to its grasped pose (palm frame)
  tolerance_deg: 30            # ASSUMPTION: ... and turns less than this relative to the palm
  drop_mm: 60                  # ASSUMPTION: farther than this from the grasped pose is a drop, not a slip
  table_clearance_mm: 3        # ASSUMPTION: the open hand's lowest point at the grasp pose above the table

force:
  max_n: 1.0                   # §7.5.2: F_max = 1 N (eq. 7.2)
  levels: 11                   # ASSUMPTION: 0, 0.1, ... 1.0 N; the integral as a trapezoidal sum (the thesis: "discretized summation")
  trials: 8                    # ASSUMPTION: force directions per level and instance (stratified on the sphere);
                               # v7 over 3 seeds: score spread 0.004 with 8, 0.0045 with 16

search:                        # a grasp per object instance, chosen by a small search; the same for every design
  candidates: 8                # ASSUMPTION: approach poses x closing synergies tried per instance
  seed: 0                      # ASSUMPTION: the search's own seed (not --seed), so every design meets the same candidates
  yaw_deg: [0, 90]             # ASSUMPTION: the fingers across (0) or along (90) the object's long axis, alternately ...
  yaw_jitter_deg: 15           # ... each turned by up to this much more
  tilt_deg: [-25, 25]          # ASSUMPTION: the palm tipped about the finger-width axis (+: fingertips down)
  preshape: [0.15, 0.55]       # ASSUMPTION: how far the synergy is closed during the approach
  offset_mm: [10, 10, 10]      # ASSUMPTION: +- the grasp centre's offset from the object's centre (x scale)
  probe_forces_n: [0.5, 1.0]   # ASSUMPTION: each candidate is held under these forces ...
  probe_directions: 3          # ... along -z, +x, +y (up to 6: then +z, -x, -y); the best candidate is then scored with fresh directions

# Closing synergies: joint targets in degrees, the same posture asked of every design (the
# controller commands joint angles, as the thesis's teleoperation glove does; the design's
# own command map turns them into motor commands); a joint whose range ends sooner stops
# at its limit. Digits not listed stay open. ASSUMPTION: the angles are what these grasps
# asked of v7 when they were fractions of its ranges (MCP 53, PIP 48, DIP 51 deg), before
# its fingers were made to fold onto the palm.
synergies:
  power:                       # ASSUMPTION: every digit curls: a power grasp
    fingers: [th, if, mf, rf]
    mcp_fwd_deg: 48
    pip_deg: 48
    dip_deg: 51
  wrap:                        # ASSUMPTION: knuckles first, then the fingers: wraps a bar or the board's edge
    fingers: [th, if, mf, rf]
    mcp_fwd_deg: 53
    pip_deg: 29
    dip_deg: 26
  tripod:                      # ASSUMPTION: thumb, index and middle: a precision grasp (small objects)
    fingers: [th, if, mf]
    mcp_fwd_deg: 42
    pip_deg: 38
    dip_deg: 41
  pinch:                       # ASSUMPTION: thumb against index
    fingers: [th, if]
    mcp_fwd_deg: 37
    pip_deg: 43
    dip_deg: 46
