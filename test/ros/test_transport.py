# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The spawner's localhost-over-UDP setting: no shared memory, still meets LOCALHOST nodes."""

import subprocess
import sys

from ros_helpers import ROOT, spawn
from swarm_polar.spawner import LOCALHOST_UDP_PROFILE, localhost_over_udp, PROFILES_ENV

# Publishes a few messages once matched, reports whether it maps a Fast DDS shared-memory segment.
TALKER = r'''
import time, rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node('talker')
pub = node.create_publisher(String, 'chatter', 10)
end = time.monotonic() + 30
while pub.get_subscription_count() == 0 and time.monotonic() < end:
    time.sleep(0.05)
matched = pub.get_subscription_count() > 0
for _ in range(20):
    pub.publish(String(data='hello'))
    time.sleep(0.05)
shm = any('/dev/shm/fastrtps_' in line for line in open('/proc/self/maps'))
print('matched' if matched else 'unmatched', 'shm' if shm else 'no-shm')
'''

LISTENER = r'''
import time, rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node('listener')
got = []
node.create_subscription(String, 'chatter', got.append, 10)
end = time.monotonic() + 30
while not got and time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.1)
print('heard' if got else 'silence')
'''


def test_only_a_localhost_range_without_user_transports_is_changed(tmp_path):
    profile = str(tmp_path / 'p.xml')
    for env in ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'},
                {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', PROFILES_ENV: '/mine.xml'},
                {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                 'FASTDDS_BUILTIN_TRANSPORTS': 'SHM'}):
        before = dict(env)
        assert not localhost_over_udp(env, profile) and env == before
    env = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    assert localhost_over_udp(env, profile)
    assert env == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT', PROFILES_ENV: profile}
    assert open(profile).read() == LOCALHOST_UDP_PROFILE


def test_a_udp_only_participant_maps_no_shared_memory_and_meets_localhost(tmp_path, ros_env):
    # ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST alone makes rmw_fastrtps add shared memory; the
    # profile's participant must not use it (the spawner exits without a DDS teardown), and
    # must still meet a node with the default LOCALHOST setup (the world, the robots).
    udp = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    assert localhost_over_udp(udp, str(tmp_path / 'p.xml'))
    plain = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    for talker_env, listener_env, shm in ((udp, plain, 'no-shm'), (plain, udp, 'shm')):
        listener = subprocess.Popen([sys.executable, '-c', LISTENER], env=listener_env,
                                    stdout=subprocess.PIPE, text=True)
        talker = subprocess.run([sys.executable, '-c', TALKER], env=talker_env,
                                capture_output=True, text=True, timeout=60)
        heard = listener.communicate(timeout=60)[0].split()
        assert talker.stdout.split() == ['matched', shm], talker.stderr[-2000:]
        assert heard == ['heard']


def _ros_stamp(line):
    """The time stamp of an rclpy log line ('[INFO] [1797182851.12] [node]: ...'), or None."""
    parts = line.split('] [')
    try:
        return float(parts[1])
    except (IndexError, ValueError):
        return None


def test_a_hundred_robots_in_one_process_over_the_profile_never_stall(tmp_path, ros_env):
    # A step sends one process 200 datagrams and the world 100; with the sockets' default
    # buffers some were dropped (RcvbufErrors) and every lost sample waited for a reliable
    # repair: the run crawled at 2-4 steps/s and the robots' sensing went stale (> 1 s
    # without a reading) again and again. With the profile's buffers it never does.
    env = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    assert localhost_over_udp(env, str(tmp_path / 'p.xml'))
    r, doc = spawn(env, '--params-file', str(ROOT / 'config' / 'aggregation.yaml'),
                   '--with-world', '--robots', '100', '--processes', '1',
                   '--iterations', '200', json_path=tmp_path / 'run.json', timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert doc['runs'][0]['failed'] == []
    [finished] = [_ros_stamp(line) for line in r.stderr.splitlines()
                  if '[world]: finished' in line]
    stale = [line for line in r.stderr.splitlines()
             if 'sensing stale' in line and _ros_stamp(line) < finished]
    assert stale == [], stale[:3]
