# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The swarm across three hosts (network namespaces: the world on one, half the robots on each
of two others, multicast discovery) against the same swarm on one host, with and without 5%
random loss on every link; then realtime under 0, 1, 5 and 20% loss, and how far each run's
final metrics end from the lossless run's. Needs root (it creates the namespaces, as the
tests do: test/helpers.py, Hosts).

Run: sudo .venv/bin/python benchmarks/bench_hosts.py [--robots 100] [--iterations 400]
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'test'))

from helpers import Hosts  # noqa: E402
from swarm_polar.machine import describe, recorded  # noqa: E402

SPAWN = [sys.executable, os.path.join(ROOT, 'scripts', 'spawn_swarm.py')]
CONFIG = os.path.join(ROOT, 'config', 'aggregation.yaml')


def _figures(err, doc):
    connected = re.search(r'all robots connected after ([\d.]+) s', err)
    rate = re.search(r'finished: (\d+) steps in ([\d.]+) s', err)   # the rate to 0.1
    run = doc['runs'][0]
    realtime = run.get('realtime', {})
    return {'discovery_s': float(connected.group(1)) if connected else float('nan'),
            'steps_per_s': (round(int(rate.group(1)) / float(rate.group(2)), 1) if rate
                            else float('nan')),
            'period_mean_ms': 1e3 * realtime.get('period_mean', float('nan')),
            'period_std_ms': 1e3 * realtime.get('period_std', float('nan')),
            'late_commands': realtime.get('late_commands'),
            'period_overruns': realtime.get('period_overruns'),
            'final_average_distance': run['final']['average_distance'],
            'failed': len(run['failed'])}


def one_host(robots, options):
    """The swarm on this host (LOCALHOST, the spawner's own profile)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'run.json')
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID='61')
        r = subprocess.run([*SPAWN, '--params-file', CONFIG, '--robots', str(robots),
                            '--with-world', '--processes', '2', '--json', out, *options],
                           env=env, capture_output=True, text=True, timeout=900)
        return _figures(r.stderr, json.load(open(out)))


def three_hosts(robots, options, loss=0):
    """World on host 0, robots split over hosts 1 and 2, multicast, `loss`% on every link."""
    half = robots // 2
    with Hosts(3, tag=8800) as hosts, tempfile.TemporaryDirectory() as tmp:
        for k in range(3 if loss else 0):
            hosts.loss(k, loss)
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET', ROS_DOMAIN_ID='62')
        common = [*SPAWN, '--params-file', CONFIG, '--robots', str(robots), '--domain-id',
                  '62', *options]
        out = os.path.join(tmp, 'run.json')
        world = hosts.popen(0, [*common, '--with-world', '--robot-ids', '', '--json', out],
                            env, stderr=subprocess.PIPE, text=True)
        others = [hosts.popen(k, [*common, '--robot-ids', ids, '--quiet'], env,
                              stderr=subprocess.DEVNULL)
                  for k, ids in ((1, f'0-{half - 1}'), (2, f'{half}-{robots - 1}'))]
        _, err = world.communicate(timeout=900)
        for p in others:
            p.wait(timeout=60)
        return _figures(err, json.load(open(out)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--robots', type=int, default=100)
    parser.add_argument('--iterations', type=int, default=400)
    parser.add_argument('--lockstep-only', action='store_true')
    args = parser.parse_args()
    print(describe(), flush=True)
    lockstep = ['--iterations', str(args.iterations), '--quiet']
    base = one_host(args.robots, lockstep)
    print(f'lockstep, one host: {base}', flush=True)
    for loss in (0, 5):
        got = three_hosts(args.robots, lockstep, loss)
        print(f'lockstep, three hosts, {loss}% loss: {got} '
              f'({got["steps_per_s"] / base["steps_per_s"]:.0%} of one host)', flush=True)
    if not args.lockstep_only:
        _realtime(args.robots)


def _realtime(robots):
    """Realtime at t_s / 2 under 0, 1, 5 and 20% loss, against the lossless run."""
    realtime = ['--iterations', '300', '--set', 'mode=realtime', '--set', 'realtime_factor=2',
                '--quiet']
    ref = None
    for loss in (0, 1, 5, 20):
        got = three_hosts(robots, realtime, loss)
        ref = ref or got
        gap = got['final_average_distance'] - ref['final_average_distance']
        print(f'realtime (t_s / 2), three hosts, {loss}% loss: {got}; final average distance '
              f'{gap:+.3f} m from the lossless run', flush=True)


if __name__ == '__main__':
    sys.exit(recorded(main))
