# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Large swarms through real nodes (issue: 1000 robots and the bound on N): 300 robots in three
processes equal the batch engine bit for bit; 1000 robots run in realtime mode and their
recording holds every step; a robot process that falls steps behind a realtime world of 1000
gathered robots loses none of its readings. The speeds are measured in benchmarks/bench_ros.py,
not here.
"""

import collections

import numpy as np
from mcap.reader import make_reader

from helpers import assert_same_bits, batch, ROOT, run_pausing, spawn
from swarm_polar.recording import replay

CONFIG = ROOT / 'config' / 'aggregation.yaml'


def test_300_robots_in_3_processes_equal_the_batch_engine(tmp_path, ros_env):
    # Above ALL_PAIRS_MAX robots the world's rab tables come from cell lists (sim/kernels.py
    # neighbour_lists): the batch engine selects from the same geometry.
    options = ['--robots', '300', '--seed', '3', '--iterations', '50']
    r, ros = spawn(ros_env, '--params-file', str(CONFIG), '--with-world', '--processes', '3',
                   '--quiet', '--record', str(tmp_path / 'ros.mcap'), *options, timeout=300,
                   json_path=tmp_path / 'ros.json')
    assert r.returncode == 0, r.stderr[-3000:]
    ref = batch(CONFIG, *options, '--mcap', str(tmp_path / 'batch.mcap'),
                json_path=tmp_path / 'batch.json')['runs'][0]
    run = ros['runs'][0]
    assert run['failed'] == [] and run['steps'] == 50
    ros_poses = replay.load(str(tmp_path / 'ros.mcap'))['poses']
    assert ros_poses.shape == (51, 300, 3)
    assert_same_bits(ros_poses, replay.load(str(tmp_path / 'batch.mcap'))['poses'])
    assert_same_bits(np.array(run['final_postures']), np.array(ref['final_postures']))


def test_1000_robots_in_realtime_are_recorded_every_step(tmp_path, ros_env):
    # 1000 robots through real nodes in realtime, recorded every step, with the default
    # deadline (5 s): no healthy robot may be failed. The run outlasts start_timeout, so that a
    # robot that never answered would have been failed. Measured: 100-step runs beside one and
    # two busy loops (the machine's 2 cores taken), period at most 0.27 s, none failed.
    steps, path, start_timeout = 190, tmp_path / 'run.mcap', 35.0
    r, ros = spawn(ros_env, '--params-file', str(CONFIG), '--with-world', '--robots', '1000',
                   '--processes', '4', '--iterations', str(steps), '--set', 'mode=realtime',
                   '--set', f'start_timeout={start_timeout}', '--record', str(path), '--quiet',
                   timeout=600, json_path=tmp_path / 'ros.json')
    assert r.returncode == 0, r.stderr[-3000:]
    run = ros['runs'][0]
    why = [line for line in r.stderr.splitlines() if ' failed at step ' in line]
    assert run['steps'] == steps and run['failed'] == [], (len(why), why[:5], why[-5:])
    assert run['realtime']['period_target'] == 0.22
    assert steps * run['realtime']['period_mean'] > start_timeout + 5.0
    # Late commands (a robot moving on its previous command) stay under 10% of robot-steps.
    assert run['realtime']['late_commands'] < 0.1 * steps * 1000, run['realtime']
    counts = collections.Counter()
    with open(path, 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages():
            counts[channel.topic] += 1
    for topic in ('/clock', '/swarm/poses', '/swarm/metrics', '/tf'):
        assert counts[topic] == steps + 1, (topic, counts)
    assert counts['/swarm/commands'] == steps
    poses = replay.load(str(path))['poses']
    moved = np.linalg.norm(poses[-1, :, :2] - poses[0, :, :2], axis=-1)
    assert moved.min() > 0.0, np.count_nonzero(moved == 0.0)   # every robot moved


def test_a_robot_process_steps_behind_a_realtime_world_loses_no_readings(tmp_path, ros_env):
    # 1000 robots gathered in 3 m, so that each senses the 999 others (24 MB of readings a
    # step), in one robot process, realtime. The process is stopped for 0.5 s (2-3 steps): the
    # world's readings of those steps must still be in shared memory when it resumes
    # (spawner/dds.py, shared_memory_sizes), so that its robots catch up at once. With 32 MB
    # segments the world's writes recycled buffers not yet read, and each lost sample waited
    # for a reliable repair at the writer's next heartbeat (up to 3 s): robots went stale
    # (older than stale_after = 1 s at two checks 0.25 s apart, so after 1.25 s at least), and
    # in a measured run with a 0.6 s pause 275 were failed (deadline 5 s). Measured with the
    # sized segments and a 0.6 s pause: each robot's readings paused once, for 0.83-1.07 s.
    grid = np.stack(np.meshgrid(np.arange(32), np.arange(32)), axis=-1).reshape(-1, 2)[:1000]
    initial = tmp_path / 'gathered.csv'
    np.savetxt(initial, np.column_stack([40.0 + 0.1 * grid, np.zeros(1000)]), delimiter=',',
               header='x,y,theta', comments='')
    args = ['--params-file', str(CONFIG), '--with-world', '--robots', '1000', '--processes',
            '1', '--initial', str(initial), '--iterations', '60', '--set', 'mode=realtime',
            '--set', 'stale_after=1.0', '--set', 'start_timeout=300']
    lines, run = run_pausing(ros_env, args, 'robot_group', 5.0, 0.5, tmp_path / 'ros.json')
    assert run['steps'] == 60 and run['failed'] == [], len(run['failed'])
    end = next(k for k, line in enumerate(lines) if '[world]: finished' in line)
    assert not [line for line in lines[:end] if 'sensing stale' in line], lines[:end][-20:]
