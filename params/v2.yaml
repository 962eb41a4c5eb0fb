# DASH v2 (thesis §5.4.2): smaller palm, longer fingers, taller MCP cylinder.
schema_version: 1
extends: v1
description: DASH v2, 84 mm palm, longer fingers, 8 mm MCP height
design_space: table_7_1        # v2 lies inside Table 7.1's bounds

palm:
  width_mm: 84                 # Table 5.3 (84x84)
  height_mm: 84                # Table 5.3 (84x84)

fingers:                       # ASSUMPTION: not given for v2; same palm as v3, so v3's Table 7.1 positions
  if: {position_mm: [28, 84]}
  mf: {position_mm: [0, 84]}
  rf: {position_mm: [-28, 84]}

finger:
  mcp:
    height_mm: 8               # Table 5.3 (MCP height; diameter 6 unchanged)
  distal_length_mm: 35         # Table 9.1 (45+20+35 = 100 = Table 5.3 finger length)
  fingertip:
    thickness_mm: 13.22        # Table 5.3

calibration:                   # Table 5.1 (v2)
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
  source: Table 5.1 (v2)

reference:
  finger_length_mm: 100        # Table 5.3
  finger_strength_n: 47.6      # Table 5.3
  hand_length_mm: 208          # Table 9.1
  hand_index: 40               # Table 9.1
  palm_width_mm: 84            # Table 9.1
  iteration_print_hours: 83    # §5.4.2 (design 5, print 83, assemble 6.5 h)
