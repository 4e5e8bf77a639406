# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The numba kernels give bit for bit what the numpy path gives (so ROS == batch holds)."""

import math

import numpy as np
import pytest

from swarm_polar.core.observation import DenseReadings
from swarm_polar.core.params import SwarmParams
from swarm_polar.sim import kernels
from swarm_polar.sim.engine import BatchEngine
from swarm_polar.sim.sensing import SensingModel


def test_numba_is_there_so_the_fast_path_is_what_runs():
    assert kernels.AVAILABLE
    p = SwarmParams(robots=100)
    assert SensingModel(p, range(32), np.zeros((32, 0, 2))).fast
    assert not SensingModel(p, range(1), np.zeros((1, 0, 2))).fast   # the world node's case


@pytest.mark.parametrize('radius', [5.0, 20.0, math.inf])
def test_dense_sensing_equals_the_numpy_readings(radius):
    g = np.random.default_rng(3)
    xy = g.uniform(0.0, 40.0, size=(6, 50, 2))
    xy[:, 10] = xy[:, 11]                      # two robots on the same spot: equal ranges
    xy[:, 20, 0] = xy[:, 21, 0] + 3.0          # and pairs at exactly the same distance
    xy[:, 20, 1] = xy[:, 21, 1]
    xy[:, 22, 0] = xy[:, 21, 0] - 3.0
    xy[:, 22, 1] = xy[:, 21, 1]
    alive = g.random((6, 50)) > 0.1
    params = SwarmParams(robots=50, sensing_radius=radius)
    model = SensingModel(params, range(6), np.zeros((6, 0, 2)))
    dx, dy, _, valid, range_ = model._pairs(xy, alive)
    got_range, got_valid, (near, far, seen) = kernels.dense_sensing(xy, radius, alive)
    assert np.array_equal(got_range, range_)
    assert np.array_equal(got_valid, np.broadcast_to(valid, range_.shape))
    ref_near, ref_far, ref_seen = DenseReadings(range_, np.zeros_like(range_), got_valid,
                                                np.zeros(range_.shape + (0,))).nearest_farthest()
    assert np.array_equal(seen, ref_seen) and seen.any() and (~seen).any() == (radius < 10)
    assert np.array_equal(near[seen], ref_near[seen])
    assert np.array_equal(far[seen], ref_far[seen])
    again = kernels.nearest_farthest(range_, got_valid)
    for a, b in zip(again, (near, far, seen), strict=True):
        assert np.array_equal(a[seen], b[seen])


@pytest.mark.parametrize('behaviour', ['aggregation', 'rendezvous', 'flocking'])
@pytest.mark.parametrize('noisy', [False, True])
def test_engine_with_and_without_kernels_is_bit_identical(monkeypatch, behaviour, noisy):
    extra = {'dropout': 0.1, 'range_noise': 0.05, 'bearing_noise': 0.02} if noisy else {}
    p = SwarmParams(behaviour=behaviour, robots=30, iterations=300,
                    sensing_radius=math.inf if behaviour == 'flocking' else 20.0, **extra)
    monkeypatch.setattr(kernels, 'MIN_PAIRS', 0)       # the kernels even for this small case
    finals = []
    for available in (True, False):
        monkeypatch.setattr(kernels, 'AVAILABLE', available)
        engine = BatchEngine(p, seeds=range(3))
        engine.run(failures={100: [3, 7]})
        finals.append(engine.poses.copy())
    assert np.array_equal(finals[0], finals[1])
    assert np.abs(finals[0] - BatchEngine(p, seeds=range(3)).poses).max() > 1.0   # it moved


@pytest.mark.parametrize('grid', [False, True])
def test_select_and_first_with_equal_the_numpy_readings(monkeypatch, grid):
    if grid:        # cell lists for a finite radius even at this size
        monkeypatch.setattr(kernels, 'ALL_PAIRS_MAX', 0)
    g = np.random.default_rng(5)
    xy = np.round(g.uniform(0.0, 30.0, size=(4, 60, 2)), 1)    # a coarse grid: many ties
    alive = g.random((4, 60)) > 0.1
    column = g.integers(0, 6, size=(4, 60)).astype(float)
    value = g.integers(0, 6, size=(4, 60)).astype(float)
    for radius in (4.0, math.inf):
        range_, valid, _ = kernels.dense_sensing(xy, radius, alive)
        ref = DenseReadings(range_, np.zeros_like(range_), valid,
                            np.broadcast_to(column[:, None, :, None], range_.shape + (1,)))
        near, far, seen = kernels.select(xy, radius, alive)
        r_near, r_far, r_seen = ref.nearest_farthest()
        assert np.array_equal(seen, r_seen)
        assert np.array_equal(near[seen], r_near[seen]) and np.array_equal(far[seen], r_far[seen])
        index, found = kernels.first_with(xy, radius, alive, column, value)
        r_index, r_found = ref.first_with(0, value)
        assert np.array_equal(found, r_found) and found.any()
        assert (~found).any() == math.isfinite(radius)
        assert np.array_equal(index[found], r_index[found])


