# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
One swarm across three hosts: network namespaces joined by a bridge (helpers.Hosts), the world
on host 0 and three robots on each of hosts 1 and 2, a spawner on each host. Discovery by
multicast, by static peers and through a discovery server; random loss and a partition
injected with nftables inside the hosts.
"""

import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from swarm_polar.recording import replay

from helpers import batch, Hosts, new_domain, reap, ROOT, SPAWN

CONFIG = ROOT / 'config' / 'aggregation.yaml'
ROBOT_HOSTS = {1: '0-2', 2: '3-5'}


@pytest.fixture
def hosts():
    if os.geteuid() != 0:
        pytest.fail('the multi-host tests create network namespaces: they need root')
    with Hosts(3) as made:
        yield made


def _env(hosts, discovery):
    env = dict(os.environ, ROS_DOMAIN_ID=str(new_domain()), ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET')
    if discovery == 'static peers':       # no multicast: each host names the others
        env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   ROS_STATIC_PEERS=';'.join(hosts.addresses))
    elif discovery == 'discovery server':
        env['ROS_DISCOVERY_SERVER'] = f'{hosts.addresses[0]}:11811'
    return env


def _run(hosts, env, tmp_path, *options, record=False, during=None):
    """The world's host and the two robot hosts; returns (world's stderr, summary). during()
    is called once the world runs."""
    common = ['--params-file', str(CONFIG), '--robots', '6', '--seed', '3',
              '--domain-id', env['ROS_DOMAIN_ID'], *options]
    extra = ['--record', str(tmp_path / 'run.mcap')] if record else []
    procs = [hosts.popen(0, [*SPAWN, *common, '--with-world', '--robot-ids', '', *extra,
                             '--json', str(tmp_path / 'run.json')], env,
                         stderr=subprocess.PIPE, text=True)]
    procs += [hosts.popen(k, [*SPAWN, *common, '--robot-ids', ids, '--quiet'], env,
                          stderr=subprocess.PIPE, text=True)
              for k, ids in ROBOT_HOSTS.items()]
    lines, running = [], threading.Event()

    def read():   # the world host's stderr, noting when the run is under way
        for line in procs[0].stderr:
            lines.append(line)
            if 'all robots connected after' in line:
                running.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        if during is not None:
            assert running.wait(120), ''.join(lines)[-3000:]
            during()
        procs[0].wait(timeout=150)
        reader.join(timeout=10)
        err = ''.join(lines)
        for p in procs[1:]:
            _, robots_err = p.communicate(timeout=60)
            assert p.returncode == 0, robots_err[-2000:]
    finally:
        for p in procs:
            reap(p)
    assert procs[0].returncode in (0, 1), err[-3000:]
    assert (tmp_path / 'run.json').exists(), err[-3000:]
    return err, json.loads((tmp_path / 'run.json').read_text())


def test_a_step_of_readings_to_another_host_overflows_no_socket(hosts):
    # The world's readings of one step for 100 robots that sense one another (2.4 kB each),
    # ten steps in a row, to a robot host: its socket keeps them all (4 MB buffers, the
    # guard's profile), where with Linux's default 208 kB datagrams were dropped and waited
    # for a repair.
    env = _env(hosts, 'multicast')
    peer = [sys.executable, str(ROOT / 'test' / 'nodes' / 'burst_peer.py')]
    before = hosts.receive_buffer_drops(1)
    pub = hosts.popen(0, [*peer, 'pub', '100', '10'], env)
    sub = hosts.popen(1, [*peer, 'sub', '100', '10'], env, stdout=subprocess.PIPE, text=True)
    try:
        out, _ = sub.communicate(timeout=120)
    finally:
        reap(sub)
        reap(pub)
    assert out.strip() == 'received 1000'
    assert hosts.receive_buffer_drops(1) - before == 0


def _server(hosts, env):
    return hosts.popen(0, [sys.executable, '-m', 'swarm_polar', 'discovery-server', '--address',
                           hosts.addresses[0]], env, stderr=subprocess.DEVNULL)


@pytest.mark.parametrize('discovery, loss', [('multicast', 0), ('multicast', 5),
                                             ('static peers', 0), ('discovery server', 0)])
def test_lockstep_across_three_hosts_equals_the_batch_run(hosts, tmp_path, discovery, loss):
    env = _env(hosts, discovery)
    server = _server(hosts, env) if discovery == 'discovery server' else None
    for k in range(3 if loss else 0):
        hosts.loss(k, loss)                # every link: each host drops 5% of what it gets
    try:
        err, doc = _run(hosts, env, tmp_path, '--iterations', '400')
    finally:
        if server is not None:
            reap(server)
    for k in range(3 if loss else 0):      # the loss happened: each host dropped ~5%
        received, dropped = hosts.counters(k, 'faults')
        assert dropped > 0 and 0.5 * loss < 100 * dropped / received < 2 * loss, (received,
                                                                                 dropped)
    ros = doc['runs'][0]
    ref = batch(CONFIG, '--robots', '6', '--seed', '3', '--iterations', '400',
                json_path=tmp_path / 'batch.json')['runs'][0]
    assert ros['failed'] == [] and ros['steps'] == 400, err[-3000:]
    assert np.array_equal(np.array(ros['final_postures']), np.array(ref['final_postures']))


def _cut_for_five_seconds(hosts, after, dropped):
    """A during() for _run: host 2 cut off for 5 s, `after` s into the run; what the cut
    dropped, [in, out], goes to `dropped`."""
    def cut():
        time.sleep(after)
        hosts.partition(2)
        time.sleep(5.0)
        dropped.extend(hosts.heal(2))
    return cut


def test_a_partitioned_robot_host_fails_its_robots_in_lockstep(hosts, tmp_path):
    dropped = []                           # a second into the run (65 steps/s: 2000 ~30 s)
    cut_for_five_seconds = _cut_for_five_seconds(hosts, 1.0, dropped)

    err, doc = _run(hosts, _env(hosts, 'multicast'), tmp_path, '--iterations', '2000',
                    '--set', 'deadline=2.0', during=cut_for_five_seconds)
    run = doc['runs'][0]
    assert min(dropped) > 0, dropped                     # the cut dropped both ways
    assert run['failed'] == [3, 4, 5], err[-3000:]       # host 2's robots, as if killed
    assert run['steps'] == 2000                          # and the run went on to its end
    assert 'failed robots: [3, 4, 5]' in err


def _longest(mask):
    """(start, length) of the longest run of True in a 1-D bool array."""
    best, start, k = (0, 0), None, 0
    for k, value in enumerate(list(mask) + [False]):
        if value and start is None:
            start = k
        elif not value and start is not None:
            best = max(best, (k - start, start))
            start = None
    return best[1], best[0]


def test_a_partitioned_robot_host_stops_and_rejoins_in_realtime(hosts, tmp_path):
    dropped = []                           # a few seconds into the run (90 steps: 20 s)
    cut_for_five_seconds = _cut_for_five_seconds(hosts, 3.0, dropped)

    err, doc = _run(hosts, _env(hosts, 'multicast'), tmp_path, '--iterations', '90',
                    '--set', 'mode=realtime', '--set', 'deadline=10.0',
                    '--behaviour', 'rendezvous', record=True, during=cut_for_five_seconds)
    assert min(dropped) > 0, dropped                     # the cut dropped both ways
    assert doc['runs'][0]['failed'] == [], err[-3000:]   # nobody was failed: they rejoined
    # Host 2's three robots went on their last commands (late) for most of the cut.
    assert doc['runs'][0]['realtime']['late_commands'] >= 3 * int(3.0 / 0.22)
    poses = replay.load(str(tmp_path / 'run.mcap'))['poses']
    assert len(poses) == 91                              # every step recorded
    moved = np.linalg.norm(np.diff(poses[:, :, :2], axis=0), axis=-1)     # (T - 1, N)
    cut_off = (moved[:, 3:].max(axis=1) == 0.0) & (moved[:, :3].max(axis=1) > 0.0)
    start, length = _longest(cut_off)
    # Host 2's robots stood still (the world's cmd_vel watchdog: command_timeout) while the
    # others went on, for most of the 5 s cut at 0.22 s a step ...
    assert length >= int(3.0 / 0.22), (start, length)
    # ... and moved again once the network healed.
    assert moved[start + length:, 3:].max() > 0.0
