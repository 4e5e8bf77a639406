# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Bodies: the contact model of the world step (sim/world.py), the same for both engines.

Robots are discs of radius R = `body_radius` [m] (0: the paper's point robots, no contacts).
After the unicycle integration of a step, overlapping discs are pushed apart along the line
between their centres and discs outside the workspace square [0, W]^2 are pushed back in: a
projection, repeated until no overlap and no wall penetration exceeds TOLERANCE x R
(Gauss-Seidel sweeps over the contact candidates of each swarm in pair order, at most
MAX_SWEEPS; compiled by numba when it is installed, the same loops in Python otherwise). A
live robot pushed by a failed one (whose body stays where it failed) takes the whole push; two
live robots take half each. Headings are kept: kinematic robots slide along each other as a
position-based dynamics solver would (Mueller et al. 2007), which is what a kinematic world
can say about contacts without masses and friction.

Deterministic: each swarm's candidate pairs come sorted from a cKDTree, its sweeps stop when
that swarm is resolved, and every push runs in pair order, so a swarm gives the same bits alone
or in a batch, in the batch engine or the ROS world (B = 1).
"""

import math

import numpy as np

from swarm_polar.core import kinematics
from swarm_polar.core.collisions import pairs_within
from swarm_polar.sim import kernels

TOLERANCE = 0.01    # overlap or wall penetration allowed after a step, as a fraction of R
MAX_SWEEPS = 200    # projection sweeps per step at most (a dense jam needs tens)
REACH = 2.0         # candidate pairs: centres closer than 2R + REACH R when searched
SEARCHES = 20       # searches of the candidate pairs a step at most


def candidate_pairs(xy: np.ndarray, radius: float, travel: float = 0.0) -> np.ndarray:
    """(K, 2) pairs i < j of one swarm within (2 + REACH) R + travel [m], sorted."""
    return pairs_within(xy, (2.0 + REACH) * radius + travel)


def project(xy: np.ndarray, steps: np.ndarray, first: int, moved: bool, pairs: np.ndarray,
            movable: np.ndarray, radius: float, side: float, tolerance: float, sweeps: int,
            reach: float) -> tuple[int, int]:
    """
    The sub-steps first, first + 1, ... of one swarm, in place: each adds its free motion
    `steps[s]` to the positions (unless `moved`: sub-step `first`'s was added already), then
    projects: every overlapping candidate pair pushed apart along its centre line in pair
    order (a failed robot does not move), every robot back into [R, side - R], repeated
    until no overlap exceeds `tolerance` [m] (Gauss-Seidel sweeps).

    Plain loops over floats, compiled by numba when it is installed (kernels.project) and run
    as they are otherwise: the same operations in the same order, so the same bits.
    :param xy: (N, 2) positions [m], changed in place
    :param steps: (S, N, 2) each sub-step's displacement of the free motion [m]
    :param pairs: (K, 2) candidate pairs i < j, sorted
    :param movable: (N,) bool: live robots
    :returns: (status, sub-step): 0 all done; 1 a robot moved farther than `reach` [m] from
        where the pairs were searched, in that sub-step (search again, call again with it as
        `first` and `moved`); 2 `sweeps` sweeps were not enough in it (the rest are done)
    """
    n = xy.shape[0]
    start = xy.copy()
    status, failed = 0, 0
    for s in range(first, steps.shape[0]):
        if s > first or not moved:
            for i in range(n):
                xy[i, 0], xy[i, 1] = xy[i, 0] + steps[s, i, 0], xy[i, 1] + steps[s, i, 1]
        code = _sweeps(xy, pairs, movable, radius, side, tolerance, sweeps, reach, start)
        if code == 1:
            return 1, s
        if code == 2 and status == 0:
            status, failed = 2, s
    return status, failed


def _sweeps(xy, pairs, movable, radius, side, tolerance, sweeps, reach, start):
    """The projection of one sub-step (see project): 0 done, 1 moved too far, 2 not done."""
    n = xy.shape[0]
    lo, hi = radius, side - radius
    for _ in range(sweeps):
        for k in range(pairs.shape[0]):
            i, j = pairs[k, 0], pairs[k, 1]
            dx, dy = xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1]
            dist = math.sqrt(dx * dx + dy * dy)
            overlap = 2.0 * radius - dist
            mi, mj = (1.0 if movable[i] else 0.0), (1.0 if movable[j] else 0.0)
            if overlap <= 0.0 or mi + mj == 0.0:
                continue
            ux, uy = (dx / dist, dy / dist) if dist > 0.0 else (1.0, 0.0)   # coincident: x
            si, sj = mi / (mi + mj) * overlap, mj / (mi + mj) * overlap
            xy[i, 0], xy[i, 1] = xy[i, 0] - si * ux, xy[i, 1] - si * uy
            xy[j, 0], xy[j, 1] = xy[j, 0] + sj * ux, xy[j, 1] + sj * uy
        for i in range(n):
            if movable[i]:
                xy[i, 0], xy[i, 1] = min(max(xy[i, 0], lo), hi), min(max(xy[i, 1], lo), hi)
        worst = -math.inf        # the largest overlap left (the walls hold after a sweep)
        for k in range(pairs.shape[0]):
            i, j = pairs[k, 0], pairs[k, 1]
            dx, dy = xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1]
            worst = max(worst, 2.0 * radius - math.sqrt(dx * dx + dy * dy))
        if worst <= tolerance:
            return 0
        if np.abs(xy - start).max() > reach:
            return 1
    return 2


def substeps(step: np.ndarray, pairs: np.ndarray, radius: float) -> int:
    """
    Sub-steps of one swarm: ceil(largest relative displacement of a candidate pair in the
    step / R), at least 1, so that no two bodies close more than R between two projections
    (they cannot pass through each other).

    :param step: (N, 2) each robot's displacement of the free motion over the whole step [m]
    """
    if not len(pairs):
        return 1
    closing = step[pairs[:, 0]] - step[pairs[:, 1]]
    return max(1, math.ceil(float(np.hypot(closing[:, 0], closing[:, 1]).max()) / radius))


def free_motion(poses: np.ndarray, v: np.ndarray, omega: np.ndarray, dt: float,
                count: int) -> tuple[np.ndarray, np.ndarray]:
    """
    The displacements (B, count, N, 2) [m] of `count` sub-steps of dt [s] of the exact
    unicycle motion (kinematics.integrate's arithmetic, sub-step after sub-step), and the
    headings (B, N) [rad] after them (contacts do not turn a robot).
    """
    theta = poses[..., 2]
    steps = np.empty(poses.shape[:1] + (count,) + poses.shape[1:2] + (2,))
    for s in range(count):
        after = kinematics.integrate(np.stack([np.zeros_like(theta), np.zeros_like(theta),
                                               theta], axis=-1), v, omega, dt)
        steps[:, s] = after[..., :2]
        theta = after[..., 2]
    return steps, theta


def move(poses: np.ndarray, alive: np.ndarray, v: np.ndarray, omega: np.ndarray,
         t_s: float, radius: float, side: float) -> np.ndarray:
    """
    One step of B swarms of bodies: the exact unicycle motion (eq. 1) with the contacts, in
    `substeps` equal sub-steps each followed by the projection. The count comes from each
    swarm's own pairs and commands, so a swarm steps the same alone or in a batch.

    :param poses: (B, N, 3) [m, m, rad]; v, omega: (B, N) the commands to apply
    :returns: (B, N, 3) postures without overlap beyond TOLERANCE R
    """
    out = poses.copy()
    whole = free_motion(poses, v, omega, t_s, 1)[0][:, 0]            # (B, N, 2)
    travel = 2.0 * np.abs(v).max(axis=-1, initial=0.0) * t_s          # what a step can close
    pairs = [candidate_pairs(poses[b, :, :2], radius, travel[b]) for b in range(len(poses))]
    counts = np.array([substeps(whole[b], pairs[b], radius) for b in range(len(poses))])
    for count in np.unique(counts):
        rows = np.flatnonzero(counts == count)
        steps, out[rows, :, 2] = free_motion(poses[rows], v[rows], omega[rows],
                                             t_s / count, int(count))
        for k, b in enumerate(rows):
            out[b, :, :2] = _run(poses[b, :, :2], steps[k], alive[b], radius, side,
                                 travel[b], pairs[b])
    return out


def _run(xy, steps, alive, radius, side, travel, pairs):
    """One swarm's sub-steps, searching the candidate pairs again when robots moved far."""
    run = kernels.project if kernels.AVAILABLE else project
    xy, movable = np.array(xy), np.ascontiguousarray(alive)
    first, moved = 0, False
    for _ in range(SEARCHES):
        status, first = run(xy, steps, first, moved, pairs, movable, radius, side,
                            TOLERANCE * radius, MAX_SWEEPS, 0.5 * REACH * radius + travel)
        if status != 1:
            break
        moved = True
        pairs = candidate_pairs(xy, radius, travel)
    return xy
