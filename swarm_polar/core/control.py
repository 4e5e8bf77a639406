# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Polar posture regulation (paper eq. 2-5, corrected as in docs/ERRATA.md).

Law of Aicardi et al. (1995), in the form of Siciliano et al., "Robotics: Modelling, Planning
and Control", sec. 11.6. With the goal at the origin of a goal frame rotated by theta_d:

    rho   = |goal - robot|                       distance to the goal [m]
    gamma = bearing of the goal seen from the robot, wrapped [rad]
    delta = wrap(gamma + theta - theta_d)        direction robot->goal in the goal frame [rad]

    v     = k1 rho cos(gamma)                                    (eq. 4)
    omega = k2 gamma + k1 sin(gamma)cos(gamma)/gamma (gamma + k3 delta)

The paper prints `(gamma - k3 delta)` and a `k2` in front of the second term of eq. 5/11: both
are typos (with them V is not a Lyapunov function). With the signs above,
V = rho^2/2 + (gamma^2 + k3 delta^2)/2 has dV/dt = -k1 rho^2 cos^2(gamma) - k2 gamma^2 <= 0.

Switching (eq. 5): for rho <= eps the robot stops and turns to theta_d,
v = 0, omega = k3 wrap(theta_d - theta) (the printed `mod(theta, 2 pi)` would turn the long way).

All functions broadcast over any leading shape: one robot in a ROS node, (seeds, robots) in the
batch engine.
"""

import numpy as np
from numpy.typing import ArrayLike

from swarm_polar.core.angles import wrap


def sin_cos_over(gamma: ArrayLike) -> np.ndarray:
    """Return sin(gamma) cos(gamma) / gamma, equal to 1 at gamma = 0 (no division by zero)."""
    gamma = np.asarray(gamma, dtype=float)
    return np.cos(gamma) * np.sinc(gamma / np.pi)


def polar_coordinates(x: ArrayLike, y: ArrayLike, theta: ArrayLike,
                      theta_d: ArrayLike = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Polar coordinates (eq. 2) of a robot at (x, y, theta) relative to a goal at the origin.

    :param x: robot position in the goal's world-aligned frame [m]
    :param y: robot position [m]
    :param theta: robot heading [rad, world frame]
    :param theta_d: goal orientation [rad, world frame]
    :returns: (rho [m], gamma [rad], delta [rad]), angles wrapped
    """
    rho = np.hypot(x, y)
    gamma = wrap(np.arctan2(y, x) - theta + np.pi)
    delta = wrap(gamma + theta - theta_d)
    return rho, gamma, delta


def lyapunov(rho: ArrayLike, gamma: ArrayLike, delta: ArrayLike, k3: float) -> np.ndarray:
    """Lyapunov function V = rho^2/2 + (gamma^2 + k3 delta^2)/2 of the closed loop."""
    return 0.5 * rho ** 2 + 0.5 * (gamma ** 2 + k3 * delta ** 2)


def posture_law(rho: ArrayLike, gamma: ArrayLike, theta: ArrayLike, theta_d: ArrayLike, k1: float,
                k2: float, k3: float, eps: float,
                gain: ArrayLike = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """
    Velocity command of the switched posture law (eq. 4-5, with the gain of eq. 11).

    :param rho: distance to the goal [m], shape (...)
    :param gamma: bearing of the goal in the robot frame [rad], shape (...)
    :param theta: robot heading from its compass [rad, world frame], shape (...)
    :param theta_d: goal orientation [rad, world frame], shape (...)
    :param k1: gain on distance [1/s]
    :param k2: gain on bearing [1/s]
    :param k3: gain on goal-frame direction [-]
    :param eps: switching radius [m]: inside it the robot only turns to theta_d
    :param gain: multiplier of (v, omega) outside the switching radius (K of eq. 10-11)
    :returns: (v [m/s], omega [rad/s]) before wheel saturation
    """
    gamma = wrap(gamma)
    delta = wrap(gamma + theta - theta_d)
    v = gain * k1 * rho * np.cos(gamma)
    omega = gain * (k2 * gamma + k1 * sin_cos_over(gamma) * (gamma + k3 * delta))
    near = rho <= eps
    v = np.where(near, 0.0, v)
    omega = np.where(near, k3 * wrap(theta_d - theta), omega)
    return v, omega
