# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The sensing model shared by the batch engine and the ROS world node.

From ground truth it builds what each robot's range-and-bearing board and compass report:
for robot i and neighbour j within the sensing radius,

    range   = |p_j - p_i| (+ noise)                     [m]
    bearing = wrap(atan2(y_j - y_i, x_j - x_i) - theta_i) (+ noise)    [rad, robot frame]
    payload = what j broadcast in the previous step

and the same for beacons within `landmark_range`. Failed robots are not sensed. Noise and
dropout (off by default) come from the run's seeded sensing stream.

Neighbour search: all pairs for small swarms or an infinite radius; a cKDTree for large swarms
with a finite radius. Readings are padded to the largest neighbour count M of the step.
"""

import math

import numpy as np
from scipy.spatial import cKDTree

from swarm_polar.core.angles import wrap
from swarm_polar.core.observation import Observation, Readings, take_last
from swarm_polar.sim.scenarios import rng, STREAM_SENSING

DENSE_MAX = 400  # all-pairs up to this many robots (or with an infinite radius)


class GeometryReadings(Readings):
    """Readings of a batch (B, N, M), bearing and payload computed on demand from geometry."""

    def __init__(self, dx, dy, theta, valid, range_, neighbour, payload, bearing_noise):
        self.dx, self.dy, self.theta = dx, dy, theta
        self.valid, self.range = valid, range_
        self.neighbour = neighbour      # (B, N, M) index of the sensed robot
        self.source = payload           # (B, N, P) broadcasts of the previous step
        self.noise = bearing_noise      # (B, N, M) or None

    def _bearing(self, dx, dy, theta, noise):
        b = np.arctan2(dy, dx) - theta
        if noise is not None:
            b = b + noise
        return wrap(b)

    def bearing_at(self, index):
        """Bearing of reading `index` (B, N)."""
        noise = None if self.noise is None else take_last(self.noise, index)
        return self._bearing(take_last(self.dx, index), take_last(self.dy, index),
                             self.theta, noise)

    def bearing_all(self):
        """Bearings of all readings (B, N, M)."""
        return self._bearing(self.dx, self.dy, self.theta[..., None], self.noise)

    def payload_at(self, index):
        """Payload (B, N, P) of reading `index`."""
        j = take_last(self.neighbour, index)
        return np.take_along_axis(self.source, j[..., None], axis=1)

    def payload_all(self, column):
        """Payload column of all readings (B, N, M)."""
        b, n, m = self.neighbour.shape
        flat = self.neighbour.reshape(b, n * m)
        return np.take_along_axis(self.source[..., column], flat, axis=1).reshape(b, n, m)


def _neighbours_dense(xy, radius):
    b, n, _ = xy.shape
    dx = xy[:, None, :, 0] - xy[:, :, None, 0]    # dx[b, i, j] = x_j - x_i
    dy = xy[:, None, :, 1] - xy[:, :, None, 1]
    neighbour = np.broadcast_to(np.arange(n), (b, n, n))
    valid = ~np.eye(n, dtype=bool)[None]
    return dx, dy, neighbour, valid


def _neighbours_tree(xy, radius):
    """Padded neighbour lists (B, N, M) from a cKDTree per swarm, columns in index order."""
    b, n, _ = xy.shape
    lists = []
    for k in range(b):
        pairs = cKDTree(xy[k]).query_pairs(radius, output_type='ndarray')
        i = np.concatenate([pairs[:, 0], pairs[:, 1]])
        j = np.concatenate([pairs[:, 1], pairs[:, 0]])
        order = np.lexsort((j, i))
        lists.append((i[order], j[order]))
    m = max(1, max((np.bincount(i, minlength=n).max() if len(i) else 0) for i, _ in lists))
    neighbour = np.zeros((b, n, m), dtype=np.intp)
    valid = np.zeros((b, n, m), dtype=bool)
    for k, (i, j) in enumerate(lists):
        counts = np.bincount(i, minlength=n)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        col = np.arange(len(i)) - starts[i]
        neighbour[k, i, col] = j
        valid[k, i, col] = True
    rows = np.arange(b)[:, None, None]
    dx = xy[rows, neighbour, 0] - xy[:, :, None, 0]
    dy = xy[rows, neighbour, 1] - xy[:, :, None, 1]
    return dx, dy, neighbour, valid


class SensingModel:
    """Turns ground truth into Observations for a batch of B swarms of N robots."""

    def __init__(self, params, seeds, landmarks):
        """
        :param params: SwarmParams (sensing radius, landmark range, noise, dropout)
        :param seeds: the B seeds (each seeds its own noise stream)
        :param landmarks: (B, L, 2) beacon positions [m]
        """
        self.params = params
        self.landmarks = np.asarray(landmarks, dtype=float)
        self.noisy = params.range_noise > 0 or params.bearing_noise > 0 or params.dropout > 0
        self.rngs = [rng(s, STREAM_SENSING) for s in seeds]
        radius = params.sensing_radius
        self.dense = math.isinf(radius) or params.robots <= DENSE_MAX

    def _draw(self, kind, shape):
        """Per-swarm noise of one kind, each swarm from its own stream: (B, *shape)."""
        p = self.params
        if kind == 'range':
            return np.stack([g.normal(0.0, p.range_noise, shape) for g in self.rngs])
        if kind == 'bearing':
            return np.stack([g.normal(0.0, p.bearing_noise, shape) for g in self.rngs])
        return np.stack([g.random(shape) >= p.dropout for g in self.rngs])

    def _perturb(self, range_, valid, shape):
        """Apply range noise and dropout; return (range, valid, bearing noise or None)."""
        p = self.params
        bearing_noise = None
        if p.range_noise > 0:
            range_ = np.maximum(range_ + self._draw('range', shape), 0.0)
        if p.bearing_noise > 0:
            bearing_noise = self._draw('bearing', shape)
        if p.dropout > 0:
            valid = valid & self._draw('keep', shape)
        return range_, valid, bearing_noise

    def sense(self, poses, payload, alive, time):
        """
        Observations of all robots for one step.

        :param poses: (B, N, 3) ground truth [m, m, rad]
        :param payload: (B, N, P) what each robot broadcast last step
        :param alive: (B, N) bool: failed robots are not sensed
        :param time: sim time of the step [s]
        """
        p = self.params
        xy = poses[..., :2]
        theta = poses[..., 2]
        if self.dense:
            dx, dy, neighbour, valid = _neighbours_dense(xy, p.sensing_radius)
        else:
            dx, dy, neighbour, valid = _neighbours_tree(xy, p.sensing_radius)
        range_ = np.hypot(dx, dy)
        valid = valid & (range_ <= p.sensing_radius)
        valid = valid & np.take_along_axis(
            alive, neighbour.reshape(len(alive), -1), axis=1).reshape(valid.shape)
        bearing_noise = None
        if self.noisy:
            range_, valid, bearing_noise = self._perturb(range_, valid, range_.shape[1:])
        readings = GeometryReadings(dx, dy, theta, valid, range_, neighbour, payload,
                                    bearing_noise)
        # Beacons.
        lx = self.landmarks[:, None, :, 0] - xy[..., 0, None]
        ly = self.landmarks[:, None, :, 1] - xy[..., 1, None]
        l_range = np.hypot(lx, ly)
        l_valid = l_range <= p.landmark_range
        l_noise = None
        if self.noisy and lx.shape[-1] > 0:
            l_range, l_valid, l_noise = self._perturb(l_range, l_valid, l_range.shape[1:])
        l_bearing = np.arctan2(ly, lx) - theta[..., None]
        if l_noise is not None:
            l_bearing = l_bearing + l_noise
        return Observation(readings, l_range, wrap(l_bearing), l_valid, theta, time)
