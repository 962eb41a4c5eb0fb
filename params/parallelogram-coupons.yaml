# The 24 characterisation coupons of thesis §3.3.1 (3 beam x 4 hinge thicknesses x 2 materials).
schema_version: 1
extends: coupon-study
description: parallelogram coupons of thesis §3.3 (24)
coupon:
  beam_length_mm: 27            # §3.3.1: beams 27 mm long
  beam_depth_mm: 4              # §3.3.1: 4 mm deep
  hinge_length_mm: 2            # §3.3.1: hinge length always 2 mm
sweep:
  beam_thickness_mm: [2.5, 3.5, 4.5]           # §3.3
  hinge_thickness_mm: [0.375, 0.5, 0.75, 1.0]  # §3.3
  material: [pp, tpu]                          # §3.3: PP and TPU 95A
materials:
  pp: {modulus_mpa: 220, flexural_strength_mpa: 13}   # §3.3 (ISO 527, ISO 178)
  tpu: {modulus_mpa: 26, flexural_strength_mpa: 4.3}  # §3.3 (ASTM D638, ISO 178)
