# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Desired paths of the flock leader (eq. 7), relative to the path's centre, world-aligned.

circle:      x = a cos(w t),  y = a sin(w t)
lemniscate:  x = a cos(w t),  y = a sin(w t) cos(w t)        (Gerono)

a = radius [m], w = angular frequency [rad/s]. Both start at (a, 0): the trajectory start is
the beacon the robots rank themselves by.
"""

import numpy as np
from numpy.typing import ArrayLike

from swarm_polar.core.errors import ParameterError


def position(kind: str, t: ArrayLike, radius: float,
             omega: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Offset (x, y) [m] of the desired point from the path centre at time t [s]."""
    wt = omega * np.asarray(t, dtype=float)
    if kind == 'circle':
        return radius * np.cos(wt), radius * np.sin(wt)
    if kind == 'lemniscate':
        return radius * np.cos(wt), radius * np.sin(wt) * np.cos(wt)
    msg = f'unknown trajectory {kind!r} (known: circle, lemniscate)'
    raise ParameterError(msg)


def velocity(kind: str, t: ArrayLike, radius: float,
             omega: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (dx/dt, dy/dt) [m/s] of the desired point at time t [s]."""
    wt = omega * np.asarray(t, dtype=float)
    if kind == 'circle':
        return -radius * omega * np.sin(wt), radius * omega * np.cos(wt)
    if kind == 'lemniscate':
        return -radius * omega * np.sin(wt), radius * omega * np.cos(2.0 * wt)
    msg = f'unknown trajectory {kind!r} (known: circle, lemniscate)'
    raise ParameterError(msg)


def heading(kind: str, t: ArrayLike, radius: float, omega: ArrayLike) -> np.ndarray:
    """Direction of travel [rad, world frame] of the desired point at time t [s]."""
    vx, vy = velocity(kind, t, radius, omega)
    return np.arctan2(vy, vx)


def turn_rate(kind: str, t: ArrayLike, radius: float, omega: ArrayLike) -> np.ndarray:
    """Rate of change [rad/s] of the direction of travel of the desired point at time t [s]."""
    wt = omega * np.asarray(t, dtype=float)
    vx, vy = velocity(kind, t, radius, omega)
    if kind == 'circle':
        ax, ay = -radius * omega ** 2 * np.cos(wt), -radius * omega ** 2 * np.sin(wt)
    else:
        ax, ay = -radius * omega ** 2 * np.cos(wt), -2.0 * radius * omega ** 2 * np.sin(2.0 * wt)
    return (vx * ay - vy * ax) / (vx ** 2 + vy ** 2)


def start(kind: str, radius: float, omega: ArrayLike) -> tuple[float, float]:
    """Offset (x, y) [m] of the trajectory start (t = 0) from its centre."""
    return position(kind, 0.0, radius, omega)
