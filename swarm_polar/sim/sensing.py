# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The sensing model shared by the batch engine and the ROS world node.

From ground truth it builds what each robot's range-and-bearing board and compass report:
for robot i and neighbour j within the sensing radius,

    range   = |p_j - p_i| (+ noise)                     [m]
    bearing = wrap(atan2(y_j - y_i, x_j - x_i) - theta_i) (+ noise)    [rad, robot frame]
    payload = what j broadcast in the previous step

and the same for beacons within `landmark_range`. The compass reports the heading as decoded
from an Imu quaternion (angles.compass). Failed robots are not sensed. Noise and
dropout (off by default) come from the run's seeded sensing stream.

Readings come in one of three representations (core.observation.Readings), chosen per step:
- `AllPairsReadings`: (B, N, N) arrays, reading j of robot i is robot j: small swarms
  (kernels.ALL_PAIRS_MAX robots at most) or an infinite radius;
- `KernelReadings`: the numba kernels select nearest, farthest and predecessor straight from
  the positions (all pairs, or cell lists above ALL_PAIRS_MAX robots with a finite radius),
  building the arrays only if a behaviour asks for them: whenever numba is installed and the
  readings are exact (no noise or dropout);
- `NeighbourListReadings`: padded cKDTree neighbour lists (B, N, M), M the largest neighbour
  count of the step: large swarms without numba or with noise.
