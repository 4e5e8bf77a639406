# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Message <-> numpy conversions. The only module that reads or writes message fields.

Flat std_msgs/Float64MultiArray messages carry tables: dim[0] is the row axis (label 'rows',
size M), dim[1] the columns (label = the column names joined by ',', size C). `.data` is filled
from an array.array (far cheaper in Python than a list or a numpy array).
"""

from array import array

import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from swarm_polar.core.angles import quaternion_to_yaw, yaw_to_quaternion
from swarm_polar.core.observation import DenseReadings, Observation
from swarm_polar.core.timebase import stamp_seconds

RAB_COLUMNS = ('range', 'bearing', 'landmark')   # then the behaviour's payload columns
ROBOT = -1.0                                     # 'landmark' value of a robot reading


def table(values, columns, rows_label='rows'):
    """Float64MultiArray of an (M, C) float array with labelled columns."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    m, c = values.shape
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=rows_label, size=m, stride=m * c),
                      MultiArrayDimension(label=','.join(columns), size=c, stride=c)]
    msg.data = array('d', values.tobytes())
    return msg


def untable(msg, columns=None):
    """(M, C) array of a table message; checks the column count (and names if given)."""
    dims = msg.layout.dim
    if len(dims) != 2:
        msg_ = f'expected a 2-D table, got {len(dims)} dimensions'
        raise ValueError(msg_)
    m, c = dims[0].size, dims[1].size
    if columns is not None and c != len(columns):
        msg_ = f'expected {len(columns)} columns, got {c}'
        raise ValueError(msg_)
    data = np.frombuffer(msg.data, dtype=np.float64) if len(msg.data) else np.zeros(0)
    if data.size != m * c:
        msg_ = f'table of {m} x {c} has {data.size} values'
        raise ValueError(msg_)
    return data.reshape(m, c)


def vector(values):
    """Float64MultiArray of a 1-D float array (a robot's broadcast payload)."""
    values = np.ascontiguousarray(values, dtype=np.float64).ravel()
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='payload', size=len(values),
                                          stride=len(values))]
    msg.data = array('d', values.tobytes())
    return msg


def unvector(msg):
    """1-D array of a vector message."""
    return np.frombuffer(msg.data, dtype=np.float64) if len(msg.data) else np.zeros(0)


def rab_columns(behaviour):
    """Column names of a robot's rab table for a behaviour module."""
    return RAB_COLUMNS + tuple(behaviour.PAYLOAD)


def fill_imu(msg, theta, stamp):
    """Fill a sensor_msgs/Imu as a compass: orientation only, covariances per REP 145."""
    z, w = yaw_to_quaternion(theta)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.orientation.z, msg.orientation.w = float(z), float(w)
    # Orientation covariance unknown (all zeros); no angular velocity nor acceleration (-1).
    msg.angular_velocity_covariance[0] = -1.0
    msg.linear_acceleration_covariance[0] = -1.0
    return msg


def observation(rab, imu, behaviour):
    """
    Observation of one robot from its rab table and compass message.

    :param rab: (M, 3 + P) array: range, bearing, landmark (-1 for robots), payload
    :param imu: sensor_msgs/Imu
    :param behaviour: the behaviour module (its LANDMARKS and PAYLOAD)
    """
    p = len(behaviour.PAYLOAD)
    robots = rab[rab[:, 2] == ROBOT]
    lms = rab[rab[:, 2] != ROBOT]
    neighbours = DenseReadings(robots[:, 0], robots[:, 1], np.ones(len(robots), dtype=bool),
                               robots[:, 3:3 + p])
    n_lm = len(behaviour.LANDMARKS)
    l_range, l_bearing = np.zeros(n_lm), np.zeros(n_lm)
    l_valid = np.zeros(n_lm, dtype=bool)
    for row in lms:
        k = int(row[2])
        if 0 <= k < n_lm:
            l_range[k], l_bearing[k], l_valid[k] = row[0], row[1], True
    heading = quaternion_to_yaw(imu.orientation.z, imu.orientation.w)
    time = stamp_seconds(imu.header.stamp.sec, imu.header.stamp.nanosec)
    return Observation(neighbours, l_range, l_bearing, l_valid, heading, time)
