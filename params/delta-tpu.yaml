# The TPU gripper delta of thesis §4.3, spherical TPU fingertips.
schema_version: 1
extends: delta-pp
description: compliant delta gripper, TPU links (thesis §4.3)
material: tpu

leg:
  beam_thickness_mm: 4.5        # §4.3.1: 4.5 mm beams for TPU
  hinge_thickness_mm: 0.375     # §4.3.1

fingertip:
  shape: spherical              # §4.3.3: spherical TPU fingertips (CHOICE: fitted to the TPU delta)
  material: tpu

reference:
  rigid_model_error_mm: 13      # §4.4.2: rigid model, TPU delta
  learned_model_error_mm: 3.3   # §4.4.2: after learning, TPU delta
