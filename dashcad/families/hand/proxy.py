"""A cheap geometric stand-in score for design search on the hand, until the family's
evaluator (grasp success under disturbance, thesis section 7.5) is wired in.

``opposability_proxy``: the volume, in cm^3, that the thumb tip's workspace shares with
the index, middle and ring fingertips' workspaces, summed over the three fingers
(forward kinematics of the simulation model over a joint grid, voxels of 3 mm; the
same measure as ``dashcad metrics``' opposability, on a coarser grid). More shared
volume means more poses in which the thumb meets a finger: a proxy for how well the
hand can pinch and oppose, which the thesis's task suite rewards. It knows nothing of
contact, friction or the policy: treat its optimum as a stand-in, not a result.
"""

from __future__ import annotations

from dashcad.families.hand.metrics import VOXEL_MM, workspace

PROXY_GRID = 10  # joint samples per axis: 10^4 per finger (the metrics command uses 16)
FINGERS = ("if", "mf", "rf")


def opposability_proxy(design) -> float:
    """Thumb-finger shared workspace, cm^3 (higher is better). A STAND-IN score."""
    model = design.family.session(design).model()
    thumb = workspace(model, "th", PROXY_GRID)
    shared = sum(thumb.shared(workspace(model, f, PROXY_GRID)) for f in FINGERS)
    return round(shared * VOXEL_MM ** 3 / 1000.0, 3)
