# A second, smaller design space: the fingertip shape and the crease widths of v7
# (thesis section 5.4 and Table 7.4 compare the shapes; the widths set the PIP and DIP
# ranges). Not from a thesis table: every bound is an ASSUMPTION, chosen to stay
# inside what the hand's rules accept for v7's 18 mm middle phalanx.
schema_version: 1
kind: design_space
description: v7's fingertip shape and crease widths
base: v7
parameters:
  finger.fingertip.shape: {choices: [round, wedge, flat_pad], mutation: 0.2}  # section 5.4; Table 7.4
  finger.pip_crease.width_mm: {min: 12, max: 17.9, mutation: 1, resolution: 0.1}  # ASSUMPTION: the old 12 mm to the 17 mm default, below the middle phalanx
  finger.dip_crease.width_mm: {min: 6, max: 13, mutation: 1, resolution: 0.1}  # ASSUMPTION: v3's 8.9 to v5's 13
search:
  step: 0.25       # ASSUMPTION: a small space needs fewer stepping stones
  threshold: null
