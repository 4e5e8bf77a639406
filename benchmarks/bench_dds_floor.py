# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The floor of a lockstep step: the swarm's messages alone, with no sensing, no behaviour and
no integration. A `world` process publishes every robot's `rab` (a table of --rows rows) and
`imu`, ready-made bytes, and waits for every `cmd_vel`; robot processes answer each robot's
pair of readings at once with ready-made Twist bytes. Topics, QoS, message types, the
spawner's Fast DDS profile, raw subscriptions and the EventsExecutor are the real swarm's
(swarm_polar.graph, nodes.qos, spawner.dds, nodes.runtime), so no lockstep run of the same
N and processes can be faster than this on the same machine. With --hosts the world runs in
one network namespace and the robot processes in two others (as benchmarks/bench_hosts.py
runs the swarm: multicast discovery, UDP, the guard's off-host profile; needs root).

Run: .venv/bin/python benchmarks/bench_dds_floor.py [--robots 1000] [--processes 3]
         [--rows 200] [--steps 60] [--settle 1] [--hosts]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import rclpy
from geometry_msgs.msg import Twist
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray

from swarm_polar import graph, guard
from swarm_polar.machine import describe, recorded
from swarm_polar.nodes import qos, wire
from swarm_polar.nodes.runtime import catch_signals, make_executor
from swarm_polar.spawner import dds
from swarm_polar.spawner.processes import split

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WARMUP = 5   # steps before the clock starts


def _guard(args):
    """The foreign-traffic guard's Fast DDS profile, as every swarm process has it."""
    guard.prepare(['-p', f'robots:={args.robots}'])


def world(args):
    """Publish every robot's readings, wait for every command, repeat; print the figures."""
    _guard(args)
    rclpy.init()
    node = rclpy.create_node('world', start_parameter_services=False, enable_rosout=False)
    names = [graph.robot_name(i) for i in range(args.robots)]
    rab = [node.create_publisher(Float64MultiArray, f'{n}/{graph.RAB}', qos.ROBOT)
           for n in names]
    imu = [node.create_publisher(Imu, f'{n}/{graph.IMU}', qos.ROBOT) for n in names]
    state = {'answers': 0, 'step': 0, 'start': None, 'cpu': None, 'done': False}
    table = wire.table_encoder(graph.RAB_COLUMNS).encode(np.ones((args.rows, 3)))
    compass = wire.CompassEncoder()

    def publish():
        stamp = (state['step'], 0)
        for k, data in enumerate(compass.encode_headings(np.zeros(args.robots), stamp)):
            imu[k].publish(data)
            rab[k].publish(table)

    def on_cmd(_data):
        state['answers'] += 1
        if state['answers'] < args.robots:
            return
        state['answers'] = 0
        state['step'] += 1
        if state['step'] == WARMUP:
            state['start'], state['cpu'] = time.monotonic(), time.process_time()
        if state['step'] == WARMUP + args.steps:
            state['done'] = True
            return
        publish()

    for n in names:
        node.create_subscription(Twist, f'{n}/{graph.CMD_VEL}', on_cmd, qos.ROBOT, raw=True)
    executor = make_executor()
    executor.add_node(node)
    began = time.monotonic()
    while not all(p.get_subscription_count() for p in rab + imu) \
            or any(node.count_publishers(f'{n}/{graph.CMD_VEL}') == 0 for n in names):
        executor.spin_once(timeout_sec=0.1)
    matched = time.monotonic() - began
    time.sleep(args.settle)   # let the robots' side finish matching, and discovery go quiet
    publish()
    never = Future()
    while not state['done']:
        executor.spin_until_future_complete(never, timeout_sec=0.1)
    wall = time.monotonic() - state['start']
    cpu = time.process_time() - state['cpu']
    print(f'matched after {matched:.1f} s; {args.steps} steps in {wall:.2f} s: '
          f'{args.steps / wall:.2f} steps/s; world CPU {1e3 * cpu / args.steps:.0f} ms a step',
          flush=True)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def robots(args):
    """Answer each robot's pair of readings at once with a ready-made command."""
    _guard(args)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    stop = catch_signals()
    command = wire.TwistEncoder().encode(0.1, 0.0)
    executor = make_executor()
    nodes = []      # kept alive for the run
    answered = []   # process CPU time at every answer: the steps' CPU is first to last
    for i in graph.parse_indices(args.indices):
        node = rclpy.create_node('robot', namespace='/' + graph.robot_name(i),
                                 start_parameter_services=False, enable_rosout=False)
        pub = node.create_publisher(Twist, graph.CMD_VEL, qos.ROBOT)
        seen = [0]

        def on_reading(_data, pub=pub, seen=seen):
            seen[0] += 1
            if seen[0] == 2:
                seen[0] = 0
                pub.publish(command)
                answered.append(time.process_time())

        node.create_subscription(Float64MultiArray, graph.RAB, on_reading, qos.ROBOT, raw=True)
        node.create_subscription(Imu, graph.IMU, on_reading, qos.ROBOT, raw=True)
        executor.add_node(node)
        nodes.append(node)
    never = Future()
    while not stop:
        executor.spin_until_future_complete(never, timeout_sec=0.1)
    if len(answered) > 1:
        per_step = (answered[-1] - answered[0]) / len(answered)
        print(f'robots {args.indices}: CPU {1e6 * per_step:.0f} us a robot-step', flush=True)


def _run(groups, run_world):
    """Run the world to its end, then stop the robot processes."""
    try:
        run_world()
    finally:
        for g in groups:
            g.send_signal(2)
        for g in groups:
            g.wait(timeout=60)


def _across_hosts(world_cmd, groups, domain):
    """The world on host 0, the robot processes alternately on hosts 1 and 2."""
    sys.path.insert(0, os.path.join(ROOT, 'test'))
    from helpers import Hosts
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET', ROS_DOMAIN_ID=str(domain))
    with Hosts(3, tag=8700) as hosts:
        robots = [hosts.popen(1 + k % 2, g, env) for k, g in enumerate(groups)]
        _run(robots, lambda: hosts.popen(0, world_cmd, env).wait(timeout=1800))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--robots', type=int, default=1000)
    parser.add_argument('--processes', type=int, default=3)
    parser.add_argument('--rows', type=int, default=200, help='rows of every rab table')
    parser.add_argument('--steps', type=int, default=60)
    parser.add_argument('--settle', type=float, default=1.0, metavar='S',
                        help='seconds between the matching and the first step (let discovery '
                             'go quiet first; default 1)')
    parser.add_argument('--role', choices=('world', 'robots'), help=argparse.SUPPRESS)
    parser.add_argument('--indices', help=argparse.SUPPRESS)
    parser.add_argument('--domain', type=int, default=37)
    parser.add_argument('--hosts', action='store_true',
                        help='world and robots in three network namespaces (root)')
    args = parser.parse_args()
    if args.role == 'world':
        return world(args)
    if args.role == 'robots':
        return robots(args)
    print(describe(), flush=True)
    print(f'N = {args.robots}, {args.processes} robot processes, rab tables of {args.rows} '
          f'rows ({24 * args.rows} bytes of values)', flush=True)
    me = [sys.executable, os.path.abspath(__file__), '--robots', str(args.robots),
          '--rows', str(args.rows), '--steps', str(args.steps), '--settle', str(args.settle)]
    groups = [[*me, '--role', 'robots', '--indices', f'{ids[0]}-{ids[-1]}']
              for ids in split(list(range(args.robots)), args.processes)]
    with tempfile.TemporaryDirectory() as tmp:
        if args.hosts:
            _across_hosts([*me, '--role', 'world'], groups, args.domain)
        else:
            base = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
            env, _, _ = dds.environments(base, tmp, args.processes, domain_id=args.domain,
                                         with_world=True, robots=args.robots)
            _run([subprocess.Popen(g, env=env) for g in groups],
                 lambda: subprocess.run([*me, '--role', 'world'], env=env, check=True,
                                        timeout=1800))


if __name__ == '__main__':
    # the world and robot roles are its own children: only the whole benchmark is recorded
    sys.exit(main() if '--role' in sys.argv else recorded(main))
