# DASH v1 (thesis §5.4.1): the first hand. Values from Tables 5.1, 5.3 and 9.1.
schema_version: 1
extends: dash-hand
description: DASH v1, large palm, short MCP, rounded fingertips
design_space: none             # v1 predates Table 7.1: its 102 mm palm lies outside 69..99

palm:
  width_mm: 102                # Table 9.1 (palm width); Table 5.3 "palm size 94x102"
  height_mm: 94                # Table 5.3 (94x102): CHOICE, 94 is the height since Table 9.1 gives 102 as the width

fingers:                       # ASSUMPTION: not given for v1; on the top edge at width/3 spacing, as v3's 28 = 84/3
  if: {position_mm: [34, 94], orientation_deg: 0}
  mf: {position_mm: [0, 94], orientation_deg: 0}
  rf: {position_mm: [-34, 94], orientation_deg: 0}

thumb:
  placement: bottom_corner     # §7.6: v1-v5 thumbs at the bottom corner
  angle_deg: 45                # Table 5.3 (thumb angle)

finger:
  mcp:
    diameter_mm: 6             # Table 5.3 (MCP diameter)
    height_mm: 6               # Table 5.3 (MCP height)
  proximal_length_mm: 45       # Table 9.1
  middle_length_mm: 20         # Table 9.1
  distal_length_mm: 30         # Table 9.1. CHOICE: 45+20+30 = 95 while Table 5.3 gives finger length 90; the per-phalanx table wins
  dip_crease:
    width_mm: 10.3             # Table 5.3 (DIP crease width)
  fingertip:
    shape: round               # §5.4.1/5.4.3: v1 and v2 rounded
    edge_mm: 3.5               # Table 5.3 (fingertip edge)
    thickness_mm: 13.21        # Table 5.3 (fingertip thickness)

materials:
  pla:
    modulus_mpa: 2346.5        # thesis §4.3 (Tough PLA, ISO 527)

calibration:                   # Table 5.1 (v1), Eq. 5.1 and 5.2, normalised to [0, 1]
  w1: -1.05
  w2: 0.01
  w3: 0.1
  w4: 0.83
  w5: 0.67
  w6: 0.99
  b1: 0.47
  b2: -0.07
  b3: 0.03
  b4: -0.01
  source: Table 5.1 (v1)

reference:
  finger_length_mm: 90         # Table 5.3 (finger length)
  finger_strength_n: 37.8      # Table 5.3 (measured result)
  hand_length_mm: 186          # Table 9.1
  hand_index: 55               # Table 9.1
  palm_width_mm: 102           # Table 9.1
