# The PP gripper delta of thesis §4.3 (two per gripper), planar PLA fingertips.
schema_version: 1
extends: delta
description: compliant delta gripper, PP links (thesis §4.3)
material: pp

kinematics:                     # §4.4.1 (measured on the robot)
  leg_length_mm: 48             # L (CHOICE: between the two side-hinge axes; with k = 5 the beams' hinges are 38 apart)
  actuator_spacing_mm: 43       # s_b
  platform_spacing_mm: 16       # s_p
  joint_offset_mm: 5            # k

actuator:                       # §4.3.1, §4.3.2
  stroke_mm: 76.2               # ECO LLC mini linear actuator
  usable_mm: 40                 # Fig. 4.3: actuator lengths limited to 4 cm
  max_force_n: 20

leg:
  beam_thickness_mm: 2.5        # §4.3.1: 2.5 mm beams for PP
  beam_spacing_mm: 6            # §4.3.2: beams 6 mm apart
  hinge_thickness_mm: 0.375     # §4.3.1: 0.375 mm hinges
  hinge_length_mm: 2            # §3.3.1

fingertip:
  shape: planar                 # §4.3.3: planar PLA fingertips (padded with 2 mm foam)
  material: pla
  infill: 0.10                  # §4.3.3

gripper:
  deltas: 2                     # §4.3: two deltas per gripper

materials:
  pp: {modulus_mpa: 220, flexural_strength_mpa: 13}        # §3.3 (ISO 527, ISO 178)
  tpu: {modulus_mpa: 26, flexural_strength_mpa: 4.3}       # §3.3 (ASTM D638, ISO 178)
  pla: {modulus_mpa: 2346.5}                               # §4.3 (ISO 527)

reference:
  beam_length_mm: 37            # §4.3.2 "37mm in length"; CHOICE: the model uses L - 2k - hinge = 36 between hinges
  k_study_mean_deviation_mm: 1.6   # §4.4.1: k = 5 warps the standard-delta path by .16 cm
  rigid_model_error_mm: 7.2     # §4.4.2: rigid model, PP delta
  learned_model_error_mm: 2.8   # §4.4.2: after learning, PP delta
