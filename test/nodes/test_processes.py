# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Whole runs as processes: failures, Ctrl-C, concurrent swarms, realtime, installed nodes."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import psutil
import pytest
from helpers import batch, clock_reached, kill_robots, new_domain, reap, ROOT, run_pausing, spawn
from helpers import assert_same_bits, SPAWN, zombie_segments

from swarm_polar.core import metrics
from swarm_polar.core.params import SwarmParams
from swarm_polar.sim import scenarios
from swarm_polar.spawner.dds import MANY_PROCESSES



def _descendants(proc):
    return psutil.Process(proc.pid).children(recursive=True)


def _gone(procs, timeout=10.0):
    _, alive = psutil.wait_procs(procs, timeout=timeout)
    return alive


@pytest.mark.parametrize('behaviour', ['rendezvous', 'aggregation'])
def test_kill_minus_9_of_one_robot_process(tmp_path, ros_env, behaviour):
    out = tmp_path / 'run.json'
    cmd = SPAWN + ['--params-file', str(ROOT / 'config' / f'{behaviour}.yaml'), '--with-world',
                   '--robots', '10', '--processes', '3', '--seed', '4', '--set', 'deadline=2.0',
                   '--iterations', '3000', '--quiet', '--json', str(out)]
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    children, err = kill_robots(proc, '0-3')
    assert proc.returncode == 1, err[-2000:]
    assert 'robots 0-3' in err
    assert not _gone(children)           # every process the spawner started has exited
    doc = json.loads(out.read_text())
    run = doc['runs'][0]
    assert run['failed'] == [0, 1, 2, 3]
    assert run['crashed_processes'] == ['robots 0-3']
    params = SwarmParams.from_mapping(doc['parameters'])
    final = np.array(run['final_postures'])[4:, :2]
    initial = scenarios.initial_postures(params, params.seed)[4:, :2]
    if behaviour == 'rendezvous':
        point = scenarios.landmarks(params, params.seed)[0]
        assert np.linalg.norm(final - point, axis=1).max() <= params.zone_radius
    else:
        assert metrics.total_distance(final) > 0.5 * metrics.total_distance(initial)
        assert metrics.cluster_sizes(final, params.t_close)[0] >= 3


def test_kill_minus_9_of_a_forked_robot_process(tmp_path, ros_env):
    # Beyond MANY_PROCESSES robot processes the fork server forks them: a forked one killed
    # is reported by its group as a started one is, its robot fails, every process exits.
    out = tmp_path / 'run.json'
    n = MANY_PROCESSES + 4
    cmd = SPAWN + ['--params-file', str(ROOT / 'config' / 'aggregation.yaml'), '--with-world',
                   '--robots', str(n), '--processes', str(n), '--set', 'deadline=2.0',
                   '--iterations', '600', '--quiet', '--json', str(out)]
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        children, err = kill_robots(proc, '5-5', start_timeout=90.0)
    finally:
        reap(proc)
    assert proc.returncode == 1, err[-2000:]
    assert 'process "robots 5-5"' in err
    assert not _gone(children)
    run = json.loads(out.read_text())['runs'][0]
    assert run['failed'] == [5]
    assert run['crashed_processes'] == ['robots 5-5']
    assert run['steps'] == 600


def test_a_run_whose_robots_all_died_ends_soon(ros_env):
    # Lockstep with nobody left must not wait for answers that cannot come (it used to step
    # once per deadline, for ever); the world gives up and the spawner says so.
    cmd = SPAWN + ['--params-file', str(ROOT / 'config' / 'aggregation.yaml'), '--with-world',
                   '--robots', '3', '--processes', '1', '--iterations', '1000000',
                   '--set', 'deadline=2.0', '--quiet']
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert clock_reached(2.0), 'the run did not start'
        children = _descendants(proc)
        [victim] = [c for c in children if 'robot_group' in ' '.join(c.cmdline())]
        start = time.monotonic()
        victim.send_signal(signal.SIGKILL)
        _, err = proc.communicate(timeout=60)
        assert time.monotonic() - start < 20
        assert proc.returncode == 1
        assert 'every robot failed; giving up' in err
        assert not _gone(children)
    finally:
        reap(proc)


