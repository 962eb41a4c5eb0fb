"""Joint targets -> motor commands: the one place where the benchmark meets the hand's
actuation.

The scripted controller thinks as a teleoperator does, in joint angles (thesis §5.3.3:
the glove gives mcp_side, mcp_fwd, pip and dip per finger, and each hand's calibration
maps them to its motors). Everything else in the benchmark reads only the compiled MJCF
(actuator names and ctrl ranges, joints, tip sites), so a change of the hand's physics
(how a motor command turns into tendon force) changes nothing here, and a change of the
mapping itself changes only this module.

Where the map comes from, first found:
  1. the simulated hand's own calibration, read back from its MJCF's ``<custom>`` data
     (``sim_command_map``: the cables' quasi-static inverse, which reaches joint targets
     in the simulator; the Table 5.1 map is the printed hand's and misses them there),
     else the design's command map (``command_map``); the same numbers
     sim/actuation.yaml lists;
  2. for an MJCF without them, the same maps from ``model``, else its fixed tendons
     (``Model.tendons``/``Model.actuators``: motor angle = sum(coef * joint angle) +
     offset).
Either way the actuator's control is the motor angle (rad), clamped to its ctrlrange.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dashcad.errors import ExportError
from dashcad.model.model import Model
from dashcad.mujoco_env import load_mujoco


@dataclass(frozen=True)
class ControlMap:
    """Affine joint -> motor map with the motors' limits: ``ctrl = clip(A q + b, lo, hi)``,
    q in radians in the order of ``joints``, ctrl in the order of ``actuators``."""

    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    A: np.ndarray  # (n_actuators, n_joints)
    b: np.ndarray  # (n_actuators,)
    lo: np.ndarray
    hi: np.ndarray
    source: str

    def __call__(self, q_rad: np.ndarray) -> np.ndarray:
        return np.clip(self.A @ np.asarray(q_rad, dtype=float) + self.b, self.lo, self.hi)


def _affine(joints: tuple[str, ...], motors: list[tuple[str, dict[str, float], float]],
            limits: dict[str, tuple[float, float]], source: str) -> ControlMap:
    col = {j: i for i, j in enumerate(joints)}
    A, b = np.zeros((len(motors), len(joints))), np.zeros(len(motors))
    for r, (_, coefs, offset) in enumerate(motors):
        for j, c in coefs.items():
            A[r, col[j]] = c
        b[r] = offset
    names = tuple(name for name, _, _ in motors)
    lo, hi = (np.array([limits[n][k] for n in names]) for k in (0, 1))
    return ControlMap(joints, names, A, b, lo, hi, source)


def control_map(mjcf: str, model: Model | None = None) -> ControlMap:
    """The design's joint -> motor map, from its compiled MJCF (or, without a command map
    in it, from ``model``'s tendons)."""
    mujoco = load_mujoco()

    from dashcad.export.mjcf import SIM_COMMAND_MAP, read_command_map
    try:
        m = mujoco.MjModel.from_xml_path(str(mjcf))
    except ValueError as e:
        raise ExportError(f"cannot read the design's MJCF {mjcf}: {e}") from e
    hinge = [i for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE]
    joints = tuple(m.joint(i).name for i in hinge)
    limits = {m.actuator(a).name: tuple(float(v) for v in m.actuator_ctrlrange[a]) for a in range(m.nu)}
    cm = read_command_map(m, SIM_COMMAND_MAP) or read_command_map(m)
    if cm is not None:
        motors = [(mc.actuator, mc.coefs, mc.offset_rad) for mc in cm.motors]
        return _affine(joints, motors, limits, f"{cm.source} (the MJCF's command map)")
    if model is None:
        raise ExportError(f"{mjcf} carries no command map (joint targets -> motor commands)\n"
                          "  fix:  rebuild it with this version of dashcad")
    cm = model.sim_command_map or model.command_map
    if cm is not None:
        motors = [(mc.actuator, mc.coefs, mc.offset_rad) for mc in cm.motors]
        return _affine(joints, motors, limits, f"{cm.source} (the model's command map)")
    motors = []
    for a in model.actuators:
        if a.on == "tendon":
            t = model.tendon(a.target)
            motors.append((a.name, t.coefs, t.offset_rad))
    source = model.transmission.source if model.transmission is not None else "model tendons"
    return _affine(joints, motors, limits, f"{source} (the model's tendons)")
