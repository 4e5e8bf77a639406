# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The world's watch for publishers that are not the swarm's on the robots' topics.

The guard (swarm_polar/guard.py) keeps their messages out at the DDS level. This names them:
each robot topic should have exactly one publisher, the robot's node (`/robot_<i>/robot`, for
cmd_vel and broadcast) or the world (`/world`, for rab and imu). The graph API lists every
publisher of a topic with its node and GID, compatible or not. The world looks at a topic
- when its reader of the topic reports an incompatible publisher (the guard's SHARED intruder)
  or more than one matched publisher (an EXCLUSIVE one);
- every second, for the robot topics that the nodes outside the swarm publish: one graph query
  lists the nodes, and one more per foreign node lists its publishers. (Looking at every robot
  topic in turn cost ~10 ms a topic at N = 1000, where the graph holds ~12,000 endpoints: 64
  topics a second took 2/3 of the world's time and stalled the run.);
- once more in the same way when the run finishes, so that the summary names every intruder
  the graph holds by then.
Each intruder is reported once: a warning, an 'intruder' event on swarm/events and a line in
the run's summary.
"""

import re

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import NodeNameNonExistentError

from swarm_polar import graph

UNKNOWN = '_NODE_NAME_UNKNOWN_'   # what the graph says until a participant's node info came
NAME_TRIES = 3           # looks at an unnamed publisher before it is reported as it is
ROBOT_TOPIC = re.compile(r'^/robot_(\d+)/([a-z_]+)$')


class Intruders:
    """Finds and reports foreign publishers on the robot topics of one world node."""

    def __init__(self, node, robots: int, with_payload: bool):
        self.node = node
        self.robots = robots
        self.names = (graph.RAB, graph.IMU, graph.CMD_VEL) + ((graph.BROADCAST,)
                                                              if with_payload else ())
        self.seen, self.tries = set(), {}
        self.found = []      # [{robot, topic, node, gid}], in the order they were found
        # (name, namespace) of the world and of every robot node: the graph's ~1000 nodes at
        # N = 1000 are looked up in a set (two rclpy calls and a regex each took 16 ms a scan)
        self.swarm = {(node.get_name(), node.get_namespace())} | {
            ('robot', '/' + graph.robot_name(i)) for i in range(robots)}

    def callbacks(self, i: int, topic: str) -> SubscriptionEventCallbacks:
        """Event callbacks of a world reader: an incompatible publisher, or a second matched
        one, is looked up now."""
        def on_matched(info):
            if info.current_count > 1:
                self.check(i, topic)
        return SubscriptionEventCallbacks(incompatible_qos=lambda event: self.check(i, topic),
                                          matched=on_matched)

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

    def robot_topic(self, topic: str) -> tuple[int, str] | None:
        """(i, 'cmd_vel') for one of the run's robot topics, else None."""
        match = ROBOT_TOPIC.match(topic)
        if match is None or match.group(2) not in self.names:
            return None
        i = int(match.group(1))
        return (i, match.group(2)) if i < self.robots else None

    def swarm_node(self, name: str, namespace: str) -> bool:
        """Whether a node is the world itself or one of the run's robots."""
        return (name, namespace) in self.swarm

    def scan(self) -> None:
        """Look at the robot topics that nodes outside the swarm publish (a timer calls this
        every second, and the world once more when the run finishes)."""
        node = self.node
        for name, namespace in node.get_node_names_and_namespaces():
            if self.swarm_node(name, namespace):
                continue
            try:
                topics = node.get_publisher_names_and_types_by_node(name, namespace)
            except NodeNameNonExistentError:   # it left between the two queries
                continue
            for topic, _ in topics:
                hit = self.robot_topic(topic)
                if hit is not None:
                    self.check(*hit)
