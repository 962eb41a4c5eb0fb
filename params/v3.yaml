# DASH v3 (thesis §5.4.3): thumb opposing the index, wedge ("fingernail") tips,
# flexion tendon moved away from the MCP axis.
schema_version: 1
extends: v2
description: DASH v3, opposing thumb, wedge fingertips

fingers:                       # Table 7.1 (v3)
  if: {position_mm: [28, 84], orientation_deg: 0}
  mf: {position_mm: [0, 84], orientation_deg: 0}
  rf: {position_mm: [-28, 84], orientation_deg: 0}

palm:
  width_mm: 84                 # Table 7.1 (v3)
  height_mm: 84                # Table 7.1 (v3)

thumb:
  angle_deg: 0                 # Table 5.3 (thumb angle; directly opposing the index)

finger:
  proximal_length_mm: 45       # Table 7.1 (v3)
  middle_length_mm: 20         # Table 7.1 (v3)
  distal_length_mm: 35         # Table 7.1 (v3)
  dip_crease:
    width_mm: 8.9              # Table 5.3
  fingertip:
    shape: wedge               # §5.4.3
    edge_mm: 1.73              # Table 5.3
    thickness_mm: 7.98         # Table 5.3
  tendons:
    flexion_offset_mm: 5.5     # §5.4.3 moved the routing farther from the MCP axis; ASSUMPTION: by 1.5 mm

calibration:                   # Table 5.1 (v3)
  w1: -0.43
  w2: 0.2
  w3: 0.51
  w4: 0.54
  w5: 0.6
  w6: 0.76
  b1: 0.38
  b2: 0.01
  b3: -0.04
  b4: -0.16
  source: Table 5.1 (v3)

reference:
  finger_strength_n: 34.5      # Table 5.3
  hand_length_mm: 208          # Table 9.1
  hand_index: 40               # Table 9.1
  iteration_print_hours: 67.25 # §5.4.3 (motor housing reprinted too)
  sim_auc:                     # Table 7.4 (simulation AUC of eq. 7.2, scale 1x)
    barbell: 0.28
    board: 0.87
    pen: 0.72
    ring: 0.09
    cross3d: 0.06
    sphere: 0.54
