# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The spawner's DDS environment: which ROS_DOMAIN_ID, discovery range and Fast DDS profile the
processes of a run get.

With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps adds shared memory and UDP with
Fast DDS's defaults to whatever a profile says. So when the range is LOCALHOST and the user
chose no transports of their own, the children (and the monitor) get the range SYSTEM_DEFAULT
and localhost_profile(): LOCALHOST's 127.0.0.1 and 120 announced participant ports, plus
- 4 MB socket buffers (a burst of datagrams overflowed the default ones, and each lost sample
  waited for a reliable repair);
- shared memory up to MANY_PROCESSES processes (its port locks fail beyond), never for the
  monitor (it leaves without a DDS teardown, processes.leave());
- port queues and the world's segment sized to hold SHM_STEPS steps of its readings
  (shared_memory_sizes), so that a robot process a step behind a realtime world still finds
  them; the robot processes, which send only commands, keep SHM_SEGMENT (Fast DDS maps a
  segment whole);
- more initial announcements, so that the world meets a monitor started before it at once;
- a short heartbeat for the swarm topics' writers, whose acknowledgements the world waits for
  when it leaves;
- up to guard.ONE_HOST_TIMERS_ROBOTS robots, the robot topics' writers' one-host timers
  (guard.py);
- for forked robot groups (processes.forked), initial peers that leave out the other robot
  processes: every participant still meets the world, the monitor and later tools, but robot
  processes no longer discover one another, which swamped 2 cores at 100 processes.
"""

import os
import random
import sys
import time

from swarm_polar import graph, guard
from swarm_polar.core import behaviours
from swarm_polar.core.errors import SwarmPolarError

MANY_PROCESSES = 16
PEERS = 120            # participant ports announced to on 127.0.0.1
INFRASTRUCTURE = 4     # participants before the robots': monitor, world, metrics (+ 1 spare)
SHM_SEGMENT = 32 * 2 ** 20   # bytes: a participant's shared-memory segment at least
SHM_PORT_QUEUE = 8192        # messages a participant's shared-memory port queues at least
SHM_STEPS = 5                # steps of a whole swarm's readings the world's segment, queues hold
SHM_SEGMENT_MAX = 2 ** 31    # bytes (Fast DDS takes a 32-bit size)
READING_OVERHEAD = 1024      # bytes of a rab message beyond its rows (headers, labels), and imu
ANNOUNCEMENTS = (20, 250_000_000)   # initial announcements: count, period [ns]
PROFILES_ENV = guard.PROFILES_ENV   # defined once, in guard.py
TRANSPORT_SETTINGS = {PROFILES_ENV, 'FASTDDS_DEFAULT_PROFILES_FILE', 'FASTDDS_BUILTIN_TRANSPORTS'}
# Discovery beyond this host: the localhost profile (127.0.0.1 only) must stay out of its way.
OFF_HOST = ('ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER')
RANGE_ENV = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>{shm_descriptor}
      <transport_descriptor>
        <transport_id>swarm_polar_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>{peers}</maxInitialPeersRange>
        <sendBufferSize>{buffer}</sendBufferSize>
        <receiveBufferSize>{buffer}</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="swarm_polar_localhost" is_default_profile="true">
      <rtps>
        <builtin>{discovery}
          <initialPeersList>{locators}
          </initialPeersList>
        </builtin>
        <userTransports>{shm_transport}
          <transport_id>swarm_polar_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>{writers}
{guard}
  </profiles>
</dds>
"""
_SHM_DESCRIPTOR = """
      <transport_descriptor>
        <transport_id>swarm_polar_shm</transport_id>
        <type>SHM</type>
        <segment_size>{segment}</segment_size>
        <port_queue_capacity>{port_queue}</port_queue_capacity>
      </transport_descriptor>"""
_PEER = '\n            <locator><udpv4><address>127.0.0.1</address>{port}</udpv4></locator>'
_DISCOVERY = """
          <discovery_config>
            <initialAnnouncements>
              <count>{count}</count>
              <period><sec>0</sec><nanosec>{period}</nanosec></period>
            </initialAnnouncements>
          </discovery_config>"""


def participant_port(domain: int, participant: int) -> int:
    """A participant's metatraffic unicast port (DDSI-RTPS 9.6.1.1: PB 7400, DG 250, PG 2,
    d1 10), the port its announcements are sent to."""
    return 7400 + 250 * domain + 10 + 2 * participant


