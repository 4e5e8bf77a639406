# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
What a behaviour asks replay (and the live view) to draw besides the robots: plain data, no
viewer import, so behaviours in core/ can describe it.
"""

import dataclasses
import math

import numpy as np
from numpy.typing import ArrayLike

RED = (230, 60, 50)
BLUE = (60, 120, 230)


@dataclasses.dataclass(frozen=True)
class Shape:
    """
    A static shape on the map.

    :ivar name: entity name under `world/` (e.g. 'zone')
    :ivar points: (K, 2) [m, world frame]: a polyline, or points
    :ivar kind: 'line' or 'points'
    :ivar colour: RGB
    :ivar radius: line half-width or point radius [m]
    """

    name: str
    points: np.ndarray
    kind: str = 'line'
    colour: tuple = RED
    radius: float = 0.08


@dataclasses.dataclass(frozen=True)
class Overlay:
    """
    A behaviour's drawing of a run.

    :ivar shapes: static shapes (zone, path, beacons)
    :ivar roles: (N,) role of each robot (0 leader, 1 follower), or None to colour by cluster
    :ivar chain: robot indices joined by a line at every step (the flock's order), or None
    """

    shapes: tuple = ()
    roles: np.ndarray | None = None
    chain: np.ndarray | None = None


def circle(centre: ArrayLike, radius: float, n: int  =  128) -> np.ndarray:
    """(n, 2) points of a closed circle [m]."""
    a = np.linspace(0.0, 2.0 * math.pi, n)
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])


def square(side: float) -> np.ndarray:
    """(5, 2) closed outline of the square [0, side]^2 [m] (the workspace)."""
    return np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side], [0.0, 0.0]])
