# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The contact projection (sim/contacts.py) on a swarm that keeps pressing into itself.

Each step, every robot gets the velocity the unicycle step gives it (here: a random walk
pressed towards the workspace centre, so contacts are many); the projection moves and
resolves it in the world step's sub-steps. Printed per case: the wall time of a step, the
largest overlap left after the step (% of the radius; the bound is 1%), the robots a jam held,
and whether two runs from the same start give the same bits. Exits 1 if the bound is broken.
Run: .venv/bin/python benchmarks/bench_contacts.py
"""

import sys
import time

import numpy as np
from scipy.spatial.distance import pdist

from swarm_polar.machine import describe, recorded
from swarm_polar.sim import contacts

R, T_S, SPEED = 0.06, 0.22, 0.5


def commands(xy, g, side):
    """(B, N) v and heading towards the centre with noise: a swarm that keeps pressing."""
    to_centre = side / 2 - xy
    heading = np.arctan2(to_centre[..., 1], to_centre[..., 0]) + g.normal(0, 0.5, xy.shape[:2])
    return np.full(xy.shape[:2], SPEED), heading


def ours(start, steps, side, seed=0):
    """The projection; returns (seconds a step, final poses, worst overlap of any step [% of
    R], robots held)."""
    g, poses = np.random.default_rng(seed), start.copy()
    alive = np.ones(poses.shape[:2], dtype=bool)
    worst, held, seconds = -np.inf, 0, 0.0
    for _ in range(steps):
        v, heading = commands(poses[..., :2], g, side)
        poses[..., 2] = heading
        t0 = time.perf_counter()
        poses, jam = contacts.move(poses, alive, v, np.zeros_like(v), T_S, R, side)
        seconds += time.perf_counter() - t0
        worst, held = max(worst, worst_overlap(poses)), held + int(jam.sum())
    return seconds / steps, poses, worst, held


def worst_overlap(poses):
    """Largest overlap left [% of R]."""
    return max(100 * (2 * R - pdist(p[:, :2]).min()) / R for p in poses)


def case(label, swarms, robots, side, steps):
    """One case's line; whether the bound held at every step."""
    g = np.random.default_rng(1)
    start = np.concatenate([g.uniform(R, side - R, (swarms, robots, 2)),
                            np.zeros((swarms, robots, 1))], axis=-1)
    start[..., :2] = [contacts.move(s[None], np.ones((1, robots), bool), np.zeros((1, robots)),
                                    np.zeros((1, robots)), T_S, R, side)[0][0, :, :2]
                      for s in start]
    seconds, poses, worst, held = ours(start, steps, side)
    again = ours(start, steps, side)[1]
    print(f'{label:<22}{1e3 * seconds:>10.2f} ms/step{worst:>9.3f} % of R largest overlap'
          f'{held:>8} robot-steps held   deterministic: {np.array_equal(poses, again)}',
          flush=True)
    return worst <= 1.0 + 1e-9 and np.array_equal(poses, again)


def main():
    print(describe(), flush=True)
    ok = case('N = 100 x 32 swarms', 32, 100, 6.0, 30)
    ok &= case('N = 1000 x 1 swarm', 1, 1000, 18.0, 30)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(recorded(main))
