# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Batch engine throughput: robot-steps per second over whole runs.

Cases: N = 100 with 32 seeds batched (all pairs), N = 1000 and N = 10,000 with a 5 m
sensing radius (cKDTree); for N > 100 the workspace grows to keep 100 robots per 80 x 80 m.
Run: .venv/bin/python benchmarks/bench_engine.py [--iterations 2000] [--quick] [--only N]
The all-pairs cases also run with the numba kernels switched off (numpy only), in the same run,
and print the ratio. Each case runs --repeat times (default 3; the machine is shared and noisy)
and prints the median; the kernels are loaded once before timing (about 0.5 s a process).
"""

import argparse
import math
import sys
import time

from swarm_polar.core.params import SwarmParams
from swarm_polar.machine import describe, recorded
from swarm_polar.sim import kernels
from swarm_polar.sim.engine import BatchEngine

TARGETS = {100: 1_000_000, 1000: 500_000, 10000: 300_000}


def case(behaviour, n, seeds, radius, iterations, chunk=250, **extra):
    """Run one case; returns (robot-steps/s overall, list of (step, robot-steps/s) chunks)."""
    workspace = 80.0 * math.sqrt(max(n, 100) / 100.0)
    p = SwarmParams(behaviour=behaviour, robots=n, iterations=iterations,
                    sensing_radius=radius, workspace=workspace, **extra)
    engine = BatchEngine(p, seeds=list(range(seeds)))
    chunks = []
    start = time.perf_counter()
    done = 0
    while done < iterations:
        k = min(chunk, iterations - done)
        t0 = time.perf_counter()
        engine.run(iterations=k)
        chunks.append((done + k, k * n * seeds / (time.perf_counter() - t0)))
        done += k
    total = time.perf_counter() - start
    return iterations * n * seeds / total, chunks, total


def main():
    return recorded(_main)


def _main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--iterations', type=int, default=2000)
    parser.add_argument('--quick', action='store_true', help='200 iterations per case')
    parser.add_argument('--only', type=int, metavar='N', help='only the cases with N robots')
    parser.add_argument('--repeat', type=int, default=3, help='runs per case (median)')
    parser.add_argument('--bodies', action='store_true',
                        help='only the bodies rows: point robots, bodies, bodies + avoidance')
    args = parser.parse_args()
    kernels.load()     # the compiled kernels, before anything is timed
    iterations = 200 if args.quick else args.iterations
    print(describe())
    print(f'iterations per run: {iterations}')
    if args.bodies:
        return bodies(iterations, args.repeat)
    rows = [('aggregation', 100, 32, 20.0), ('rendezvous', 100, 32, 20.0),
            ('flocking', 100, 32, math.inf),
            ('aggregation', 1000, 1, 5.0), ('rendezvous', 1000, 1, 5.0),
            ('aggregation', 10000, 1, 5.0), ('rendezvous', 10000, 1, 5.0)]
    print(f"{'behaviour':<12}{'N':>7}{'seeds':>6}{'radius':>8}{'robot-steps/s':>16}"
          f"{'target':>12}{'wall s':>8}  per-chunk robot-steps/s (first -> last)")
    ok = True
    for behaviour, n, seeds, radius in rows:
        if args.only and n != args.only:
            continue
        runs = sorted((case(behaviour, n, seeds, radius, iterations)
                       for _ in range(args.repeat)), key=lambda r: r[0])
        rate, chunks, wall = runs[len(runs) // 2]
        target = TARGETS[n]
        ok &= rate >= target
        print(f'{behaviour:<12}{n:>7}{seeds:>6}{radius:>8}{rate:>16,.0f}{target:>12,}'
              f'{wall:>8.1f}  {chunks[0][1]:,.0f} -> {chunks[-1][1]:,.0f}', flush=True)
        if kernels.AVAILABLE and (n <= 400 or math.isinf(radius)):
            kernels.AVAILABLE = False
            slow = sorted(case(behaviour, n, seeds, radius, iterations)[0]
                          for _ in range(args.repeat))[args.repeat // 2]
            kernels.AVAILABLE = True
            print(f'{"  numpy only":<33}{slow:>16,.0f}   (kernels x{rate / slow:.2f})',
                  flush=True)
    print('all targets met' if ok else 'some targets NOT met')
    return 0 if ok else 1


BODY_TARGETS = {100: (0.30, 0.15), 1000: (0.20, 0.10)}   # of the point robots' throughput


def bodies(iterations, repeat):
    """Bodies on and off, and with avoidance, in the same run: the ratios to point robots."""
    body = {'body_radius': 0.06}
    print(f"{'case':<40}{'robot-steps/s':>16}{'of points':>11}{'target':>8}")
    ok = True
    for behaviour, n, seeds, radius in (('aggregation', 100, 32, 20.0),
                                        ('rendezvous', 100, 32, 20.0),
                                        ('aggregation', 1000, 1, 5.0)):
        rates = {}
        for label, extra in (('points', {}), ('bodies', body),
                             ('bodies + avoidance', dict(body, avoidance=True))):
            rates[label] = sorted(case(behaviour, n, seeds, radius, iterations, **extra)[0]
                                  for _ in range(repeat))[repeat // 2]
            share = rates[label] / rates['points']
            goal = {'points': '', 'bodies': BODY_TARGETS[n][0],
                    'bodies + avoidance': BODY_TARGETS[n][1]}[label]
            ok &= goal == '' or share >= goal
            print(f'{behaviour + f" N = {n} x {seeds}, " + label:<40}{rates[label]:>16,.0f}'
                  f'{share:>11.0%}{goal if goal == "" else f"{goal:.0%}":>8}', flush=True)
    print('all targets met' if ok else 'some targets NOT met')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
