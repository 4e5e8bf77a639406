# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
What one robot senses in one step, in its own frame.

A robot's range-and-bearing (RAB) board gives, for every neighbour in sensing range, its range
[m], its bearing [rad, robot frame, wrapped] and the payload that neighbour broadcast in the
previous step. Beacons (landmarks) are sensed the same way. The compass gives the heading
[rad, world frame].

Arrays are padded to M readings along the last axis, with a `valid` mask, so the same behaviour
code serves one robot (shape (M,)) and a batch of swarms (shape (B, N, M)). Behaviours read the
range of every reading but the bearing and payload only of the readings they select
(`bearing_at`, `payload_at`); the batch engine uses that to compute bearings only where needed.
Both engines compute a bearing with the same elementwise formula, so they agree to round-off.
"""

import dataclasses
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

_FAR_AWAY = 1e300   # added to (subtracted from) invalid ranges in nearest_farthest


def take_last(values: ArrayLike, index: ArrayLike) -> np.ndarray:
    """values[..., index] for an index array of the leading shape: (..., M) -> (...)."""
    index = np.asarray(index)
    if index.ndim == 0:
        return values[..., index]
    m = values.shape[-1]
    flat = np.broadcast_to(values, index.shape + (m,)).reshape(-1, m)
    return flat[np.arange(flat.shape[0]), index.reshape(-1)].reshape(index.shape)


class Readings:
    """Padded RAB readings of neighbours: range and valid as arrays, bearing/payload on demand."""

    range: np.ndarray
    valid: np.ndarray

    def bearing_at(self, index: ArrayLike) -> np.ndarray:
        """Bearing [rad] of reading `index` (shape of the leading axes)."""
        raise NotImplementedError

    def payload_at(self, index: ArrayLike) -> np.ndarray:
        """Payload (..., P) of reading `index`."""
        raise NotImplementedError

    def bearing_all(self) -> np.ndarray:
        """Bearings of all readings (..., M)."""
        raise NotImplementedError

    def payload_all(self, column: int) -> np.ndarray:
        """Payload column `column` of all readings (..., M)."""
        raise NotImplementedError

    def nearest_farthest(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Indices of the nearest and farthest valid reading, and whether any reading is valid.

        Each a (...) array; of equal ranges the first is taken. Branch-free: invalid ranges
        get a huge penalty added (subtracted) instead of an np.where copy.
        """
        valid = self.valid
        penalty = np.multiply(~valid, _FAR_AWAY)
        near = np.argmin(self.range + penalty, axis=-1)
        np.subtract(self.range, penalty, out=penalty)
        far = np.argmax(penalty, axis=-1)
        return near, far, valid.any(axis=-1)

    def first_with(self, column: int, value: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """
        Index of the first valid reading whose payload `column` equals `value`, and whether
        there is one: two (...) arrays (value has the leading shape).
        """
        match = self.valid & (self.payload_all(column) == np.asarray(value)[..., None])
        return np.argmax(match, axis=-1), match.any(axis=-1)

    def range_at(self, index: ArrayLike) -> np.ndarray:
        """Range [m] of reading `index` (shape of the leading axes)."""
        return take_last(self.range, index)

    def point_at(self, index: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Position (x, y) [m, robot frame] of reading `index`."""
        r = self.range_at(index)
        b = self.bearing_at(index)
        return r * np.cos(b), r * np.sin(b)

    def within(self, limit: float) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray]:
        """
        The valid readings with range <= limit [m]: (owner, range (K,), bearing (K,)), owner a
        tuple of index arrays into the leading axes (whose reading each one is).
        """
        *owner, m = np.nonzero(self.valid & (self.range <= limit))
        index = (*owner, m)
        return tuple(owner), self.range[index], self.bearing_all()[index]

    def points_all(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (x, y) [m, robot frame] of all readings, each (..., M)."""
        b = self.bearing_all()
        return self.range * np.cos(b), self.range * np.sin(b)


class DenseReadings(Readings):
    """Readings held as plain arrays (what a robot node builds from its `rab` message)."""

    def __init__(self, range_, bearing, valid, payload):
        """
        Wrap readings arrays; M = 0 is padded to one invalid reading.

        :param range_: (..., M) [m]
        :param bearing: (..., M) [rad, robot frame]
        :param valid: (..., M) bool
        :param payload: (..., M, P)
        """
        range_ = np.asarray(range_, dtype=float)
        if range_.shape[-1] == 0:
            lead = range_.shape[:-1]
            p = np.shape(payload)[-1]
            range_ = np.zeros(lead + (1,))
            bearing = np.zeros(lead + (1,))
            valid = np.zeros(lead + (1,), dtype=bool)
            payload = np.zeros(lead + (1, p))
        self.range = range_
        self.bearing = np.asarray(bearing, dtype=float)
        self.valid = np.asarray(valid, dtype=bool)
        self.payload = np.asarray(payload, dtype=float)

    def bearing_at(self, index: ArrayLike) -> np.ndarray:
        """Bearing [rad] of reading `index`."""
        return take_last(self.bearing, index)

    def payload_at(self, index: ArrayLike) -> np.ndarray:
        """Payload (..., P) of reading `index`."""
        idx = np.expand_dims(np.expand_dims(index, -1), -1)
        return np.take_along_axis(self.payload, idx, axis=-2)[..., 0, :]

    def bearing_all(self) -> np.ndarray:
        """Bearings of all readings (..., M)."""
        return self.bearing

    def payload_all(self, column: int) -> np.ndarray:
        """Payload column of all readings (..., M)."""
        return self.payload[..., column]


@dataclasses.dataclass(frozen=True)
class Observation:
    """
    Everything one robot (or a batch of robots) knows in one step.

    :ivar neighbours: RAB readings of other robots
    :ivar landmark_range: (..., L) range of each beacon [m]
    :ivar landmark_bearing: (..., L) bearing of each beacon [rad, robot frame]
    :ivar landmark_valid: (..., L) whether each beacon was sensed
    :ivar heading: (...) compass heading [rad, world frame]
    :ivar time: sim time of the step [s]
    """

    neighbours: Readings
    landmark_range: np.ndarray
    landmark_bearing: np.ndarray
    landmark_valid: np.ndarray
    heading: np.ndarray
    time: float


@dataclasses.dataclass(frozen=True)
class Decision:
    """
    What a behaviour decides in one step, before the posture law.

    :ivar goal_x: (...) goal point in the robot frame [m]
    :ivar goal_y: (...) [m]
    :ivar theta_d: (...) goal orientation [rad, world frame]
    :ivar gain: (...) multiplier of the posture law (1 except for rendezvous)
    :ivar hold: (...) bool: stop (v = omega = 0) instead of regulating
    :ivar payload: (..., P) what the robot broadcasts on its RAB channel this step
    :ivar memory: (..., K) the robot's internal state for the next step
    """

    goal_x: np.ndarray
    goal_y: np.ndarray
    theta_d: np.ndarray
    gain: np.ndarray
    hold: np.ndarray
    payload: np.ndarray
    memory: np.ndarray


class SwarmState(Protocol):
    """
    What a behaviour's timing tracker reads after each step: the batch engine (a World), or
    the spawner's monitor for a ROS run.

    :ivar poses: (B, N, 3) ground truth [m, m, rad]
    :ivar alive: (B, N) bool
    :ivar time: sim time [s]
    :ivar memory: (B, N, K) the robots' memory, or None where it is not known (a ROS run)
    """

    poses: np.ndarray
    alive: np.ndarray
    time: float
    memory: np.ndarray | None