@pytest.mark.parametrize('behaviour', ['aggregation', 'rendezvous', 'flocking'])
@pytest.mark.parametrize('workspace', [12.0, 60.0])
def test_large_swarm_cell_lists_equal_the_tree(monkeypatch, behaviour, workspace):
    # 450 robots (above ALL_PAIRS_MAX) with a 5 m radius, crowded (12 x 12 m: the busiest robot
    # senses most of the swarm) or sparse (60 x 60 m): the kernels' cell lists, every step,
    # give bit for bit what the cKDTree path gives.
    p = SwarmParams(behaviour=behaviour, robots=450, iterations=60, workspace=workspace,
                    sensing_radius=5.0)
    calls = []
    select, first_with = kernels.select, kernels.first_with
    monkeypatch.setattr(kernels, 'select', lambda *a: calls.append(1) or select(*a))
    monkeypatch.setattr(kernels, 'first_with', lambda *a: calls.append(1) or first_with(*a))
    finals = []
    for available in (True, False):
        monkeypatch.setattr(kernels, 'AVAILABLE', available)
        engine = BatchEngine(p, seeds=[0, 1])
        assert not engine.sensing.dense
        engine.run(failures={20: [5, 6]})
        finals.append(engine.poses.copy())
    assert len(calls) >= 30                # the steps in which some robot moved
    assert np.array_equal(finals[0], finals[1])
    assert np.abs(finals[0] - BatchEngine(p, seeds=[0, 1]).poses).max() > 1.0   # it moved


def test_a_swarm_at_rest_is_not_searched_again():
    p = SwarmParams(behaviour='rendezvous', robots=450, workspace=12.0, sensing_radius=5.0)
    g = np.random.default_rng(8)
    poses = np.concatenate([g.uniform(0, 12, (1, 450, 2)), g.uniform(-3, 3, (1, 450, 1))], -1)
    alive, payload = np.ones((1, 450), dtype=bool), np.zeros((1, 450, 0))
    model = SensingModel(p, [0], np.zeros((1, 1, 2)))
    first = model.sense(poses, payload, alive, 0.0).neighbours.nearest_farthest()
    turned = poses.copy()
    turned[..., 2] += 1.0                      # headings change nothing of the selection
    assert model.sense(turned, payload, alive, 0.22).neighbours.nearest_farthest() is first
    for change in ('moved', 'failed'):
        now_poses, now_alive = poses.copy(), alive.copy()
        if change == 'moved':                  # robot 3 next to robot 10: its new nearest
            now_poses[0, 3, :2] = poses[0, 10, :2] + 1e-3
        else:                                  # robot 0's nearest fails
            now_alive[0, first[0][0, 0]] = False
        got = model.sense(now_poses, payload, now_alive, 0.44).neighbours.nearest_farthest()
        fresh = kernels.select(now_poses[..., :2], 5.0, now_alive)
        assert got is not first
        assert all(np.array_equal(a, b) for a, b in zip(got, fresh, strict=True))
        assert any(not np.array_equal(a, b) for a, b in zip(got, first, strict=True))
        model.sense(poses, payload, alive, 0.66)   # back at rest for the next change


def test_the_compiled_wrap_has_the_bits_of_angles_wrap():
    # every branch of the kernel's wrap (within a turn, a turn above, below 0) and its edges
    from swarm_polar.core.angles import wrap
    from swarm_polar.sim import _jit
    turn = 2.0 * math.pi
    edges = np.array([0.0, -0.0, math.pi, -math.pi, turn, -turn, 2 * turn, 3 * turn, -3 * turn,
                      1e300, -1e300, math.inf, -math.inf, math.nan])
    near = np.concatenate([edges, np.nextafter(edges, math.inf), np.nextafter(edges, -math.inf)])
    rng = np.random.default_rng(0)
    angles = np.concatenate([near, near - math.pi, rng.uniform(-4 * turn, 4 * turn, 200_000)])
    compiled = np.array([_jit.wrap(a) for a in angles])
    with np.errstate(invalid='ignore'):   # the remainder of an infinity is NaN
        expected = wrap(angles)
    np.testing.assert_array_equal(compiled.view(np.int64), expected.view(np.int64))
