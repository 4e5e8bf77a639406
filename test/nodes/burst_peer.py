# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
A world's burst of readings to another host, for test_hosts.py: the publisher sends every
robot's `rab` (a table of ROWS rows, ready CDR bytes) BURSTS times in a row, as the world does
each step; the subscriber takes them as a robot process does. Both start with the guard's
profile (swarm_polar.guard.prepare), as every swarm process off one host does.

    python burst_peer.py pub|sub N BURSTS

The subscriber prints 'received K' when it has all N x BURSTS (or after TIMEOUT s) and exits;
the publisher spins until it is stopped, so that it can repair what was lost.
"""

import sys
import time

ROLE, N, BURSTS = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
ROWS = 99        # every robot senses the 99 others: 2.4 kB of values a message
TIMEOUT = 60.0   # s

from swarm_polar import graph, guard  # noqa: E402

guard.prepare(['-p', f'robots:={N}'])

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402

from swarm_polar.nodes import qos, wire  # noqa: E402


def publish(node):
    pubs = [node.create_publisher(Float64MultiArray, f'/{graph.robot_name(i)}/{graph.RAB}',
                                  qos.ROBOT) for i in range(N)]
    start = time.monotonic()
    while any(p.get_subscription_count() == 0 for p in pubs):
        if time.monotonic() - start > TIMEOUT:
            sys.exit('burst_peer: the subscriber never matched')
        rclpy.spin_once(node, timeout_sec=0.05)
    table = wire.table_encoder(graph.RAB_COLUMNS).encode(np.ones((ROWS, len(graph.RAB_COLUMNS))))
    for _ in range(BURSTS):
        for p in pubs:
            p.publish(table)
    while True:
        rclpy.spin_once(node, timeout_sec=0.1)


def subscribe(node):
    got = [0]

    def count(_data):
        got[0] += 1

    for i in range(N):
        node.create_subscription(Float64MultiArray, f'/{graph.robot_name(i)}/{graph.RAB}',
                                 count, qos.ROBOT, raw=True)
    start = time.monotonic()
    while got[0] < N * BURSTS and time.monotonic() - start < TIMEOUT:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(f'received {got[0]}', flush=True)


rclpy.init()
node = rclpy.create_node(f'burst_{ROLE}', start_parameter_services=False, enable_rosout=False)
(publish if ROLE == 'pub' else subscribe)(node)
