# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Contacts between the robots' bodies, measured from ground truth (both engines' contact metrics).

Robots are discs of radius R (`body_radius`). Two are in contact when their surfaces are within
TOUCH R of each other (the world's contact projection leaves touching bodies at a gap of about
0, within its tolerance of 1% of R). A collision is a contact that was not there the step
before. With R = 0 (the paper's point robots) nothing is ever in contact; the smallest gap is
then the smallest distance between two robots.
"""

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from swarm_polar.core.observation import SwarmState

TOUCH = 0.02   # surfaces closer than this many R are in contact


def pairs_within(positions: ArrayLike, distance: float) -> np.ndarray:
    """(K, 2) pairs i < j of positions at most `distance` [m] apart, sorted by i then j."""
    pairs = cKDTree(np.asarray(positions, dtype=float)).query_pairs(distance,
                                                                    output_type='ndarray')
    if not len(pairs):
        return np.zeros((0, 2), dtype=np.intp)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def contact_pairs(positions: ArrayLike, radius: float) -> np.ndarray:
    """(K, 2) pairs i < j of robots in contact (sorted); none for point robots."""
    if radius <= 0.0 or len(positions) < 2:
        return np.zeros((0, 2), dtype=np.intp)
    return pairs_within(positions, (2.0 + TOUCH) * radius)


def smallest_gap(positions: ArrayLike, radius: float) -> float:
    """The smallest distance between two robots' surfaces [m] (negative: overlap)."""
    positions = np.asarray(positions, dtype=float)
    if len(positions) < 2:
        return math.nan
    nearest = cKDTree(positions).query(positions, k=2)[0][:, 1]
    return float(nearest.min() - 2.0 * radius)


class ContactLog:
    """The contacts of one swarm, step after step: counts, collisions, time in contact."""

    def __init__(self, robots: int, radius: float, t_s: float):
        self.radius, self.t_s = radius, t_s
        self.previous = set()
        self.collisions = np.zeros(robots, dtype=int)      # new contacts each robot was in
        self.contact_steps = np.zeros(robots, dtype=int)   # steps each robot was touching
        self.steps = 0
        self.last_new = []

    def update(self, positions: ArrayLike) -> list[float]:
        """Contacts of the current positions: [contacts, new collisions, smallest gap [m]]."""
        pairs = contact_pairs(positions, self.radius)
        now = set(map(tuple, pairs.tolist()))
        self.last_new = sorted(now - self.previous)
        for i, j in self.last_new:
            self.collisions[i] += 1
            self.collisions[j] += 1
        touching = np.zeros(len(self.collisions), dtype=bool)
        touching[pairs.ravel()] = True
        self.contact_steps += touching
        self.previous = now
        self.steps += 1
        return [float(len(now)), float(len(self.last_new)),
                smallest_gap(positions, self.radius)]

    def summary(self) -> dict:
        """Totals of the run: collisions, per robot and per robot-minute; time in contact."""
        n = len(self.collisions)
        minutes = max(self.steps - 1, 1) * self.t_s / 60.0
        return {'collisions': int(self.collisions.sum() // 2),
                'collisions_per_robot_minute': float(self.collisions.sum() / 2 / n / minutes),
                'contact_time_mean': float(self.contact_steps.mean() * self.t_s),
                'contact_time_max': float(self.contact_steps.max() * self.t_s)}

    def per_robot(self) -> dict:
        """Each robot's collisions and time in contact [s]."""
        return {'collisions_per_robot': self.collisions.tolist(),
                'contact_time_per_robot': (self.contact_steps * self.t_s).tolist()}


class Tracker:
    """Contacts of B swarms over a run (a timing tracker: core.behaviours' protocol)."""

    def __init__(self, params, swarms: int):
        self.logs = [ContactLog(params.robots, params.body_radius, params.t_s)
                     for _ in range(swarms)]

    def update(self, state: SwarmState) -> None:
        """The contacts of every swarm's current positions."""
        for log, poses in zip(self.logs, state.poses, strict=True):
            log.update(poses[:, :2])

    def summary(self) -> list[dict]:
        """Per swarm: the totals and each robot's collisions and time in contact."""
        return [{**log.summary(), **log.per_robot()} for log in self.logs]