All give the same readings, to the bit (test_kernels, test_engine).
"""

import math
from typing import Any

import numpy as np
from scipy.spatial import cKDTree
from numpy.typing import ArrayLike

from swarm_polar.core.angles import compass, wrap
from swarm_polar.core.observation import Observation, Readings, take_last
from swarm_polar.sim import kernels
from swarm_polar.sim.rows import per_row
from swarm_polar.sim.scenarios import rng, STREAM_SENSING

TREE_SLACK = kernels.SLACK  # the tree query reaches this much further; the exact test is ours


class _GeometryReadings(Readings):
    """
    Readings of a batch (B, N, M), bearings and payloads computed on demand from geometry.

    Subclasses say where reading m of robot i comes from: `_delta` (x_j - x_i, y_j - y_i) and
    `_sensed` (which robot j it is).
    """

    def __init__(self, *, theta, payload, bearing_noise=None):
        """
        :param theta: (B, N) headings [rad]
        :param payload: (B, N, P) broadcasts of the previous step
        :param bearing_noise: (B, N, M) or None
        """
        self.theta, self.source, self.noise = theta, payload, bearing_noise

    def _delta(self, axis, index=None):
        """x_j - x_i (axis 0) or y_j - y_i (axis 1) of reading `index`, or of all readings."""
        raise NotImplementedError

    def _sensed(self, index):
        """Robot j of reading `index` (B, N)."""
        raise NotImplementedError

    def _robot_of(self, b, i, m):
        """Robot j of readings (b, i, m)."""
        raise NotImplementedError

    def _pair_delta(self, b, i, m):
        """(x_j - x_i, y_j - y_i) of readings (b, i, m)."""
        raise NotImplementedError

    def _bearing(self, dx, dy, theta, noise):
        b = np.arctan2(dy, dx) - theta
        if noise is not None:
            b = b + noise
        return wrap(b)

    def bearing_at(self, index):
        """Bearing of reading `index` (B, N)."""
        noise = None if self.noise is None else take_last(self.noise, index)
        return self._bearing(self._delta(0, index), self._delta(1, index), self.theta, noise)

    def bearing_all(self):
        """Bearings of all readings (B, N, M)."""
        return self._bearing(self._delta(0), self._delta(1), self.theta[..., None], self.noise)

    def payload_at(self, index):
        """Payload (B, N, P) of reading `index`."""
        j = self._sensed(index)
        b = np.arange(len(self.source))[:, None]
        return self.source[b, j]

    def within(self, limit: float) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
        """As Readings.within, with the bearings of these readings only."""
        b, i, m = np.nonzero(self.valid & (self.range <= limit))
        return (b, i), self.range[b, i, m], self._bearings_of(b, i, m)

    def _bearings_of(self, b, i, m):
        """Bearings of readings (b, i, m) (index arrays, or swarm b and arrays)."""
        dx, dy = self._pair_delta(b, i, m)
        noise = None if self.noise is None else self.noise[b, i, m]
        return self._bearing(dx, dy, self.theta[b, i], noise)

    def listed(self, b=0):
        """
        Swarm b's valid readings one after the other, robot by robot, in column order (what
        the world sends each robot): (owner (K,), range (K,), bearing (K,), payload (K, P)).
        The values of range/bearing_all()/payload_all()[b][valid[b]], with the bearings and
        payloads computed for these readings only.
        """
        i, m = np.nonzero(self.valid[b])
        return (i, self.range[b][i, m], self._bearings_of(b, i, m),
                self.source[b][self._robot_of(b, i, m)])


class AllPairsReadings(_GeometryReadings):
    """All pairs: reading j of robot i is robot j (M = N), range and valid given as arrays."""

    def __init__(self, *, xy, theta, valid, range_, payload, bearing_noise=None, fast=False,
                 dx=None, dy=None):
        """
        :param xy: (B, N, 2) positions [m]
        :param valid: (B, N, N) bool
        :param range_: (B, N, N) [m]
        :param fast: select nearest and farthest with the numba kernels (large batches)
        :param dx: (B, N, N) x_j - x_i [m], or None to compute it from xy (and dy)
        """
        super().__init__(theta=theta, payload=payload, bearing_noise=bearing_noise)
        self.xy, self.dx, self.dy = xy, dx, dy
        self._valid, self._range = valid, range_
        self.fast = fast
        self.selection = None

    @property
    def range(self) -> np.ndarray:
        """Ranges (B, N, N) [m]."""
        return self._range

    @property
    def valid(self) -> np.ndarray:
        """Validity (B, N, N) of each reading."""
        return self._valid

    def _delta(self, axis, index=None):
        stored = self.dx if axis == 0 else self.dy
        if stored is not None:
            return stored if index is None else take_last(stored, index)
        c = self.xy[..., axis]                                   # (B, N)
        if index is None:
            return c[:, None, :] - c[:, :, None]
        return np.take_along_axis(c, np.broadcast_to(index, c.shape), axis=1) - c

    def _sensed(self, index):
        return index

    def _robot_of(self, b, i, m):
        return m

    def _pair_delta(self, b, i, m):
        """(x_j - x_i, y_j - y_i) of readings (b, i, m) (arrays, or swarm b and arrays)."""
        if self.dx is not None:
            return self.dx[b, i, m], self.dy[b, i, m]
        x, y = self.xy[b, m, 0] - self.xy[b, i, 0], self.xy[b, m, 1] - self.xy[b, i, 1]
        return x, y

    def nearest_farthest(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """As Readings.nearest_farthest, in one fused pass with the kernels."""
        if self.selection is None:
            if not self.fast:
                return super().nearest_farthest()
            self.selection = kernels.nearest_farthest(self._range, self._valid)
        return self.selection

    def payload_all(self, column: int) -> np.ndarray:
        """Payload column of all readings (B, N, N)."""
        src = self.source[..., column]
        return np.broadcast_to(src[:, None, :], self.valid.shape)


class KernelReadings(AllPairsReadings):
    """
    Readings the numba kernels answer straight from the positions (all pairs, or cell lists
    for a large swarm with a finite radius): the (B, N, N) arrays are built only if a
    behaviour asks for them, and the selected readings' ranges are computed with the same
    formula, so the values are the same bits.
    """

    def __init__(self, *, xy, theta, payload, radius, alive):
        """
        :param radius: sensing radius [m] (inf allowed), a scalar or one per swarm (B,)
        :param alive: (B, N) bool: failed robots are not sensed
        """
        super().__init__(xy=xy, theta=theta, valid=None, range_=None, payload=payload,
                         fast=True)
        self.radius, self.alive = radius, alive

    def _build(self):
        self._range, self._valid, selection = kernels.dense_sensing(self.xy, self.radius,
                                                                    self.alive)
        self.selection = self.selection or selection

    @property
    def range(self) -> np.ndarray:
        """Ranges (B, N, N) [m], built on first use."""
        if self._range is None:
            self._build()
        return self._range

    @property
    def valid(self) -> np.ndarray:
        """Validity (B, N, N), built on first use."""
        if self._valid is None:
            self._build()
        return self._valid

    def listed(self, b: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """As _GeometryReadings.listed, from neighbour lists while the arrays are not built
        (the world's rab tables at N = 1000: ~3x cheaper than the N x N arrays), the
        bearings computed in the same kernel."""
        if self._range is not None:
            return super().listed(b)
        radius = np.broadcast_to(np.asarray(self.radius, dtype=float), (len(self.xy),))[b]
        i, m, range_, bearing = kernels.neighbour_lists(self.xy[b], self.theta[b], radius,
                                                        self.alive[b])
        return i, range_, bearing, self.source[b][m]

    def range_at(self, index: ArrayLike) -> np.ndarray:
        """Range [m] of reading `index`, from the geometry while the arrays are not built."""
        if self._range is None:
            return distance(self._delta(0, index), self._delta(1, index))
        return take_last(self._range, index)

    def nearest_farthest(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(near, far, seen) from the kernels' search."""
        if self.selection is None and self._range is None:
            self.selection = kernels.select(self.xy, self.radius, self.alive)
        return super().nearest_farthest()

    def within(self, limit: float) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
        """As Readings.within; while the arrays are not built, the compiled neighbour lists of
        each swarm (the ranges and bearings a robot's own `rab` table holds, to the bit)."""
        if self._range is not None:
            return super().within(limit)
        reach = np.minimum(limit, np.broadcast_to(self.radius, (len(self.xy),)))
        if kernels.AVAILABLE and np.isfinite(reach).all():
            return kernels.readings_within(self.xy, self.theta, reach, self.alive)
        b, i, j = _pairs_batch(self.xy, reach)              # each pair once, i < j
        dx, dy = self._pair_delta(b, i, j)
        range_ = distance(dx, dy)        # the same bits for j -> i: (-dx)^2 = dx^2
        near = range_ <= reach[b]
        b, i, j, dx, dy, range_ = b[near], i[near], j[near], dx[near], dy[near], range_[near]
        b, i, j = np.concatenate([b, b]), np.concatenate([i, j]), np.concatenate([j, i])
        dx, dy, range_ = np.concatenate([dx, -dx]), np.concatenate([dy, -dy]), np.tile(range_, 2)
        keep = self.alive[b, j]
        b, i, range_ = b[keep], i[keep], range_[keep]
        return (b, i), range_, self._bearing(dx[keep], dy[keep], self.theta[b, i], None)

    def first_with(self, column: int, value: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """As Readings.first_with, in one fused pass while the arrays are not built."""
        if self._range is None:
            return kernels.first_with(self.xy, self.radius, self.alive,
                                      self.source[..., column], value)
        return super().first_with(column, value)


class NeighbourListReadings(_GeometryReadings):
    """Padded neighbour lists: reading m of robot i is robot neighbour[b, i, m]."""

    def __init__(self, *, dx, dy, neighbour, theta, valid, range_, payload, bearing_noise=None):
        """
        :param dx: (B, N, M) x_j - x_i [m, world frame]
        :param dy: (B, N, M) y_j - y_i [m]
        :param neighbour: (B, N, M) index j of each reading
        :param valid: (B, N, M) bool
        :param range_: (B, N, M) [m]
        """
        super().__init__(theta=theta, payload=payload, bearing_noise=bearing_noise)
        self.dx, self.dy, self.neighbour = dx, dy, neighbour
        self.range, self.valid = range_, valid

    def _delta(self, axis, index=None):
        stored = self.dx if axis == 0 else self.dy
        return stored if index is None else take_last(stored, index)

    def _sensed(self, index):
        return take_last(self.neighbour, index)

    def _robot_of(self, b, i, m):
        return self.neighbour[b, i, m]

    def _pair_delta(self, b, i, m):
        return self.dx[b, i, m], self.dy[b, i, m]

    def payload_all(self, column: int) -> np.ndarray:
        """Payload column of all readings (B, N, M)."""
        src = self.source[..., column]
        return src[np.arange(len(src))[:, None, None], self.neighbour]


def _neighbours_dense(xy):
    """All pairs: (dx, dy, None, valid) with dx[b, i, j] = x_j - x_i and valid = (i != j)."""
    n = xy.shape[1]
    x, y = xy[..., 0], xy[..., 1]
    dx = x[:, None, :] - x[:, :, None]
    dy = y[:, None, :] - y[:, :, None]
    return dx, dy, None, ~np.eye(n, dtype=bool)[None]


def _tree_pairs(xy, radius):
    """(K, 2) pairs i < j of one swarm's positions (N, 2) within a little more than `radius`
    (a cKDTree's own rounding must not drop a pair the exact test d <= r keeps), unordered."""
    return cKDTree(xy).query_pairs(radius * (1.0 + TREE_SLACK), output_type='ndarray')


def _directed_pairs(xy, radius):
    """(i, j) of every ordered pair of one swarm's positions (N, 2) of _tree_pairs."""
    pairs = _tree_pairs(xy, radius)
    return (np.concatenate([pairs[:, 0], pairs[:, 1]]),
            np.concatenate([pairs[:, 1], pairs[:, 0]]))


def _pairs_batch(xy, radius):
    """(b, i, j) of every pair i < j of B swarms' positions (B, N, 2) within a little more than
    radius[b] (unordered), from a cKDTree per swarm."""
    found = []
    for k in range(len(xy)):
        pairs = _tree_pairs(xy[k], radius[k])
        found.append((np.full(len(pairs), k), pairs[:, 0], pairs[:, 1]))
    return tuple(np.concatenate(parts).astype(np.intp) for parts in zip(*found, strict=True))


def _neighbours_tree(xy, radius):
    """
    Padded neighbour lists (B, N, M) from a cKDTree per swarm, columns in index order.

    :param radius: sensing radius [m], a scalar or one per swarm (B,)
    """
    b, n, _ = xy.shape
    radius = np.broadcast_to(radius, (b,))
    lists = []
    for k in range(b):
        i, j = _directed_pairs(xy[k], radius[k])   # then the exact test, as all pairs do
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


def distance(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """Range sqrt(dx^2 + dy^2) [m]: the one formula both engines use for every reading."""
    d = dx * dx
    d += dy * dy
    return np.sqrt(d, out=d)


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
        # A scalar, or (B,) when the rows of the batch differ in it (sim/rows.py).
        self.radius = radius = per_row(params, 'sensing_radius')
        self.dense = bool(np.isinf(radius).any()) or params.robots <= kernels.ALL_PAIRS_MAX
        self.fast = self.dense and kernels.worth(len(self.rngs), params.robots)
        self.last = None   # (xy, alive, readings) of the last lazy step

    def take(self, rows: np.ndarray, params: Any) -> None:
        """Keep the given rows' beacons, noise streams and radii (World.take)."""
        self.params = params
        self.landmarks = self.landmarks[rows]
        self.rngs = [self.rngs[k] for k in rows]
        self.radius = per_row(params, 'sensing_radius')
        self.fast = self.dense and kernels.worth(len(self.rngs), params.robots)
        self.last = None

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

    def _pairs(self, xy, alive):
        """(dx, dy, neighbour, valid, range) of the robot readings, with numpy (and scipy)."""
        if self.dense:
            dx, dy, neighbour, valid = _neighbours_dense(xy)
        else:
            dx, dy, neighbour, valid = _neighbours_tree(xy, self.radius)
        range_ = distance(dx, dy)
        if np.ndim(self.radius):
            valid = valid & (range_ <= self.radius[:, None, None])
        elif not math.isinf(self.radius):
            valid = valid & (range_ <= self.radius)
        if not alive.all():
            if neighbour is None:
                valid = valid & alive[:, None, :]
            else:
                valid = valid & alive[np.arange(len(alive))[:, None, None], neighbour]
        return dx, dy, neighbour, valid, range_

    def _lazy(self):
        """
        Whether this step's readings are computed by the numba kernels straight from the
        positions (all pairs, or cell lists for a large swarm with a finite radius), building
        the pair arrays only if something asks for them. Only speed depends on it: both paths
        keep the same readings (test_kernels).
        """
        if self.noisy:       # noise and dropout change the readings: they need the arrays
            return False
        return self.fast if self.dense else kernels.AVAILABLE

    def _readings(self, xy, theta, payload, alive):
        """The robot readings of one step, in the representation that fits (module doc)."""
        if self._lazy():
            readings = KernelReadings(xy=xy, theta=theta, payload=payload,
                                      radius=self.radius, alive=alive)
            if self.last is not None and np.array_equal(self.last[0], xy) \
                    and np.array_equal(self.last[1], alive):
                # Nobody moved (a gathered rendezvous swarm at rest): the same positions give
                # the same nearest and farthest readings, so they are not searched again.
                readings.selection = self.last[2].selection
            self.last = (xy.copy(), np.array(alive, copy=True), readings)
            return readings
        if self.fast:
            range_, valid, _ = kernels.dense_sensing(xy, self.radius, alive)
            dx = dy = neighbour = None
        else:
            dx, dy, neighbour, valid, range_ = self._pairs(xy, alive)
        valid = np.broadcast_to(valid, range_.shape)
        noise = None
        if self.noisy:
            range_, valid, noise = self._perturb(range_, valid, range_.shape[1:])
        if neighbour is not None:
            return NeighbourListReadings(dx=dx, dy=dy, neighbour=neighbour, theta=theta,
                                         valid=valid, range_=range_, payload=payload,
                                         bearing_noise=noise)
        return AllPairsReadings(xy=xy, theta=theta, valid=valid, range_=range_,
                                payload=payload, bearing_noise=noise, fast=self.fast,
                                dx=dx, dy=dy)

    def sense(self, poses: ArrayLike, payload: np.ndarray, alive: np.ndarray,
              time: float) -> Observation:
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
        readings = self._readings(xy, theta, payload, alive)
        # Beacons.
        lx = self.landmarks[:, None, :, 0] - xy[..., 0, None]
        ly = self.landmarks[:, None, :, 1] - xy[..., 1, None]
        l_range = distance(lx, ly)
        l_valid = l_range <= p.landmark_range
        l_noise = None
        if self.noisy and lx.shape[-1] > 0:
            l_range, l_valid, l_noise = self._perturb(l_range, l_valid, l_range.shape[1:])
        l_bearing = np.arctan2(ly, lx) - theta[..., None]
        if l_noise is not None:
            l_bearing = l_bearing + l_noise
        return Observation(readings, l_range, wrap(l_bearing), l_valid, compass(theta), time)
