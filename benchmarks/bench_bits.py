# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Which atan2 every path shares: numpy's ufunc (this CPU's SIMD dispatch) or the C library's.

The engines agree to the last bit only if every path evaluates atan2 with one implementation
(docs/ARCHITECTURE.md, "The same bits"). Both candidates are timed in the same run:
- numpy: the bearings' atan2 is np.arctan2 everywhere, the kernels hand back offsets (kept);
- libm: np.arctan2 replaced by a numba ufunc calling the C library's atan2 (what numba's
  kernels call), everywhere.
Cases: the world's bearings at 10^6 readings (1000 robots gathered), the batch engine over
32 swarms of 100, and one swarm of 10 (the small arrays a robot node's controller sees).
Run: .venv/bin/python benchmarks/bench_bits.py [--repeat 5]
Target: numpy at least TARGET times libm's speed in every case; exit 1 otherwise.
"""

import argparse
import math
import sys
import time

import numba
import numpy as np

from swarm_polar.core.params import SwarmParams
from swarm_polar.machine import describe, recorded
from swarm_polar.sim import kernels
from swarm_polar.sim.engine import BatchEngine

TARGET = 0.9          # numpy / libm speed; ~1 where numpy's atan2 is the C library's anyway
NUMPY_ARCTAN2 = np.arctan2


@numba.vectorize(['float64(float64, float64)'], cache=True)
def libm_arctan2(y, x):
    """The C library's atan2 as a ufunc (numba calls it, as its kernels do)."""
    return math.atan2(y, x)


def _best(run, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def world_bearings():
    """The world's readings of 1000 robots in a 3 m square: each senses all 999 others."""
    rng = np.random.default_rng(0)
    xy, theta = rng.uniform(0.0, 3.0, (1000, 2)), rng.uniform(-np.pi, np.pi, 1000)
    alive = np.ones(1000, dtype=bool)
    return lambda: kernels.neighbour_lists(xy, theta, 5.0, alive)


def engine(robots, seeds, iterations):
    """A batch engine run of `iterations` steps (aggregation)."""
    p = SwarmParams(behaviour='aggregation', robots=robots, iterations=iterations)
    return lambda: BatchEngine(p, seeds=list(range(seeds))).run(iterations=iterations)


CASES = {'world bearings, 10^6 readings': world_bearings,
         'batch engine, 32 x 100 robots, 100 steps': lambda: engine(100, 32, 100),
         'one swarm of 10, 500 steps (robot-node sized arrays)': lambda: engine(10, 1, 500)}


def main():
    return recorded(_main)


def _main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--repeat', type=int, default=5, help='runs per case (best)')
    args = parser.parse_args()
    print(describe())
    kernels.load()
    libm_arctan2(np.ones(2), np.ones(2))
    failed = []
    print(f'{"case":<54} {"numpy s":>9} {"libm s":>9} {"numpy/libm speed":>17}')
    for name, make in CASES.items():
        run = make()
        run()                                   # warm: compile, fault pages in
        np.arctan2 = NUMPY_ARCTAN2
        fast = _best(run, args.repeat)
        np.arctan2 = libm_arctan2
        try:
            slow = _best(run, args.repeat)
        finally:
            np.arctan2 = NUMPY_ARCTAN2
        ratio = slow / fast
        print(f'{name:<54} {fast:9.4f} {slow:9.4f} {ratio:17.2f}')
        if ratio < TARGET:
            failed.append(name)
    if failed:
        print(f'target missed (numpy at least {TARGET} x libm): {", ".join(failed)}')
        return 1
    print(f'target met: numpy at least {TARGET} x libm in every case')
    return 0


if __name__ == '__main__':
    sys.exit(main())
