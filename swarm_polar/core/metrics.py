# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Swarm metrics (paper eq. 12-14, Figures 9-12, 20-23), computed from ground-truth positions.

Positions are arrays (N, 2) [m, world frame] of one swarm.

Expected cluster size. Clusters are the connected components of the graph dist < T_close
(eq. 12; Soysal & Sahin 2005). size(R_i) is the size of robot i's cluster, and

    ECS = (1/n) sum_i size(R_i) = (1/n) sum_c |c|^2

the expected size of the cluster a randomly picked robot belongs to. The paper prints
(1/n) sum_i size^2(R_i); read with the sum over robots that would be (1/n) sum_c |c|^3 and not a
size, so we take the square to belong to the sum over clusters, as in the source. Both read 1 for
a scattered swarm, as the paper reports at the start.

The components come from the graph of the pairs closer than T_close while few pairs are
(cKDTree), and from single linkage (scipy's MST over all N^2 / 2 distances) once more than
DENSE N^2 are, as in a gathered swarm: the sparse graph costs ~140 ns a pair, and a gathered
swarm of 1000 has 499,500 of them (~70 ms against ~10 ms). Both label the clusters in the order
of their first robot, so the labels do not depend on the path.
"""

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist, pdist, squareform
from numpy.typing import ArrayLike

_BLOCK = 2048
DENSE = 1 / 16   # pairs closer than T_close, as a share of N^2, above which single linkage pays


def distance_sums(positions: ArrayLike) -> np.ndarray:
    """Sum over j of dist(i, j) for each robot i, shape (N,), in memory blocks of rows."""
    positions = np.asarray(positions, dtype=float)
    sums = np.empty(len(positions))
    for start in range(0, len(positions), _BLOCK):
        block = positions[start:start + _BLOCK]
        sums[start:start + _BLOCK] = cdist(block, positions).sum(axis=1)
    return sums


def average_distances(positions: ArrayLike) -> np.ndarray:
    """Mean distance [m] of each robot to the other robots, shape (N,); 0 for one robot."""
    n = len(positions)
    if n < 2:
        return np.zeros(n)
    return distance_sums(positions) / (n - 1)


def total_distance(positions: ArrayLike) -> float:
    """TD = - sum_{i<j} dist(R_i, R_j) [m] (eq. 14)."""
    return -0.5 * float(distance_sums(positions).sum())


def main_aggregate(avg_distances: ArrayLike) -> np.ndarray:
    """Mask of robots whose average distance is <= the mean of all average distances."""
    avg_distances = np.asarray(avg_distances, dtype=float)
    return avg_distances <= avg_distances.mean()


def cluster_labels(positions: ArrayLike, t_close: float) -> np.ndarray:
    """Cluster label of each robot: connected components of dist < t_close (eq. 12)."""
    return _labels(np.asarray(positions, dtype=float), t_close)[0]


def _labels(positions: np.ndarray, t_close: float) -> tuple[np.ndarray, np.ndarray | None]:
    """The cluster labels, and the condensed distances (pdist) when the dense path computed
    them (else None), so that the distance sums can reuse them."""
    radius = np.nextafter(t_close, 0.0)  # both paths take <=; eq. 12 is strict
    tree = cKDTree(positions)
    n = len(positions)
    if n > 2 and tree.count_neighbors(tree, radius) - n > 2 * DENSE * n * n:  # ordered pairs
        distances = pdist(positions)
        return labels_by_linkage(positions, radius, distances), distances
    return labels_by_pairs(tree, radius), None


def labels_by_pairs(tree: cKDTree, radius: float) -> np.ndarray:
    """Connected components of the pairs at most `radius` [m] apart, numbered in the order of
    their first robot (connected_components visits the robots in index order)."""
    n = tree.n
    pairs = tree.query_pairs(radius, output_type='ndarray')
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def labels_by_linkage(positions: np.ndarray, radius: float,
                      distances: np.ndarray | None = None) -> np.ndarray:
    """The same components by single linkage cut at `radius` [m] (the clusters whose merge
    distance is at most radius), renumbered in the order of their first robot. `distances`:
    pdist(positions), if already computed."""
    distances = pdist(positions) if distances is None else distances
    flat = fcluster(linkage(distances, 'single'), radius, criterion='distance')
    _, first, inverse = np.unique(flat, return_index=True, return_inverse=True)
    return np.argsort(np.argsort(first))[inverse].astype(np.int32)


def cluster_sizes(positions: ArrayLike, t_close: float) -> np.ndarray:
    """Sizes of all clusters, largest first."""
    sizes = np.bincount(cluster_labels(positions, t_close))
    return np.sort(sizes)[::-1]


def expected_cluster_size(positions: ArrayLike, t_close: float) -> float:
    """ECS = (1/n) sum_c |c|^2 (eq. 13, see the module docstring)."""
    sizes = cluster_sizes(positions, t_close)
    return float((sizes.astype(float) ** 2).sum() / sizes.sum())


def aggregation_metrics(positions: ArrayLike, t_close: float) -> dict:
    """
    Dict of the aggregation metrics of one swarm. A gathered swarm's N^2 distances are
    computed once, for single linkage and the average distances alike: the rows of
    squareform(pdist) hold the bits of cdist's (|a - b| and |b - a| are the same floats).
    """
    positions = np.asarray(positions, dtype=float)
    n = len(positions)
    labels, distances = _labels(positions, t_close)
    sizes = np.sort(np.bincount(labels))[::-1]
    if n < 2:
        avg = np.zeros(n)
    elif distances is None:
        avg = distance_sums(positions) / (n - 1)
    else:
        avg = squareform(distances).sum(axis=1) / (n - 1)
    return {
        'average_distance': float(avg.mean()),
        'main_aggregate_fraction': float(main_aggregate(avg).mean()),
        'ecs': float((sizes.astype(float) ** 2).sum() / n),
        'td': -0.5 * float(avg.sum() * (n - 1)),
        'largest_cluster': int(sizes[0]),
        'clusters': int(len(sizes)),
    }


def arrival_summary(arrival_time: ArrayLike, rendezvous_time: float) -> dict:
    """
    Rendezvous timing of one swarm.

    :param arrival_time: (N,) first time [s] each robot was inside the zone (nan: never)
    :param rendezvous_time: first time [s] every robot was inside the zone at once (nan: never)
    """
    arrival_time = np.asarray(arrival_time, dtype=float)
    arrived = np.isfinite(arrival_time)
    return {
        'rendezvous_time': float(rendezvous_time),
        'first_arrival': float(arrival_time[arrived].min()) if arrived.any() else np.nan,
        'last_arrival': float(arrival_time[arrived].max()) if arrived.all() else np.nan,
        'arrival_spread': (float(arrival_time.max() - arrival_time.min())
                           if arrived.all() else np.nan),
        'arrived_fraction': float(arrived.mean()),
    }


def chain_order(ranks: ArrayLike) -> np.ndarray:
    """Robot indices sorted by rank (rank 1 first)."""
    return np.argsort(np.asarray(ranks, dtype=float), kind='stable')


def spacing_errors(positions: ArrayLike, ranks: ArrayLike, spacing: float) -> np.ndarray:
    """
    Signed spacing error dist(rank i, rank i-1) - l [m] of each follower along the chain.

    :param positions: (..., N, 2)
    :param ranks: (N,) ranks 1..N
    :returns: (..., N-1), in chain order
    """
    ordered = np.asarray(positions)[..., chain_order(ranks), :]
    gaps = np.linalg.norm(np.diff(ordered, axis=-2), axis=-1)
    return gaps - spacing


def tracking_error(leader_position: ArrayLike, desired_position: ArrayLike) -> np.ndarray:
    """Distance [m] between the leader and the desired point of the path."""
    d = np.asarray(leader_position) - np.asarray(desired_position)
    return np.hypot(d[..., 0], d[..., 1])


def ranks_by_distance(positions: ArrayLike, point: ArrayLike) -> np.ndarray:
    """Ranks 1..N by distance to a point (the flock's order when every robot sees all)."""
    d = np.linalg.norm(np.asarray(positions) - np.asarray(point), axis=-1)
    return np.argsort(np.argsort(d, kind='stable'), kind='stable') + 1.0
