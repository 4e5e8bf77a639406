# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""StepBatch: robots evaluated together get, bit for bit, what each computes alone."""

import numpy as np
import pytest

from swarm_polar.core import behaviours
from swarm_polar.core.params import SwarmParams
from swarm_polar.nodes import convert, wire
from swarm_polar.nodes.robot import StepBatch


class FakeRobot:
    """What StepBatch needs of a RobotNode: params, behaviour, memory, reply()."""

    def __init__(self, params):
        self.params = params
        self.behaviour = behaviours.get(params.behaviour)
        self.memory = behaviours.initial_memory(params.behaviour, ())
        self.replies = []

    def reply(self, twist, payload, memory):
        """Keep the reply's numbers, read back from the bytes StepBatch serialized."""
        self.memory = memory
        values = np.zeros(0) if payload is None else wire.decode_array(payload)[1]
        self.replies.append(wire.decode_twist(twist) + (values,))


def readings(behaviour, g, m):
    """A random rab table of m robot readings (+ the beacons) and a compass reading."""
    b = behaviours.get(behaviour)
    rows = np.column_stack([g.uniform(0.5, 20, m), g.uniform(-3, 3, m), np.full(m, -1.0),
                            g.integers(0, 4, (m, len(b.PAYLOAD))).astype(float)])
    beacons = [[g.uniform(1, 30), g.uniform(-3, 3), k] + [0.0] * len(b.PAYLOAD)
               for k in range(len(b.LANDMARKS))]
    rab = np.vstack([rows] + ([np.array(beacons)] if beacons else []))
    theta = g.uniform(-3, 3)
    return rab, (np.sin(theta / 2), np.cos(theta / 2), 12, 340_000_000)


@pytest.mark.parametrize('behaviour', ['aggregation', 'rendezvous', 'flocking'])
def test_a_batch_gives_each_robot_what_it_computes_alone(behaviour):
    params = SwarmParams(behaviour=behaviour)
    g = np.random.default_rng(2)
    data = [readings(behaviour, g, m) for m in (0, 1, 3, 7, 7, 12)]   # ragged, one sees nobody
    alone = []
    for rab, compass in data:
        robot = FakeRobot(params)
        batch = StepBatch()
        batch.join(robot)
        batch.add(robot, rab, compass)            # a batch of one evaluates at once
        alone.append(robot.replies[0])
    robots = [FakeRobot(params) for _ in data]
    batch = StepBatch()
    for robot in robots:
        batch.join(robot)
    for robot, (rab, compass) in zip(robots[:-1], data[:-1], strict=True):
        batch.add(robot, rab, compass)
    assert all(not r.replies for r in robots)      # waits for the last robot
    batch.add(robots[-1], *data[-1])
    for robot, expected in zip(robots, alone, strict=True):
        v, omega, payload = robot.replies[0]
        assert (v, omega) == expected[:2]
        assert np.array_equal(payload, expected[2])
    moving = sum(r.replies[0][:2] != (0.0, 0.0) for r in robots)
    assert moving >= 2          # not a comparison of robots that all hold still


def test_partial_flush_and_a_robot_ahead():
    params = SwarmParams(behaviour='aggregation')
    g = np.random.default_rng(3)
    robots = [FakeRobot(params) for _ in range(3)]
    batch = StepBatch()
    for robot in robots:
        batch.join(robot)
    first = readings('aggregation', g, 4)
    batch.add(robots[0], *first)
    batch.add(robots[1], *readings('aggregation', g, 4))
    batch.flush()                                  # what the process loop does when idle
    assert [len(r.replies) for r in robots] == [1, 1, 0] and not batch.ready
    batch.add(robots[0], *first)
    batch.add(robots[0], *first)                   # its next step before the others: flush
    assert len(robots[0].replies) == 2 and len(batch.ready) == 1
    assert robots[0].replies[1][:2] == robots[0].replies[0][:2]
    assert convert.observations([first[0]], [first[1]], behaviours.get('aggregation')) \
        .neighbours.range.shape == (1, 4)


@pytest.mark.parametrize('behaviour', ['aggregation', 'rendezvous', 'flocking'])
def test_tables_of_equal_length_fill_the_arrays_as_ragged_ones_do(behaviour):
    # Robots that all sense M others (a gathered swarm) take the rows as they are; with one
    # robot that senses fewer, every row is placed one by one. The arrays must agree.
    b = behaviours.get(behaviour)
    g = np.random.default_rng(4)
    equal = [readings(behaviour, g, 5) for _ in range(4)]
    short = readings(behaviour, g, 2)
    whole = convert.observations(*zip(*equal, strict=True), b)
    ragged = convert.observations(*zip(*equal, short, strict=True), b)
    for name in ('range', 'bearing', 'valid', 'payload'):
        got, placed = getattr(whole.neighbours, name), getattr(ragged.neighbours, name)
        assert got.flags.c_contiguous and got.dtype == placed.dtype
        assert np.array_equal(got, placed[:4])
    assert whole.neighbours.valid.all() and not ragged.neighbours.valid[4].all()
    assert np.array_equal(whole.landmark_range, ragged.landmark_range[:4])