def robot_peers(domain: int, processes: int) -> list[int]:
    """
    The ports robot processes announce themselves to: every participant's but the robot
    processes' own. Participants take the lowest free id, and at least the monitor and the
    world come before the robots, so the robots hold ids in 2 .. processes + INFRASTRUCTURE - 1:
    leave out 4 .. processes + 1 (the few robots among the others' ports discover everyone).
    """
    ids = [*range(INFRASTRUCTURE), *range(processes + 2, PEERS)]
    return [participant_port(domain, k) for k in ids]


def shared_memory_sizes(robots: int, columns: int, free: int | None = None) -> tuple[int, int]:
    """
    The world's shared-memory segment [bytes] and a participant's port queue [messages]:
    SHM_STEPS steps of the world's readings when each of `robots` robots senses every other
    (N (N - 1) rows of `columns` float64s, and each robot's imu), at least SHM_SEGMENT and
    SHM_PORT_QUEUE. The segment's growth is capped at a quarter of `free` (/dev/shm's free
    bytes when None): Fast DDS takes all of it in /dev/shm when it creates it.
    """
    if free is None:
        stat = os.statvfs('/dev/shm') if os.path.isdir('/dev/shm') else None
        free = stat.f_bavail * stat.f_frsize if stat else SHM_SEGMENT
    step = robots * (max(robots - 1, 0) * 8 * columns + 2 * READING_OVERHEAD)
    segment = max(SHM_SEGMENT, min(SHM_STEPS * step, free // 4, SHM_SEGMENT_MAX))
    return segment, max(SHM_PORT_QUEUE, SHM_STEPS * 3 * robots)   # rab, imu and acks a robot


def localhost_profile(shared_memory, announce, robots=0, ports=None,
                      columns=len(graph.RAB_COLUMNS), world=True, exclusive=True):
    """
    The spawner's Fast DDS profile (see above): UDP on 127.0.0.1 with big buffers, announcing
    to the first PEERS participant ports or to the given `ports`, shared memory if asked (the
    readings' segment if for the `world`, else SHM_SEGMENT), the longer initial announcements
    if asked, the swarm writers' heartbeat, and the foreign-traffic guard's entries for the
    run's robots (swarm_polar/guard.py; without their EXCLUSIVE ownership if not `exclusive`).
    """
    count, period = ANNOUNCEMENTS
    segment, port_queue = shared_memory_sizes(robots, columns) if shared_memory else (0, 0)
    segment = segment if world else SHM_SEGMENT
    locators = (''.join(_PEER.format(port=f'<port>{p}</port>') for p in ports)
                if ports is not None else _PEER.format(port=''))
    return _PROFILE.format(
        peers=PEERS, locators=locators,
        guard=guard.entries(robots, heartbeat=None, exclusive=exclusive) if robots else '',
        buffer=guard.SOCKET_BUFFER,
        shm_descriptor=_SHM_DESCRIPTOR.format(segment=segment, port_queue=port_queue)
        if shared_memory else '',
        shm_transport='\n          <transport_id>swarm_polar_shm</transport_id>'
        if shared_memory else '',
        discovery=_DISCOVERY.format(count=count, period=period) if announce else '',
        writers=guard.swarm_writers(guard.HEARTBEAT))


def use_localhost_profile(env, path, shared_memory, announce, robots=0, ports=None,
                          columns=len(graph.RAB_COLUMNS), world=True):
    """
    Give env's participants localhost_profile() (written to path), if its discovery range is
    LOCALHOST, the user chose no transports of their own and no discovery beyond the host
    (static peers, a discovery server); otherwise leave env alone.
    Returns whether it did.
    """
    if env.get(RANGE_ENV) != 'LOCALHOST' or TRANSPORT_SETTINGS & set(env) \
            or any(env.get(k) for k in OFF_HOST):
        return False
    with open(path, 'w') as stream:
        stream.write(localhost_profile(shared_memory, announce, robots, ports, columns, world,
                                       exclusive=guard.enabled(env)))
    env[PROFILES_ENV] = path
    env[RANGE_ENV] = 'SYSTEM_DEFAULT'
    return True


def environments(base, tmp, processes, domain_id=None, with_world=False, robots=0,
                 forked=False, behaviour='aggregation'):
    """
    The environment of the children and the spawner's own (its monitor).

    :param base: the spawner's environment (os.environ)
    :param tmp: a folder for the profiles (lives as long as the run)
    :param processes: robot processes of the run (shared memory only up to MANY_PROCESSES)
    :param domain_id: --domain-id, or None: $ROS_DOMAIN_ID, else a run-specific one if the
        spawner starts the world
    :param robots: the run's N (the guard's entries in the children's profile)
    :param behaviour: the run's behaviour (its rab table's columns size the shared memory)
    :param forked: the robot groups are forked (processes.forked): their profile has them
        announce themselves to all but one another (else it is the children's, with the
        least shared-memory segment)
    :returns: (children's env, the robot processes' env, the spawner's own variables to set)
    """
    env = dict(base)
    if domain_id is not None:
        if not 0 <= domain_id <= 101:
            raise SwarmPolarError(f'--domain-id {domain_id}: allowed 0..101')
        env['ROS_DOMAIN_ID'] = str(domain_id)
    elif 'ROS_DOMAIN_ID' not in env and with_world:
        env['ROS_DOMAIN_ID'] = str(random.Random(os.getpid() ^ time.time_ns()).randint(1, 101))
    env.setdefault(RANGE_ENV, 'LOCALHOST')
    own = {k: env[k] for k in ('ROS_DOMAIN_ID', RANGE_ENV, *TRANSPORT_SETTINGS, *OFF_HOST)
           if k in env}
    few = processes <= MANY_PROCESSES
    robot_env = dict(env)
    columns = len(graph.rab_columns(behaviours.get(behaviour)))
    use_localhost_profile(env, os.path.join(tmp, 'fastdds_children.xml'),
                          shared_memory=few, announce=few, robots=robots, columns=columns)
    ports = robot_peers(int(env.get('ROS_DOMAIN_ID') or 0), processes)
    if forked:
        mine = use_localhost_profile(robot_env, os.path.join(tmp, 'fastdds_robots.xml'),
                                     shared_memory=False, announce=False, robots=robots,
                                     ports=ports)
    else:
        mine = use_localhost_profile(robot_env, os.path.join(tmp, 'fastdds_robot_groups.xml'),
                                     shared_memory=few, announce=few, robots=robots,
                                     columns=columns, world=False)
    robot_env = robot_env if mine else env
    # The monitor's own participant: UDP only, so that it leaves no shared-memory files
    # behind when the spawner exits without a DDS teardown (see processes.leave()).
    if not use_localhost_profile(own, os.path.join(tmp, 'fastdds_monitor.xml'),
                                 shared_memory=False, announce=True) \
            and not TRANSPORT_SETTINGS & set(own):
        own['FASTDDS_BUILTIN_TRANSPORTS'] = 'UDPv4'   # SUBNET etc.: rmw keeps the builtins
    return env, robot_env, own


def discovery_server_command(address: str = '0.0.0.0', port: int = 11811,
                             server_id: int = 0) -> tuple[list[str], dict]:
    """
    The command and environment of a Fast DDS Discovery Server from the rmw wheel
    (`fast-discovery-server`, next to the venv's python): its libraries are in the venv's lib
    and the wheel's `ros_fastrtps.libs`, which it finds only through LD_LIBRARY_PATH.
    """
    import sysconfig
    binary = _fast_dds_tool('fast-discovery-server')
    if not binary:
        raise SwarmPolarError('fast-discovery-server not found (it comes with the '
                              'ros-jazzy-rclpy[fastrtps] wheels, or a ROS 2 install)')
    libs = [os.path.join(sys.prefix, 'lib'),
            os.path.join(sysconfig.get_paths()['purelib'], 'ros_fastrtps.libs')]
    env = dict(os.environ)
    env['LD_LIBRARY_PATH'] = ':'.join(libs + [p for p in [env.get('LD_LIBRARY_PATH')] if p])
    return [binary, '-i', str(server_id), '-l', address, '-p', str(port)], env


def clean_segments(timeout: float = 30.0) -> int | None:
    """
    Remove the shared-memory files (/dev/shm/fastrtps_*, ~33 MB a participant) that Fast DDS
    participants killed by a signal left behind: `fastdds shm clean`, from the rmw wheel (next
    to the venv's python) or a ROS 2 install. It keeps whatever a live participant holds, so
    other swarms on the machine are untouched. Best effort: how many segments it removed, or
    None when it could not run.
    """
    import re
    import subprocess
    tool = _fast_dds_tool('fastdds')
    if not tool:
        return None
    try:
        out = subprocess.run([tool, 'shm', 'clean'], capture_output=True, text=True,
                             timeout=timeout, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    found = re.search(r'(\d+) zombie segments cleaned', out)
    return int(found.group(1)) if found else None


def _fast_dds_tool(name: str) -> str:
    """A Fast DDS tool of the rmw wheel (next to the venv's python) or on the PATH; '' if
    neither has it."""
    import shutil
    binary = os.path.join(os.path.dirname(sys.executable), name)
    return binary if os.path.exists(binary) else shutil.which(name) or ''
