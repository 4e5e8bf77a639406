# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Self-organised aggregation (paper Algorithm 1).

Each robot regulates to the centroid of the triangle formed by itself, its nearest and its
farthest neighbour in sensing range (Figure 5). In its own frame its position is the origin, so
the goal is (p_near + p_far) / 3. A robot with nobody in range holds its position.

Its metrics are the common swarm metrics (core.metrics: average distance, main aggregate,
ECS, TD, largest cluster); it has no parameters, payload, memory or beacons of its own.
"""

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from swarm_polar.core.observation import Decision, Observation
from swarm_polar.core.scene import Overlay

if TYPE_CHECKING:   # the run parameters (core.params imports the behaviours)
    from swarm_polar.core.params import SwarmParams

PAYLOAD = ()
MEMORY = ()
LANDMARKS = ()
METRICS = {}


@dataclasses.dataclass(frozen=True)
class Parameters:
    """Aggregation has no parameters of its own."""


def place_landmarks(params: 'SwarmParams', draw: np.random.Generator) -> np.ndarray:
    """No beacons: a (0, 2) array."""
    return np.zeros((0, 2))


def decide(obs: Observation, memory: np.ndarray, params: 'SwarmParams') -> Decision:
    """Goal = centroid of self, nearest and farthest robot in range (Algorithm 1, lines 4-7)."""
    near, far, seen = obs.neighbours.nearest_farthest()
    nx, ny = obs.neighbours.point_at(near)
    fx, fy = obs.neighbours.point_at(far)
    shape = np.shape(seen)
    return Decision(
        goal_x=(nx + fx) / 3.0, goal_y=(ny + fy) / 3.0,
        theta_d=np.full(shape, params.theta_d), gain=np.ones(shape), hold=~seen,
        payload=np.zeros(shape + (0,)), memory=memory)


def step_metrics(params: 'SwarmParams', landmarks: np.ndarray, time: float, positions: ArrayLike,
                 alive: np.ndarray, first: np.ndarray) -> list:
    """No metrics beyond the common ones."""
    return []


def timing(params: 'SwarmParams', landmarks: np.ndarray) -> None:
    """No timings."""
    return None


def overlay(params: 'SwarmParams', landmarks: np.ndarray, first: np.ndarray) -> Overlay:
    """Robots coloured by cluster, nothing else."""
    return Overlay()
