# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The ROS graph: topic names and types, endpoint counts, what each robot subscribes to."""

import subprocess
import sys
import time

import rclpy
from rclpy.context import Context
from rclpy.node import Node
from helpers import reap, ROOT

from swarm_polar.core import behaviours
from swarm_polar.graph import robot_topics

N = 3
ROBOT_TOPICS_IN = {'rab': 'std_msgs/msg/Float64MultiArray', 'imu': 'sensor_msgs/msg/Imu'}
ROBOT_TOPICS_OUT = {'cmd_vel': 'geometry_msgs/msg/Twist',
                    'broadcast': 'std_msgs/msg/Float64MultiArray'}
SWARM_TOPICS = {'/clock': 'rosgraph_msgs/msg/Clock',
                '/swarm/poses': 'std_msgs/msg/Float64MultiArray',
                '/swarm/commands': 'std_msgs/msg/Float64MultiArray',
                '/swarm/events': 'std_msgs/msg/String'}


def _wait(predicate, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.2)
    return False


def _close(node, ctx, proc):
    """Destroy the probe node and its context; stop the spawner (Ctrl-C)."""
    node.destroy_node()
    rclpy.shutdown(context=ctx)
    proc.send_signal(2)
    try:
        proc.wait(timeout=20)
    finally:
        reap(proc)


def test_topic_names_types_and_counts(ros_env):
    # A long flocking run (it has a payload, so every topic exists) with full robot nodes.
    cmd = [sys.executable, str(ROOT / 'scripts' / 'spawn_swarm.py'), '--params-file',
           str(ROOT / 'config' / 'flocking_circle.yaml'), '--robots', str(N), '--with-world',
           '--processes', '1', '--iterations', '100000', '--quiet', '--full-nodes']
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ctx = Context()
    rclpy.init(context=ctx)
    node = Node('graph_probe', context=ctx)
    try:
        expected = dict(SWARM_TOPICS)
        for i in range(N):
            for name, kind in {**ROBOT_TOPICS_IN, **ROBOT_TOPICS_OUT}.items():
                expected[f'/robot_{i}/{name}'] = kind

        def complete():
            # Discovery is eventually consistent: wait for every name and endpoint.
            topics = dict(node.get_topic_names_and_types())
            nodes = set(node.get_node_names_and_namespaces())
            return (all(('robot', f'/robot_{i}') in nodes for i in range(N))
                    and all(t in topics for t in expected)
                    and all(node.count_publishers(t) >= 1 for t in expected)
                    and all(node.count_subscribers(t) >= 1 for t in expected
                            if t.startswith('/robot_') or t == '/swarm/poses'))
        assert _wait(complete, timeout=60), sorted(dict(node.get_topic_names_and_types()))
        topics = dict(node.get_topic_names_and_types())
        for name, kind in expected.items():
            assert topics[name] == [kind], name
        for i in range(N):
            # graph.robot_topics (what the recorder waits for) names the same topics
            own = {t: (kind, 'world' if t.rsplit('/', 1)[1] in ROBOT_TOPICS_IN else 'robot')
                   for t, kind in expected.items() if t.startswith(f'/robot_{i}/')}
            assert robot_topics(i, behaviours.get('flocking')) == own
            for name in ROBOT_TOPICS_IN:          # world -> robot i
                assert node.count_publishers(f'/robot_{i}/{name}') == 1
                assert node.count_subscribers(f'/robot_{i}/{name}') == 1
            for name in ROBOT_TOPICS_OUT:         # robot i -> world
                assert node.count_publishers(f'/robot_{i}/{name}') == 1
                assert node.count_subscribers(f'/robot_{i}/{name}') == 1
        assert node.count_publishers('/swarm/poses') == 1
        assert node.count_subscribers('/swarm/poses') >= 1      # the spawner's monitor
        # Each robot subscribes to its own rab and imu only (plus ROS's parameter events).
        for i in range(N):
            subs = dict(node.get_subscriber_names_and_types_by_node('robot', f'/robot_{i}'))
            own = {f'/robot_{i}/rab', f'/robot_{i}/imu'}
            assert own <= set(subs)
            assert set(subs) - own <= {'/parameter_events', '/clock'}, subs
            pubs = dict(node.get_publisher_names_and_types_by_node('robot', f'/robot_{i}'))
            assert {f'/robot_{i}/cmd_vel', f'/robot_{i}/broadcast'} <= set(pubs)
            assert not {p for p in pubs if p.startswith('/robot_') and
                        not p.startswith(f'/robot_{i}/')}
            assert '/swarm/poses' not in subs
    finally:
        _close(node, ctx, proc)


def test_plain_run_answers_parameters_and_publishes_metrics(ros_env):
    # No --record, no --full-nodes: robot nodes in a shared process still have their parameter
    # services (what `ros2 param list /robot_1/robot` calls), and /swarm/metrics is published.
    cmd = [sys.executable, str(ROOT / 'scripts' / 'spawn_swarm.py'), '--params-file',
           str(ROOT / 'config' / 'aggregation.yaml'), '--robots', '4', '--with-world',
           '--processes', '2', '--iterations', '100000', '--quiet']
    proc = subprocess.Popen(cmd, env=ros_env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ctx = Context()
    rclpy.init(context=ctx)
    node = Node('graph_probe', context=ctx)
    from rclpy.executors import SingleThreadedExecutor
    from rcl_interfaces.srv import GetParameters
    from std_msgs.msg import Float64MultiArray
    metrics = []
    node.create_subscription(Float64MultiArray, '/swarm/metrics', metrics.append, 10)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        client = node.create_client(GetParameters, '/robot_1/robot/get_parameters')
        assert client.wait_for_service(timeout_sec=60)
        future = client.call_async(GetParameters.Request(names=['behaviour', 'robots']))
        executor.spin_until_future_complete(future, timeout_sec=30)
        values = [v.string_value or v.integer_value for v in future.result().values]
        assert values == ['aggregation', 4]
        end = time.monotonic() + 60
        while len(metrics) < 5 and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.2)
        assert len(metrics) >= 5 and metrics[-1].layout.dim[1].label.startswith('t')
    finally:
        executor.shutdown()
        _close(node, ctx, proc)
