# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Message <-> numpy conversions: what the fields of each message mean. With wire.py (the same
messages as serialized bytes, for the hot per-robot topics) the only code that reads or writes
message fields.

Flat std_msgs/Float64MultiArray messages carry tables: dim[0] is the row axis (label 'rows',
size M), dim[1] the columns (label = the column names joined by ',', size C). `.data` is filled
from an array.array (far cheaper in Python than a list or a numpy array).
"""

from array import array

import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from swarm_polar import graph
from swarm_polar.core.angles import quaternion_to_yaw, yaw_to_quaternion
from swarm_polar.core.observation import DenseReadings, Observation
from swarm_polar.core.timebase import stamp_seconds


def table(values, columns, rows_label=graph.RAB_ROWS):
    """Float64MultiArray of an (M, C) float array with labelled columns."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    m, c = values.shape
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=rows_label, size=m, stride=m * c),
                      MultiArrayDimension(label=','.join(columns), size=c, stride=c)]
    msg.data = array('d', values.tobytes())
    return msg


def table_values(dims, data, columns=None):
    """
    (M, C) array of a table's data, checked against its dimensions.

    :param dims: [(label, size, stride)] of the message's layout
    :param data: its float64 data (1-D)
    :param columns: expected column names (their count is checked), or None
    :raises ValueError: not a 2-D table, wrong column count, or size mismatch
    """
    if len(dims) != 2:
        msg_ = f'expected a 2-D table, got {len(dims)} dimensions'
        raise ValueError(msg_)
    m, c = dims[0][1], dims[1][1]
    if columns is not None and c != len(columns):
        msg_ = f'expected {len(columns)} columns, got {c}'
        raise ValueError(msg_)
    if data.size != m * c:
        msg_ = f'table of {m} x {c} has {data.size} values'
        raise ValueError(msg_)
    return data.reshape(m, c)


def vector(values):
    """Float64MultiArray of a 1-D float array (a robot's broadcast payload)."""
    values = np.ascontiguousarray(values, dtype=np.float64).ravel()
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=graph.PAYLOAD_LABEL, size=len(values),
                                          stride=len(values))]
    msg.data = array('d', values.tobytes())
    return msg


def fill_imu(msg, theta, stamp):
    """Fill a sensor_msgs/Imu as a compass: orientation only, covariances per REP 145."""
    z, w = yaw_to_quaternion(theta)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.orientation.z, msg.orientation.w = float(z), float(w)
    # Orientation covariance unknown (all zeros); no angular velocity nor acceleration (-1).
    msg.angular_velocity_covariance[0] = -1.0
    msg.linear_acceleration_covariance[0] = -1.0
    return msg


def compass_reading(imu):
    """(z, w, sec, nanosec) of a compass message: all a robot keeps of it."""
    return (imu.orientation.z, imu.orientation.w, imu.header.stamp.sec,
            imu.header.stamp.nanosec)


def _neighbour_arrays(r_rows, per, g, m, p):
    """The (G, M) range, bearing, valid and (G, M, P) payload arrays of the robot rows
    (r_rows, in owner then table order; per: rows per owner, M the most)."""
    if len(r_rows) == g * m:   # every robot sensed M others (a gathered swarm): no gaps
        return (r_rows[:, 0].reshape(g, m).copy(), r_rows[:, 1].reshape(g, m).copy(),
                np.ones((g, m), dtype=bool), r_rows[:, 3:3 + p].reshape(g, m, p).copy())
    # where each row goes in the (G, M) arrays, flattened once for every column
    r_owner = np.repeat(np.arange(g), per)
    at = r_owner * m + (np.arange(len(r_rows)) - (np.cumsum(per) - per)[r_owner])
    range_, bearing = np.zeros((g, m)), np.zeros((g, m))
    valid, payload = np.zeros((g, m), dtype=bool), np.zeros((g, m, p))
    range_.ravel()[at], bearing.ravel()[at] = r_rows[:, 0], r_rows[:, 1]
    valid.ravel()[at] = True
    if p:
        payload.reshape(g * m, p)[at] = r_rows[:, 3:3 + p]
    return range_, bearing, valid, payload


def observations(rabs, compasses, behaviour):
    """
    One Observation of G robots (each row only its own readings), padded to the most readings.

    The shapes are the batch engine's (robots on the leading axis, padded readings marked
    invalid on the last), so one vectorised robot_step serves the robots of a process and gives
    each the bits it would get alone.
    :param rabs: G (M_k, 3 + P) arrays: range, bearing, landmark (-1 for robots), payload
    :param compasses: G compass_reading tuples
    :param behaviour: the behaviour module (its LANDMARKS and PAYLOAD)
    """
    p, n_lm, g = len(behaviour.PAYLOAD), len(behaviour.LANDMARKS), len(rabs)
    rows = np.concatenate(rabs) if g else np.zeros((0, len(graph.RAB_COLUMNS) + p))
    lengths = np.fromiter((len(rab) for rab in rabs), dtype=np.intp, count=g)
    robot = rows[:, 2] == graph.ROBOT_LANDMARK
    if robot.all():   # no beacon: each table's rows are its robot rows
        r_rows, per, b_rows, b_owner = rows, lengths, rows[:0], np.zeros(0, dtype=np.intp)
    else:
        owner = np.repeat(np.arange(g), lengths)   # whose reading each row is
        r_rows, per = rows[robot], np.bincount(owner[robot], minlength=g)
        b_rows, b_owner = rows[~robot], owner[~robot]
    # neighbours: the k-th robot row of robot i goes to column k of row i, in table order
    m = max(1, int(per.max()) if g else 0)
    range_, bearing, valid, payload = _neighbour_arrays(r_rows, per, g, m, p)
    # beacons: column 'landmark' is the index (truncated as int() does; others are ignored)
    j = np.trunc(b_rows[:, 2])
    known = np.isfinite(j) & (j >= 0) & (j < n_lm)
    b_rows, b_owner, j = b_rows[known], b_owner[known], j[known].astype(int)
    l_range, l_bearing = np.zeros((g, n_lm)), np.zeros((g, n_lm))
    l_valid = np.zeros((g, n_lm), dtype=bool)
    l_range[b_owner, j], l_bearing[b_owner, j] = b_rows[:, 0], b_rows[:, 1]
    l_valid[b_owner, j] = True
    z, w, sec, nanosec = (np.array(c) for c in zip(*compasses, strict=True))
    neighbours = DenseReadings(range_, bearing, valid, payload)
    return Observation(neighbours, l_range, l_bearing, l_valid, quaternion_to_yaw(z, w),
                       stamp_seconds(sec, nanosec))