def test_a_robot_process_paused_for_a_while_changes_no_trajectory(tmp_path, ros_env):
    # SIGSTOP one robot process mid-run for longer than stale_after (not the deadline): the
    # world waits for its robots. The others answered: the world's keepalive (their compass
    # again) keeps their sensing fresh, so they publish no stop that could replace or become a
    # step's answer, and the resumed robots answer: the run still equals the batch engine's.
    # (The pause stays under 1 s, Fast DDS's shared-memory port health timeout: a longer stall
    # of a robot's own process can lose its readings until a reliable repair, and its stop
    # then is its step's answer. A process stopped inside a shared-memory send or receive can
    # also hold up the world's send to it, a few runs in a hundred: the robots whose readings
    # come after it go stale and stop, and the world drops those stops, which came before
    # their readings; docs/ARCHITECTURE.md.)
    config = ROOT / 'config' / 'aggregation.yaml'
    options = ['--robots', '10', '--seed', '5', '--iterations', '600']
    lines, ros = _run_pausing_robots_4_to_6(tmp_path, ros_env, config, options)
    end = next(k for k, line in enumerate(lines) if '[world]: finished' in line)
    stale = [line for line in lines[:end] if 'sensing stale' in line]
    assert not stale or ros['send_stalls'] > 0, lines[:end][-40:]
    ref = batch(config, *options, json_path=tmp_path / 'batch.json')['runs'][0]
    assert ros['failed'] == []
    assert_same_bits(np.array(ros['final_postures']), np.array(ref['final_postures']))


def _run_pausing_robots_4_to_6(tmp_path, ros_env, config, options):
    """A 3-process lockstep run whose process of robots 4-6 is stopped for 0.9 s after
    ~0.3 s of stepping: its log lines and its summary's run."""
    args = ['--params-file', str(config), '--with-world', '--processes', '3',
            '--set', 'stale_after=0.4', *options]
    return run_pausing(ros_env, args, '4-6', 0.3, 0.9, tmp_path / 'ros.json', timeout=120)


def test_robots_serve_a_world_that_was_restarted(tmp_path, ros_env):
    # The two-terminal workflow: the robots keep running while the world is run again. They
    # must see the first world go and the second come (their replies wait for a matched world,
    # kept by matched events), with a stale_after long enough that they never stop meanwhile.
    params = tmp_path / 'params.yaml'
    params.write_text((ROOT / 'config' / 'aggregation.yaml').read_text()
                      .replace('robots: 10', 'robots: 3\n    stale_after: 60.0')
                      .replace('iterations: 2000', 'iterations: 100'))
    ros = ['--ros-args', '--params-file', str(params)]
    robots = subprocess.Popen([sys.executable, '-m', 'swarm_polar.nodes.robot_group',
                               '--indices', '0-2', *ros], env=ros_env)
    try:
        for _ in range(2):
            world = subprocess.run([sys.executable, '-m', 'swarm_polar.nodes.world', *ros],
                                   env=ros_env, capture_output=True, text=True, timeout=60)
            assert world.returncode == 0, world.stderr[-2000:]
            assert 'finished: 100 steps' in world.stderr and '0 failed' in world.stderr
        assert robots.poll() is None
    finally:
        reap(robots)


def test_ctrl_c_stops_every_process_within_seconds(ros_env):
    cmd = SPAWN + ['--params-file', str(ROOT / 'config' / 'aggregation.yaml'), '--with-world',
                   '--robots', '6', '--processes', '3', '--iterations', '1000000', '--quiet']
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        assert clock_reached(2.0)
        children = _descendants(proc)
        assert len(children) >= 4               # world + 3 robot processes
        start = time.monotonic()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=15) == 130
        assert not _gone(children, timeout=5)
        assert time.monotonic() - start < 12
    finally:
        reap(proc)


def test_sigterm_to_the_spawner_stops_even_a_child_that_cannot_act_on_signals(ros_env):
    # `timeout` or a service manager stops the spawner with SIGTERM. A child stuck in C code
    # never runs its Python signal handler; a SIGSTOPped world stands for it here. The spawner
    # must escalate to SIGKILL rather than die and leave it to its parent-death SIGTERM.
    cmd = SPAWN + ['--params-file', str(ROOT / 'config' / 'aggregation.yaml'), '--with-world',
                   '--robots', '2', '--processes', '1', '--iterations', '1000000', '--quiet']
    zombie_segments()   # what earlier tests' killed processes left in /dev/shm
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    children = []
    try:
        assert clock_reached(2.0)
        children = _descendants(proc)
        [world] = [c for c in children if 'nodes.world' in ' '.join(c.cmdline())]
        world.send_signal(signal.SIGSTOP)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 130
        assert not _gone(children, timeout=5)
        # the killed world's shared-memory segment (~33 MB) is removed, not left to pile up
        assert zombie_segments() == 0
    finally:
        reap(proc)
        for child in children:   # a spawner that died at once left them behind
            try:
                child.kill()
            except psutil.NoSuchProcess:
                pass


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_or_sigterm_writes_the_summary_of_the_steps_so_far(tmp_path, ros_env, mode,
                                                                   signum):
    out = tmp_path / 'rt.json'
    cmd = SPAWN + ['--params-file', str(ROOT / 'config' / 'rendezvous.yaml'), '--with-world',
                   '--robots', '4', '--processes', '2', '--set', f'mode={mode}',
                   '--set', 'realtime_factor=4', '--iterations', '1000000',
                   '--record', str(tmp_path / 'rt.mcap'), '--json', str(out)]
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert clock_reached(2.0)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=20)
        assert proc.returncode == 130, err[-2000:]
        assert 'exited with status' not in err, err[-2000:]   # every child: 0 or 130
        run = json.loads(out.read_text())['runs'][0]
        assert run['interrupted'] and 2.0 / 0.22 <= run['steps'] < 1000000
        assert len(run['final_postures']) == 4 and run['failed'] == []
        assert run['landmarks'] == [list(scenarios.landmarks(
            SwarmParams(behaviour='rendezvous', robots=4), 0)[0])]
    finally:
        reap(proc)


