# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The fuzz tests' publisher (a process of its own, with the guard's profile, so that its
messages reach the guarded readers): it plays the robots or the world.

    python fuzz_publisher.py ROLE N        ROLE: robots | world

Prints 'ready' once every topic it publishes is matched by a reader. stdin: frames
`<H topic index><I length><bytes>`; each is published as it is (raw CDR). A frame with index
65535 is a command: b'count' prints the cmd_vel messages heard so far (role world);
b'commands' prints the world's /swarm/commands tables heard since the last time (role robots).
"""

import json
import select
import struct
import sys
import time

import rclpy
from geometry_msgs.msg import Twist
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray, String

from swarm_polar.nodes import qos

ROLE, N = sys.argv[1], int(sys.argv[2])
MATCH_TIMEOUT = 60.0   # s for every topic to find its reader


def topics():
    """(name, type) of what this role publishes, in index order."""
    if ROLE == 'robots':
        return [(f'/robot_{i}/{t}', kind) for i in range(N)
                for t, kind in (('cmd_vel', Twist), ('broadcast', Float64MultiArray))]
    out = [(f'/robot_{i}/{t}', kind) for i in range(N)
           for t, kind in (('rab', Float64MultiArray), ('imu', Imu))]
    return out + [('/clock', Clock), ('/swarm/poses', Float64MultiArray),
                  ('/swarm/commands', Float64MultiArray), ('/swarm/events', String)]


def _read(stream, n):
    """Exactly n bytes (fewer only at the end of the input)."""
    parts, got = [], 0
    while got < n:
        part = stream.read(n - got)
        if not part:
            break
        parts.append(part)
        got += len(part)
    return b''.join(parts)


def main():
    rclpy.init()
    node = rclpy.create_node('fuzzer')
    pubs = [node.create_publisher(kind, name, qos.EVENTS if name.endswith('events')
                                  else qos.ROBOT) for name, kind in topics()]
    heard, applied = [0] * N, []
    if ROLE == 'robots':     # look like robots to the world: read its sensing
        node.create_subscription(Float64MultiArray, '/swarm/commands',
                                 lambda m: applied.append(list(m.data)), qos.STATE)
        for i in range(N):
            node.create_subscription(Float64MultiArray, f'/robot_{i}/rab', lambda m: None,
                                     qos.ROBOT, raw=True)
            node.create_subscription(Imu, f'/robot_{i}/imu', lambda m: None, qos.ROBOT,
                                     raw=True)
    else:                    # hear what the robots answer
        for i in range(N):
            node.create_subscription(Twist, f'/robot_{i}/cmd_vel',
                                     lambda m, i=i: heard.__setitem__(i, heard[i] + 1),
                                     qos.ROBOT, raw=True)
    # Ready once every topic has its reader: a frame sent before would be lost unheard.
    end = time.monotonic() + MATCH_TIMEOUT
    while time.monotonic() < end and not all(p.get_subscription_count() for p in pubs):
        rclpy.spin_once(node, timeout_sec=0.05)
    unmatched = [name for (name, _), p in zip(topics(), pubs, strict=True)
                 if not p.get_subscription_count()]
    print(f'unmatched: {unmatched[:5]}' if unmatched else 'ready', flush=True)
    stream = sys.stdin.buffer.raw   # unbuffered: select() then sees every byte not yet read
    while True:
        rclpy.spin_once(node, timeout_sec=0.0)
        if not select.select([stream], [], [], 0.01)[0]:
            continue
        head = _read(stream, 6)
        if len(head) < 6:
            break
        index, length = struct.unpack('<HI', head)
        data = _read(stream, length)
        if index == 65535 and data == b'commands':
            print(json.dumps(applied), flush=True)
            applied.clear()
        elif index == 65535:
            print(json.dumps(heard), flush=True)
        else:
            try:
                pubs[index].publish(data)
            except RuntimeError:   # RCLError: what rmw refuses to send (not valid CDR)
                pass


if __name__ == '__main__':
    main()
