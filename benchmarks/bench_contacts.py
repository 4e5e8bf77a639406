# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The contact model, chosen by measurement: swarm_polar's projection (sim/contacts.py) against
pymunk (Chipmunk2D, the engine under ARGoS's 2D dynamics), on the same motion.

Each step, every robot gets the velocity the unicycle step gives it (here: a random walk
pressed towards the workspace centre, so contacts are many); the projection moves and
resolves it in the world step's sub-steps, pymunk integrates its bodies (velocity set from the
command, no friction, one Space per swarm) with the same sub-steps. Printed per case: the wall
time of a step, the largest overlap left after the step (% of the radius), and whether two
runs from the same start give the same bits (determinism).
Run: .venv/bin/python benchmarks/bench_contacts.py   (pymunk: pip install pymunk)
"""

import sys
import time

import numpy as np
from scipy.spatial.distance import pdist

from swarm_polar.machine import describe
from swarm_polar.sim import contacts

R, T_S, SPEED = 0.06, 0.22, 0.5


def commands(xy, g, side):
    """(B, N) v and heading towards the centre with noise: a swarm that keeps pressing."""
    to_centre = side / 2 - xy
    heading = np.arctan2(to_centre[..., 1], to_centre[..., 0]) + g.normal(0, 0.5, xy.shape[:2])
    return np.full(xy.shape[:2], SPEED), heading


def ours(start, steps, side, seed=0):
    """The projection; returns (seconds a step, final poses)."""
    g, poses = np.random.default_rng(seed), start.copy()
    alive = np.ones(poses.shape[:2], dtype=bool)
    t0 = time.perf_counter()
    for _ in range(steps):
        v, heading = commands(poses[..., :2], g, side)
        poses[..., 2] = heading
        poses = contacts.move(poses, alive, v, np.zeros_like(v), T_S, R, side)[0]
    return (time.perf_counter() - t0) / steps, poses


def chipmunk(start, steps, side, seed=0):
    """pymunk, one Space per swarm, the same sub-steps; returns (seconds a step, poses)."""
    import pymunk
    g, poses = np.random.default_rng(seed), start.copy()
    spaces = []
    for swarm in poses:
        space = pymunk.Space()
        walls = [((0, 0), (side, 0)), ((side, 0), (side, side)), ((side, side), (0, side)),
                 ((0, side), (0, 0))]
        space.add(*[pymunk.Segment(space.static_body, a, b, 0.0) for a, b in walls])
        bodies = []
        for x, y, _ in swarm:
            body = pymunk.Body(1.0, float('inf'))
            body.position = (x, y)
            space.add(body, pymunk.Circle(body, R))
            bodies.append(body)
        spaces.append((space, bodies))
    t0 = time.perf_counter()
    for _ in range(steps):
        v, heading = commands(poses[..., :2], g, side)
        sub = [max(1, int(np.ceil(2 * SPEED * T_S / R)))] * len(v)
        for k, (space, bodies) in enumerate(spaces):
            for body, speed, th in zip(bodies, v[k], heading[k], strict=True):
                body.velocity = (speed * np.cos(th), speed * np.sin(th))
            for _ in range(int(sub[k])):
                space.step(T_S / sub[k])
            poses[k, :, :2] = [tuple(b.position) for b in bodies]
    return (time.perf_counter() - t0) / steps, poses


def worst_overlap(poses):
    """Largest overlap left [% of R]."""
    return max(100 * (2 * R - pdist(p[:, :2]).min()) / R for p in poses)


def case(label, swarms, robots, side, steps):
    g = np.random.default_rng(1)
    start = np.concatenate([g.uniform(R, side - R, (swarms, robots, 2)),
                            np.zeros((swarms, robots, 1))], axis=-1)
    start[..., :2] = [contacts.move(s[None], np.ones((1, robots), bool), np.zeros((1, robots)),
                                    np.zeros((1, robots)), T_S, R, side)[0][0, :, :2]
                      for s in start]
    for name, run in (('projection', ours), ('pymunk', chipmunk)):
        try:
            seconds, poses = run(start, steps, side)
        except ImportError:
            print(f'{label:<22}{name:<12} (pymunk not installed)')
            continue
        again = run(start, steps, side)[1]
        print(f'{label:<22}{name:<12}{1e3 * seconds:>10.2f} ms/step{worst_overlap(poses):>9.2f}'
              f' % of R overlap   deterministic: {np.array_equal(poses, again)}', flush=True)


def main():
    print(describe(), flush=True)
    case('N = 100 x 32 swarms', 32, 100, 6.0, 30)
    case('N = 1000 x 1 swarm', 1, 1000, 18.0, 30)
    return 0


if __name__ == '__main__':
    sys.exit(main())
