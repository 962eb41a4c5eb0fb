"""The designs shipped with dashcad (package data ``dashcad.designs``): the thesis's DASH
hands v1 .. v7, v7-wedge, the gripper deltas and the coupon study. Every number in them
names its source in the thesis; the test suite checks that strictly for these files and
only what every design must satisfy for any other file a user adds beside them."""

SHIPPED = ("v1", "v2", "v3", "v4", "v5", "v6", "v7", "v7-wedge", "delta-pp", "delta-tpu", "parallelogram-coupons")
# the design spaces shipped beside them (the search's Table 7.1 space, the fingertip study)
SHIPPED_SPACES = ("space-table7.1", "space-fingertips")
