# DASH v4 (thesis §5.4.4): thicker MCP for strength, thumb between v2 and v3,
# rounded edges with a flat centre.
schema_version: 1
extends: v3
description: DASH v4, 10 mm MCP, 22.5 deg thumb, flat-centred tips

thumb:
  angle_deg: 22.5              # Table 5.3

finger:
  mcp:
    diameter_mm: 10            # Table 5.3
  dip_crease:
    width_mm: 10.3             # Table 5.3
  fingertip:
    shape: flat_pad            # §5.4.4: rounded edges with a flat surface in the centre
    edge_mm: 3.5               # Table 5.3
    thickness_mm: 11.22        # Table 5.3
  tendons:                     # ASSUMPTION: the curl channel moved out to pass clear of the 10 mm cylinder
    curl_offset_mm: 5.2
    curl_lateral_mm: 3.5

calibration:                   # Table 5.1 (v4)
  w1: -0.59
  w2: -0.12
  w3: 0.26
  w4: 0.38
  w5: 0.62
  w6: 1.69
  b1: 0.45
  b2: 0.44
  b3: -0.05
  b4: -0.3
  source: Table 5.1 (v4)

reference:
  finger_strength_n: 51.8      # Table 5.3
  hand_length_mm: 208          # Table 9.1
  hand_index: 40               # Table 9.1
  iteration_print_hours: 82    # §5.4.4
  sim_auc: null                # not in Table 7.4 (v3's values are not inherited)
