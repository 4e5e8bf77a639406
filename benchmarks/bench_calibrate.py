# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Calibration throughput: trials of the paper target per minute, and what batching trials buys.

1. `swarm-polar calibrate --target paper` adding T trials (default 64, 16 a batch) to a fresh
   study, with W = 1 and W = 2 workers, each timed as a whole command: trials per minute
   (target: TRIALS_PER_MINUTE, 500 trials in 10 minutes, for one worker; exit 1 below).
2. The batch axis: the same 16 trials of rendezvous N = 10 (10 seeds, 2000 iterations) run one
   trial at a time (B = 10) and as one batch (B = 160), in the same run: robot-steps/s of both.
Run: .venv/bin/python benchmarks/bench_calibrate.py [--trials T] [--skip-workers]
"""

import argparse
import subprocess
import sys
import tempfile
import time

import numpy as np

from swarm_polar.core.params import SwarmParams
from swarm_polar.machine import describe, recorded
from swarm_polar.sim import kernels
from swarm_polar.sim.sweep import run_sweep

TRIALS_PER_MINUTE = 50.0


def workers_case(trials, workers):
    """Wall seconds of one calibrate command adding `trials` trials to a fresh study."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'swarm_polar', 'calibrate', '--trials',
                        str(trials), '--workers', str(workers), '--out', out], check=True,
                       stdout=subprocess.DEVNULL)
        return time.perf_counter() - start


def batching_case(sets=16, seeds=10, iterations=2000):
    """(robot-steps/s one trial at a time, robot-steps/s all in one batch)."""
    rng = np.random.default_rng(0)
    base = SwarmParams(behaviour='rendezvous', robots=10, iterations=iterations)
    trials = [base.replace(k1=float(k1), k2=float(k2))
              for k1, k2 in zip(np.exp(rng.uniform(np.log(0.01), np.log(2), sets)),
                                np.exp(rng.uniform(np.log(0.1), np.log(5), sets)), strict=True)]
    steps = sets * seeds * base.robots * iterations
    start = time.perf_counter()
    for p in trials:
        run_sweep([p], range(seeds))
    alone = steps / (time.perf_counter() - start)
    start = time.perf_counter()
    run_sweep(trials, range(seeds))
    return alone, steps / (time.perf_counter() - start)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--trials', type=int, default=64, help='trials per calibrate command')
    parser.add_argument('--skip-workers', action='store_true', help='only the batching case')
    args = parser.parse_args()
    kernels.load()
    print(describe())
    alone, batched = batching_case()
    print(f'rendezvous N = 10, 16 trials x 10 seeds: {alone:,.0f} robot-steps/s one trial at a '
          f'time, {batched:,.0f} as one batch ({batched / alone:.2f}x)', flush=True)
    ok = True
    if not args.skip_workers:
        for workers in (1, 2):
            wall = workers_case(args.trials, workers)
            rate = 60.0 * args.trials / wall
            ok &= workers > 1 or rate >= TRIALS_PER_MINUTE
            print(f'calibrate --target paper, {args.trials} trials, W = {workers}: {wall:.1f} s, '
                  f'{rate:.1f} trials/min (target for W = 1: {TRIALS_PER_MINUTE})', flush=True)
    print('all targets met' if ok else 'some targets NOT met')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(recorded(main))
