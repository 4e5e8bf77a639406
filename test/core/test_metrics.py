# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Metrics on hand-made configurations with known answers."""

import math

import numpy as np
import pytest

from swarm_polar.core import metrics


def test_clusters_and_ecs_known_configuration():
    # Cluster A: a chain of 3 (gaps 0.9 m, so 0-2 linked through 1); B: 2 robots 0.5 apart;
    # C: 1 robot alone; a robot at exactly 1.0 m from C is NOT a neighbour (strict <).
    pos = np.array([[0, 0], [0.9, 0], [1.8, 0], [10, 10], [10.5, 10], [20, 20], [21, 20]])
    sizes = metrics.cluster_sizes(pos, 1.0)
    assert sizes.tolist() == [3, 2, 1, 1]
    # ECS = sum |c|^2 / n = (9 + 4 + 1 + 1) / 7
    assert metrics.expected_cluster_size(pos, 1.0) == pytest.approx(15 / 7)


def test_a_gathered_swarm_keeps_the_strict_threshold():
    # 30 robots within 0.1 m take the single-linkage path; one robot exactly 1.0 m from the
    # group's first is not in it, one 0.9 m beyond the group is
    rng = np.random.default_rng(3)
    pos = np.vstack([rng.uniform(0, 0.1, (30, 2)), [[-1.0, 0.0]], [[1.0, 0.05]]])
    pos[0] = 0.0
    assert metrics.cluster_sizes(pos, 1.0).tolist() == [31, 1]


@pytest.mark.parametrize('spread', [0.3, 2.0, 8.0, 40.0])
def test_both_cluster_paths_give_the_same_labels(spread):
    # sparse and dense swarms, with stacked robots and chains near the threshold
    rng = np.random.default_rng(int(spread * 10))
    for _ in range(20):
        pos = rng.uniform(0, spread, (int(rng.integers(3, 300)), 2))
        pos[rng.integers(len(pos), size=5)] = pos[0]
        pos = np.vstack([pos, pos[-1] + np.outer(np.arange(1, 6), [0.99, 0.0])])
        radius = np.nextafter(1.0, 0.0)
        by_pairs = metrics.labels_by_pairs(metrics.cKDTree(pos), radius)
        np.testing.assert_array_equal(metrics.labels_by_linkage(pos, radius), by_pairs)
        np.testing.assert_array_equal(metrics.cluster_labels(pos, 1.0), by_pairs)


def test_ecs_is_one_for_a_scattered_swarm_and_n_for_one_cluster():
    grid = np.array([[x, y] for x in range(5) for y in range(5)], dtype=float) * 3.0
    assert metrics.expected_cluster_size(grid, 1.0) == 1.0
    assert metrics.expected_cluster_size(grid * 0.01, 1.0) == 25.0


def test_total_distance_and_average_distance():
    pos = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])
    assert metrics.total_distance(pos) == pytest.approx(-(3 + 4 + 5))
    np.testing.assert_allclose(metrics.average_distances(pos), [3.5, 4.0, 4.5])


def test_main_aggregate_threshold_is_mean_of_average_distances():
    pos = np.array([[0, 0], [0.5, 0], [0, 0.5], [0.5, 0.5], [30, 30]], dtype=float)
    avg = metrics.average_distances(pos)
    mask = metrics.main_aggregate(avg)
    assert mask.tolist() == [True, True, True, True, False]
    m = metrics.aggregation_metrics(pos, 1.0)
    assert m['main_aggregate_fraction'] == pytest.approx(0.8)
    assert m['largest_cluster'] == 4 and m['clusters'] == 2


def test_distance_sums_blocked_equals_direct():
    rng = np.random.default_rng(0)
    pos = rng.uniform(0, 100, (5000, 2))
    d = metrics.distance_sums(pos)
    i = 4321
    assert d[i] == pytest.approx(np.linalg.norm(pos - pos[i], axis=1).sum(), rel=1e-12)


@pytest.mark.parametrize('spread', [0.5, 50.0])     # gathered (single linkage), scattered
def test_aggregation_metrics_equal_the_separate_metrics(spread):
    pos = np.random.default_rng(1).uniform(0, spread, (300, 2))
    dense = metrics._labels(pos, 1.0)[1] is not None
    assert dense == (spread < 1.0)
    avg = metrics.average_distances(pos)
    sizes = metrics.cluster_sizes(pos, 1.0)
    m = metrics.aggregation_metrics(pos, 1.0)
    assert m['average_distance'] == float(avg.mean())          # the same bits
    assert m['main_aggregate_fraction'] == float(metrics.main_aggregate(avg).mean())
    assert m['td'] == -0.5 * float(avg.sum() * 299)
    assert (m['largest_cluster'], m['clusters']) == (int(sizes[0]), len(sizes))


def test_arrival_summary():
    s = metrics.arrival_summary([10.0, 12.0, 11.0], 12.0)
    assert s['first_arrival'] == 10.0 and s['arrival_spread'] == 2.0
    s = metrics.arrival_summary([10.0, math.nan], math.nan)
    assert math.isnan(s['arrival_spread']) and s['arrived_fraction'] == 0.5


def test_spacing_errors_follow_rank_order():
    pos = np.array([[2.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    ranks = np.array([3, 1, 2])
    np.testing.assert_allclose(metrics.spacing_errors(pos, ranks, 0.5), [0.5, 0.5])
