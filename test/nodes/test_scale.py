# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Large swarms through real nodes (issue: 1000 robots and the bound on N): 300 robots in three
processes equal the batch engine bit for bit; 1000 robots run in realtime mode and their
recording holds every step. The speeds are measured in benchmarks/bench_ros.py, not here.
"""

import collections

import numpy as np
from mcap.reader import make_reader

from helpers import batch, ROOT, spawn

CONFIG = ROOT / 'config' / 'aggregation.yaml'


def test_300_robots_in_3_processes_equal_the_batch_engine(tmp_path, ros_env):
    # Above ALL_PAIRS_MAX robots the world's rab tables come from cell lists (sim/kernels.py
    # neighbour_lists): the batch engine selects from the same geometry.
    options = ['--robots', '300', '--seed', '3', '--iterations', '50']
    r, ros = spawn(ros_env, '--params-file', str(CONFIG), '--with-world', '--processes', '3',
                   '--quiet', *options, timeout=300, json_path=tmp_path / 'ros.json')
    assert r.returncode == 0, r.stderr[-3000:]
    ref = batch(CONFIG, *options, json_path=tmp_path / 'batch.json')['runs'][0]
    run = ros['runs'][0]
    assert run['failed'] == [] and run['steps'] == 50
    assert np.array_equal(np.array(run['final_postures']), np.array(ref['final_postures']))


def test_1000_robots_in_realtime_are_recorded_every_step(tmp_path, ros_env):
    # On 2 cores the realtime world of 1000 robots falls behind its 0.22 s period (its steps
    # take 0.3-0.9 s), and on a slow moment of the machine robots' commands were taken so late
    # that 267 healthy robots were failed for 5 s of "silence" mid-run (deadline; issue: the
    # bound on N). This test is about the recording at N = 1000: a deadline the run cannot
    # reach keeps every robot in it.
    steps, path = 30, tmp_path / 'run.mcap'
    r, ros = spawn(ros_env, '--params-file', str(CONFIG), '--with-world', '--robots', '1000',
                   '--processes', '4', '--iterations', str(steps), '--set', 'mode=realtime',
                   '--set', 'deadline=60.0', '--record', str(path), '--quiet', timeout=600,
                   json_path=tmp_path / 'ros.json')
    assert r.returncode == 0, r.stderr[-3000:]
    run = ros['runs'][0]
    why = [line for line in r.stderr.splitlines() if ' failed at step ' in line]
    assert run['steps'] == steps and run['failed'] == [], (len(why), why[:5], why[-5:])
    assert run['realtime']['period_target'] == 0.22
    counts = collections.Counter()
    with open(path, 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages():
            counts[channel.topic] += 1
    for topic in ('/clock', '/swarm/poses', '/swarm/metrics', '/tf'):
        assert counts[topic] == steps + 1, (topic, counts)
    assert counts['/swarm/commands'] == steps
