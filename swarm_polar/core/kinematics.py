# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Unicycle kinematics (eq. 1) and the differential drive (eq. 6).

Poses are arrays (..., 3) of (x [m], y [m], theta [rad]) in the world frame.
"""

import numpy as np
from numpy.typing import ArrayLike

from swarm_polar.core.angles import wrap

X, Y, THETA = 0, 1, 2


def wheel_speeds(v: ArrayLike, omega: ArrayLike, wheel_radius: float,
                 wheel_base: float) -> tuple[np.ndarray, np.ndarray]:
    """Wheel angular speeds (omega_l, omega_r) [rad/s] for body velocity (v, omega) (eq. 6)."""
    half = 0.5 * wheel_base * omega
    return (v - half) / wheel_radius, (v + half) / wheel_radius


def body_velocity(omega_l: ArrayLike, omega_r: ArrayLike, wheel_radius: float,
                  wheel_base: float) -> tuple[np.ndarray, np.ndarray]:
    """Body velocity (v [m/s], omega [rad/s]) from wheel speeds (inverse of eq. 6)."""
    v = 0.5 * wheel_radius * (omega_l + omega_r)
    omega = wheel_radius * (omega_r - omega_l) / wheel_base
    return v, omega


def saturate(v: ArrayLike, omega: ArrayLike, wheel_radius: float, wheel_base: float,
             wheel_max: float) -> tuple[np.ndarray, np.ndarray]:
    """
    Limit both wheel speeds to |omega_wheel| <= wheel_max [rad/s].

    Both wheels are scaled by the same factor, so the commanded path curvature omega/v is kept.
    Commands already within the limits are returned unchanged (factor exactly 1).
    """
    omega_l, omega_r = wheel_speeds(v, omega, wheel_radius, wheel_base)
    peak = np.maximum(np.abs(omega_l), np.abs(omega_r))
    scale = wheel_max / np.maximum(peak, wheel_max)
    return v * scale, omega * scale


def arc(theta: ArrayLike, v: ArrayLike, omega: ArrayLike,
        dt: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    The displacement of eq. 1 integrated exactly over dt [s] for constant (v, omega)
    (zero-order hold), from heading theta [rad].

    The arc displacement 2 v/omega sin(omega dt/2) is written as v dt sinc(omega dt / 2),
    which is exact for every omega and tends to the straight line v dt as omega -> 0.

    :returns: (dx [m], dy [m], heading after [rad], wrapped)
    """
    half = 0.5 * omega * dt
    chord = v * dt * np.sinc(half / np.pi)
    mid = theta + half
    return chord * np.cos(mid), chord * np.sin(mid), wrap(theta + 2.0 * half)


def integrate(pose: np.ndarray, v: ArrayLike, omega: ArrayLike, dt: float) -> np.ndarray:
    """
    Integrate eq. 1 exactly over dt [s] for constant (v, omega) (zero-order hold; see arc).

    :param pose: (..., 3) poses [m, m, rad]
    :param v: (...) linear speeds [m/s]
    :param omega: (...) angular speeds [rad/s]
    :param dt: sample period [s]
    :returns: new (..., 3) poses, heading wrapped
    """
    dx, dy, theta = arc(pose[..., THETA], v, omega, dt)
    out = np.empty(np.broadcast_shapes(pose.shape, np.shape(v) + (3,)))
    out[..., X] = pose[..., X] + dx
    out[..., Y] = pose[..., Y] + dy
    out[..., THETA] = theta
    return out
