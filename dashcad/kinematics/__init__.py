"""Kinematics shared by the simulator checks, metrics and calibration code."""
