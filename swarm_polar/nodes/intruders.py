# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The world's watch for publishers that are not the swarm's on the robots' topics.

The guard (swarm_polar/guard.py) keeps their messages out at the DDS level. This names them:
each robot topic should have exactly one publisher, the robot's node (`/robot_<i>/robot`, for
cmd_vel and broadcast) or the world (`/world`, for rab and imu). The graph API lists every
publisher of a topic with its node and GID, compatible or not; the world looks at a topic when
its reader reports an incompatible publisher (the guard's SHARED intruder) and goes through all
robot topics, a slice a second, for the rest. Each intruder is reported once: a warning, an
'intruder' event on swarm/events and a line in the run's summary.
"""

from rclpy.event_handler import SubscriptionEventCallbacks

from swarm_polar import graph

SCAN_PER_SECOND = 64     # robot topics looked at a second
UNKNOWN = '_NODE_NAME_UNKNOWN_'   # what the graph says until a participant's node info came
NAME_TRIES = 3           # looks at an unnamed publisher before it is reported as it is


class Intruders:
    """Finds and reports foreign publishers on the robot topics of one world node."""

    def __init__(self, node, robots: int, with_payload: bool):
        self.node = node
        names = (graph.RAB, graph.IMU, graph.CMD_VEL) + ((graph.BROADCAST,) if with_payload
                                                          else ())
        self.topics = [(i, t) for i in range(robots) for t in names]
        self.next = 0
        self.seen, self.tries = set(), {}
        self.found = []      # [{robot, topic, node, gid}], in the order they were found

    def callbacks(self, i: int, topic: str) -> SubscriptionEventCallbacks:
        """Event callbacks of a world reader: an incompatible publisher is looked up now."""
        return SubscriptionEventCallbacks(incompatible_qos=lambda event: self.check(i, topic))

    def owner(self, i: int, topic: str) -> tuple[str, str]:
        """(node name, namespace) of the one publisher a robot topic should have."""
        if topic in (graph.RAB, graph.IMU):
            return self.node.get_name(), self.node.get_namespace()
        return 'robot', '/' + graph.robot_name(i)

    def check(self, i: int, topic: str) -> None:
        """Report every publisher of robot i's topic that is not its owner (once each)."""
        name = f'/{graph.robot_name(i)}/{topic}'
        owner = self.owner(i, topic)
        for info in self.node.get_publishers_info_by_topic(name):
            gid = bytes(info.endpoint_gid).hex()
            if (info.node_name, info.node_namespace) == owner or gid in self.seen:
                continue
            if info.node_name == UNKNOWN and self.tries.get(gid, 0) < NAME_TRIES:
                self.tries[gid] = self.tries.get(gid, 0) + 1   # its node's name comes later
                continue
            self.seen.add(gid)
            who = f'{info.node_namespace.rstrip("/")}/{info.node_name}'
            self.found.append({'robot': graph.robot_name(i), 'topic': name, 'node': who,
                               'gid': gid})
            self.node.get_logger().warning(f'intruder on {name}: node {who} (gid {gid}); '
                                           'its messages are not taken')
            self.node.event('intruder', robot=graph.robot_name(i), topic=name, node=who,
                            gid=gid)

    def scan(self) -> None:
        """Look at the next SCAN_PER_SECOND robot topics (a timer calls this every second)."""
        for _ in range(min(SCAN_PER_SECOND, len(self.topics))):
            i, topic = self.topics[self.next]
            self.next = (self.next + 1) % len(self.topics)
            self.check(i, topic)
