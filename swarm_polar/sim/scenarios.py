# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Scenarios: initial postures and beacons of a run, drawn from the run's seed.

Every random draw of a run comes from a stream derived from (seed, purpose), so a seed gives the
same run whether it is simulated alone, batched with other seeds, or by the ROS world.
"""

from typing import TYPE_CHECKING
import csv
import math

import numpy as np
from numpy.typing import ArrayLike

from swarm_polar.core import behaviours
from swarm_polar.core.angles import wrap
from swarm_polar.core.collisions import pairs_within
from swarm_polar.core.errors import InputError

if TYPE_CHECKING:   # only for annotations
    from swarm_polar.core.params import SwarmParams

STREAM_POSTURES, STREAM_SCENARIO, STREAM_SENSING = 0, 1, 2


def rng(seed: int, stream: int) -> np.random.Generator:
    """Generator for one purpose of one seed."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(stream,)))


def random_postures(params: 'SwarmParams', seed: int) -> np.ndarray:
    """
    (N, 3) postures uniform in the workspace square, headings uniform in [-pi, pi).

    With bodies (body_radius R > 0) the centres are uniform in [R, W - R]^2 and a robot that
    overlaps an earlier one is drawn again (from the same stream, in index order), so no two
    bodies overlap.
    """
    g = rng(seed, STREAM_POSTURES)
    n, w, r = params.robots, params.workspace, params.body_radius
    xy = r + g.uniform(0.0, w - 2.0 * r, size=(n, 2)) if r > 0.0 else g.uniform(0.0, w, (n, 2))
    theta = g.uniform(-math.pi, math.pi, size=n)
    if r > 0.0:
        xy = _apart(xy, g, params)
    return np.column_stack([xy, theta])


def _apart(xy, g, params, tries=1000):
    """Redraw, in index order, every centre closer than 2R to an earlier one."""
    r, w = params.body_radius, params.workspace
    for _ in range(tries):
        pair = first_overlap(xy, r)
        if pair is None:
            return xy
        xy[pair[1]] = r + g.uniform(0.0, w - 2.0 * r, size=2)
    msg = (f'cannot place {params.robots} bodies of radius {r} m apart in a {w} m workspace '
           '(make it larger or the robots fewer)')
    raise InputError(msg)


def first_overlap(xy: ArrayLike, radius: float) -> tuple[int, int] | None:
    """The first pair (i, j), i < j, of discs of this radius that overlap, or None."""
    if radius <= 0.0 or len(xy) < 2:
        return None
    pairs = pairs_within(xy, np.nextafter(2.0 * radius, 0.0))
    if not len(pairs):
        return None
    first = np.lexsort((pairs[:, 0], pairs[:, 1]))[0]    # the smallest j, then i
    return int(pairs[first, 0]), int(pairs[first, 1])


def read_postures(path: str) -> np.ndarray:
    """
    Read initial postures from a CSV with header x,y,theta [m, m, rad], one robot a row.

    :raises InputError: unreadable file, wrong header, non-numeric or non-finite value
    """
    try:
        with open(path, newline='') as stream:
            rows = list(csv.reader(stream))
    except OSError as err:
        msg = f'cannot read initial postures {path!r}: {err.strerror}'
        raise InputError(msg) from err
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows or [c.strip() for c in rows[0]] != ['x', 'y', 'theta']:
        msg = f'{path}: the first line must be the header x,y,theta'
        raise InputError(msg)
    if len(rows) < 2:
        msg = f'{path}: no robot rows after the header'
        raise InputError(msg)
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != 3:
            msg = f'{path}, line {line}: expected 3 values x,y,theta, got {len(row)}'
            raise InputError(msg)
        try:
            x, y, theta = (float(c) for c in row)
        except ValueError:
            msg = f'{path}, line {line}: not a number in {",".join(row)!r}'
            raise InputError(msg) from None
        if not all(math.isfinite(v) for v in (x, y, theta)):
            msg = f'{path}, line {line}: values must be finite'
            raise InputError(msg)
        values.append((x, y, float(wrap(theta))))
    return np.array(values)


def write_postures(path: str, poses: ArrayLike) -> None:
    """Write (N, 3) postures as a CSV readable by read_postures."""
    with open(path, 'w', newline='') as stream:
        out = csv.writer(stream)
        out.writerow(['x', 'y', 'theta'])
        out.writerows(np.asarray(poses).tolist())


def initial_postures(params: 'SwarmParams', seed: int) -> np.ndarray:
    """The run's initial postures: from params.initial if set, else random for the seed."""
    if params.initial:
        poses = read_postures(params.initial)
        if len(poses) != params.robots:
            msg = (f'{params.initial}: {len(poses)} robots in the file but robots = '
                   f'{params.robots} (set robots to match)')
            raise InputError(msg)
        pair = first_overlap(poses[:, :2], params.body_radius)
        if pair is not None:
            gap = np.linalg.norm(poses[pair[0], :2] - poses[pair[1], :2])
            msg = (f'{params.initial}: robots {pair[0]} and {pair[1]} overlap (centres '
                   f'{gap:.3g} m apart, less than 2 body_radius = {2 * params.body_radius} m)')
            raise InputError(msg)
        return poses
    return random_postures(params, seed)


def landmarks(params: 'SwarmParams', seed: int) -> np.ndarray:
    """(L, 2) beacon positions [m] of the run: placed by its behaviour (place_landmarks)."""
    behaviour = behaviours.get(params.behaviour)
    points = behaviour.place_landmarks(params, rng(seed, STREAM_SCENARIO))
    return np.asarray(points, dtype=float).reshape(len(behaviour.LANDMARKS), 2)
