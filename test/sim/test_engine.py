# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The batch engine: batching equals single runs, determinism, sensing, initial postures."""

import numpy as np
import pytest

from swarm_polar.core.errors import InputError
from swarm_polar.core.params import SwarmParams
from swarm_polar.sim import kernels, scenarios, sensing
from swarm_polar.sim.engine import BatchEngine


@pytest.mark.parametrize('behaviour', ['aggregation', 'flocking', 'rendezvous'])
def test_batch_of_seeds_equals_single_runs(behaviour):
    p = SwarmParams(behaviour=behaviour, robots=12, iterations=300,
                    range_noise=0.05, bearing_noise=0.01, dropout=0.1)
    batch = BatchEngine(p, seeds=[4, 5, 6])
    batch.run()
    for k, seed in enumerate([4, 5, 6]):
        single = BatchEngine(p, seeds=[seed])
        single.run()
        np.testing.assert_allclose(batch.poses[k], single.poses[0], rtol=0, atol=1e-12)


def test_same_seed_same_result_and_different_seed_different_result():
    p = SwarmParams(behaviour='aggregation', robots=15, iterations=200, range_noise=0.1)
    a, b, c = (BatchEngine(p, seeds=[s]) for s in (1, 1, 2))
    for e in (a, b, c):
        e.run()
    assert np.array_equal(a.poses, b.poses)
    assert not np.allclose(a.poses, c.poses)


def test_tree_neighbour_search_equals_all_pairs(monkeypatch):
    p = SwarmParams(behaviour='aggregation', robots=60, iterations=200, sensing_radius=12.0)
    dense = BatchEngine(p, seeds=[0, 1])
    assert dense.sensing.dense
    dense.run()
    monkeypatch.setattr(kernels, 'ALL_PAIRS_MAX', 10)
    monkeypatch.setattr(kernels, 'AVAILABLE', False)     # the cKDTree, not the cell lists
    tree = BatchEngine(p, seeds=[0, 1])
    assert not tree.sensing.dense
    tree.run()
    np.testing.assert_allclose(tree.poses, dense.poses, rtol=0, atol=1e-9)


def test_sensing_respects_radius_and_failed_robots():
    p = SwarmParams(robots=3, sensing_radius=5.0)
    poses = np.array([[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 8.0, 0.0]]])
    model = sensing.SensingModel(p, [0], np.zeros((1, 0, 2)))
    obs = model.sense(poses, np.zeros((1, 3, 0)), np.ones((1, 3), bool), 0.0)
    assert obs.neighbours.valid[0].tolist() == [[False, True, False], [True, False, False],
                                                [False, False, False]]
    b = obs.neighbours.bearing_all()
    assert b[0, 1, 0] == pytest.approx(-np.pi)    # robot 0 is behind robot 1 (wrapped)
    alive = np.array([[True, False, True]])
    obs = model.sense(poses, np.zeros((1, 3, 0)), alive, 0.0)
    assert not obs.neighbours.valid[0, 0, 1]


def test_failed_robots_stop_where_they_are():
    p = SwarmParams(behaviour='aggregation', robots=10, iterations=100)
    e = BatchEngine(p, seeds=[0])
    e.run(iterations=20)
    e.fail([2, 5])
    frozen = e.poses[0, [2, 5]].copy()
    e.run(iterations=80)
    np.testing.assert_array_equal(e.poses[0, [2, 5]], frozen)
    assert e.failed_at[0, 2] == 20


def test_initial_postures_csv_round_trip(tmp_path):
    p = SwarmParams(robots=7, seed=9)
    poses = scenarios.random_postures(p, 9)
    path = tmp_path / 'init.csv'
    scenarios.write_postures(path, poses)
    back = scenarios.read_postures(path)
    np.testing.assert_array_equal(back, poses)
    e = BatchEngine(p.replace(initial=str(path)), seeds=[0])
    np.testing.assert_array_equal(e.initial[0], poses)


@pytest.mark.parametrize('text, message', [
    ('x,y\n1,2\n', 'header'),
    ('x,y,theta\n', 'no robot rows'),
    ('x,y,theta\n1,2\n', 'line 2: expected 3 values'),
    ('x,y,theta\n1,b,3\n', 'line 2: not a number'),
    ('x,y,theta\n1,nan,3\n', 'finite'),
])
def test_malformed_csv_is_refused_with_a_clear_message(tmp_path, text, message):
    path = tmp_path / 'bad.csv'
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        scenarios.read_postures(path)


def test_initial_file_must_match_robot_count(tmp_path):
    path = tmp_path / 'init.csv'
    scenarios.write_postures(path, np.zeros((3, 3)))
    with pytest.raises(InputError, match='3 robots in the file but robots = 5'):
        BatchEngine(SwarmParams(robots=5, initial=str(path)))
