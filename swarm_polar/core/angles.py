# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Angle helpers. Every angle swarm_polar returns is wrapped to [-pi, pi)."""

import numpy as np
from numpy.typing import ArrayLike


def wrap(angle: ArrayLike) -> np.ndarray:
    """Wrap an angle [rad] (any shape) to [-pi, pi)."""
    return np.remainder(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi


def yaw_to_quaternion(theta: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Quaternion (z, w) of a rotation by theta [rad] about the world z-axis (x = y = 0)."""
    half = 0.5 * np.asarray(theta, dtype=float)
    return np.sin(half), np.cos(half)


def quaternion_to_yaw(z: ArrayLike, w: ArrayLike) -> np.ndarray:
    """Yaw [rad, wrapped] of a quaternion (0, 0, z, w)."""
    return wrap(2.0 * np.arctan2(z, w))


def compass(theta: ArrayLike) -> np.ndarray:
    """
    What the compass reports for a true heading theta [rad].

    The compass reading travels as a quaternion (sensor_msgs/Imu orientation); this is the
    heading a robot decodes from it. Both engines use it, so they agree to the last bit.
    """
    return quaternion_to_yaw(*yaw_to_quaternion(theta))