def test_two_swarms_at_once_do_not_see_each_other(tmp_path, ros_env):
    config = ROOT / 'config' / 'aggregation.yaml'
    procs = []
    for k in range(2):
        env = dict(ros_env, ROS_DOMAIN_ID=str(new_domain()))
        cmd = SPAWN + ['--params-file', str(config), '--with-world', '--robots', '6',
                       '--seed', str(k + 1), '--iterations', '600', '--quiet',
                       '--json', str(tmp_path / f'ros{k}.json')]
        procs.append(subprocess.Popen(cmd, env=env, stderr=subprocess.PIPE, text=True))
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err[-2000:]
    for k in range(2):
        ros = json.loads((tmp_path / f'ros{k}.json').read_text())
        ref = batch(config, '--robots', '6', '--seed', str(k + 1), '--iterations', '600',
                    json_path=tmp_path / f'batch{k}.json')
        a = np.array(ros['runs'][0]['final_postures'])
        b = np.array(ref['runs'][0]['final_postures'])
        assert np.abs(a[:, :2] - b[:, :2]).max() <= 1e-9


def test_realtime_mode_steps_on_the_wall_clock(tmp_path, ros_env):
    start = time.monotonic()
    r, doc = spawn(ros_env, '--params-file', str(ROOT / 'config' / 'rendezvous.yaml'),
                   '--with-world', '--robots', '3', '--iterations', '100', '--quiet',
                   '--set', 'mode=realtime', '--set', 'realtime_factor=20',
                   json_path=tmp_path / 'rt.json')
    assert r.returncode == 0, r.stderr[-2000:]
    # 100 steps of 0.22 s at 20x real time cannot take less than 1.1 s of wall time.
    assert doc['wall_seconds'] >= 100 * 0.22 / 20 * 0.95
    assert time.monotonic() - start >= 1.1
    params = SwarmParams.from_mapping(doc['parameters'])
    initial = scenarios.initial_postures(params, params.seed)
    final = np.array(doc['runs'][0]['final_postures'])
    assert np.linalg.norm(final[:, :2] - initial[:, :2], axis=1).min() > 1.0


def test_installed_nodes_run_the_ros2_run_way(tmp_path, ros_env):
    """world and robot from install/swarm_polar/lib/swarm_polar, as `ros2 run` starts them."""
    lib = ROOT / 'install' / 'swarm_polar' / 'lib' / 'swarm_polar'
    env = dict(ros_env, AMENT_PREFIX_PATH=f"{ROOT / 'install' / 'swarm_polar'}:{sys.prefix}")
    params = tmp_path / 'params.yaml'
    params.write_text((ROOT / 'config' / 'aggregation.yaml').read_text()
                      .replace('robots: 10', 'robots: 2').replace('iterations: 2000',
                                                                  'iterations: 50'))
    robots = [subprocess.Popen([str(lib / 'robot'), '--ros-args', '-r', f'__ns:=/robot_{i}',
                                '--params-file', str(params)], env=env,
                               stderr=subprocess.DEVNULL) for i in range(2)]
    try:
        world = subprocess.run([str(lib / 'world'), '--ros-args', '--params-file', str(params)],
                               env=env, capture_output=True, text=True, timeout=60)
    finally:
        for r in robots:
            r.send_signal(signal.SIGINT)
        codes = [r.wait(timeout=10) for r in robots]
    assert world.returncode == 0, world.stderr[-2000:]
    assert 'finished: 50 steps' in world.stderr
    assert codes == [0, 0]


def test_bad_options_are_one_line_errors(ros_env):
    r = subprocess.run(SPAWN + ['--robots', '3', '--processes', '5'], env=ros_env,
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and '--processes 5 is more than the 3 robots' in r.stderr
    for ids, message in (('2-5', 'robots are 0..3'), ('a-b', 'expected e.g. 0-49')):
        r = subprocess.run(SPAWN + ['--robots', '4', '--robot-ids', ids], env=ros_env,
                           capture_output=True, text=True, timeout=30)
        assert r.returncode == 2 and message in r.stderr and r.stderr.count('\n') == 1
    r = subprocess.run(SPAWN + ['--set', 'deadline=-1'], env=ros_env, capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 2 and "'deadline'" in r.stderr and 'Traceback' not in r.stderr
    assert os.environ.get('ROS_DOMAIN_ID') == ros_env['ROS_DOMAIN_ID']
