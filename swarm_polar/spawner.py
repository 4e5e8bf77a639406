# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Start a ROS 2 swarm: N robot nodes over P processes, optionally the world (and metrics node).

    scripts/spawn_swarm.py --params-file config/aggregation.yaml --with-world --robots 10

Every process reads one generated params file holding the fully merged parameters (defaults <
--params-file < run options < --set), so all nodes agree. The spawner hosts a small monitor
node that prints progress from /clock and swarm/events, stops every process it started when the
run ends or on Ctrl-C, and exits non-zero when a node crashed or the run did not finish.
"""

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

from swarm_polar.core.errors import SwarmPolarError
from swarm_polar.core.params import RobotParams, WorldParams
from swarm_polar.run_options import add_run_options, params_from_args, positive_int

STOP_GRACE = 3.0      # seconds between SIGINT, SIGTERM and SIGKILL when stopping children


# Localhost discovery, configured by the spawner's own Fast DDS profile. With
# ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps adds a shared-memory transport and a UDP
# transport announcing to the first few local participant ports to whatever a profile says, and
# both come with Fast DDS's default socket buffers. So when the range is LOCALHOST and the user
# chose no transports of their own, the spawner's children (and its monitor) get the range
# SYSTEM_DEFAULT (rmw leaves the transports alone) and localhost_profile(), which does what
# LOCALHOST does on 127.0.0.1, announcing to 120 participant ports, plus:
# - 4 MB socket buffers (Linux caps them at net.core.rmem_max / wmem_max): with the default
#   sizes a burst of datagrams overflowed a receiving socket (RcvbufErrors in /proc/net/snmp)
#   and every lost sample waited for a reliable repair: discovery of 100 robots in one process
#   took 3-4 s instead of < 1 s, and 100 robots in one process over UDP alone ran at 2-4 steps/s
#   instead of ~75;
# - shared memory only up to MANY_PROCESSES processes (its port locks fail at 100 processes
#   here, and participants beyond the first few never met the world over rmw's UDP), never for
#   the monitor (it leaves no shared-memory files behind when the spawner exits without a DDS
#   teardown, see leave());
# - with shared memory (and for the monitor) 20 initial announcements 0.25 s apart instead of 5
#   0.1 s apart: a participant that starts a second or two after another (the world after the
#   monitor) otherwise met it only at its next periodic announcement, ~3 s later;
# - a 50 ms heartbeat for the writers of the swarm topics: their readers acknowledge a sample
#   only when asked, and the world, which leaves once its observers acknowledged every step,
#   otherwise waited for the default 3 s heartbeat after each run.
MANY_PROCESSES = 16
SOCKET_BUFFER = 4 * 2 ** 20   # bytes
ANNOUNCEMENTS = (20, 250_000_000)   # initial announcements: count, period [ns]
HEARTBEAT = 50_000_000        # ns, writers of SWARM_WRITERS
SWARM_WRITERS = ('/clock', '/swarm/poses', '/swarm/commands', '/swarm/events')
PROFILES_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'   # Fast DDS 2.x (Jazzy)
TRANSPORT_SETTINGS = {PROFILES_ENV, 'FASTDDS_DEFAULT_PROFILES_FILE', 'FASTDDS_BUILTIN_TRANSPORTS'}
RANGE_ENV = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>{shm_descriptor}
      <transport_descriptor>
        <transport_id>swarm_polar_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>120</maxInitialPeersRange>
        <sendBufferSize>{buffer}</sendBufferSize>
        <receiveBufferSize>{buffer}</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="swarm_polar_localhost" is_default_profile="true">
      <rtps>
        <builtin>{discovery}
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <userTransports>{shm_transport}
          <transport_id>swarm_polar_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>{writers}
  </profiles>
</dds>
"""
_SHM_DESCRIPTOR = """
      <transport_descriptor>
        <transport_id>swarm_polar_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>"""
_DISCOVERY = """
          <discovery_config>
            <initialAnnouncements>
              <count>{count}</count>
              <period><sec>0</sec><nanosec>{period}</nanosec></period>
            </initialAnnouncements>
          </discovery_config>"""
_WRITER = """
    <data_writer profile_name="{topic}">
      <times><heartbeatPeriod><sec>0</sec><nanosec>{period}</nanosec></heartbeatPeriod></times>
    </data_writer>"""


def localhost_profile(shared_memory, announce):
    """
    The spawner's Fast DDS profile (see above): UDP on 127.0.0.1 with big buffers, shared
    memory if asked, the longer initial announcements if asked, the swarm writers' heartbeat.
    """
    count, period = ANNOUNCEMENTS
    return _PROFILE.format(
        buffer=SOCKET_BUFFER,
        shm_descriptor=_SHM_DESCRIPTOR if shared_memory else '',
        shm_transport='\n          <transport_id>swarm_polar_shm</transport_id>'
        if shared_memory else '',
        discovery=_DISCOVERY.format(count=count, period=period) if announce else '',
        writers=''.join(_WRITER.format(topic=t, period=HEARTBEAT) for t in SWARM_WRITERS))


def use_localhost_profile(env, path, shared_memory, announce):
    """
    Give env's participants localhost_profile() (written to path), if its discovery range is
    LOCALHOST and the user chose no transports of their own; otherwise leave env alone.
    Returns whether it did.
    """
    if env.get(RANGE_ENV) != 'LOCALHOST' or TRANSPORT_SETTINGS & set(env):
        return False
    with open(path, 'w') as stream:
        stream.write(localhost_profile(shared_memory, announce))
    env[PROFILES_ENV] = path
    env[RANGE_ENV] = 'SYSTEM_DEFAULT'
    return True


def default_processes(robots):
    """A few processes: one per core, and no more than the robots."""
    return max(1, min(robots, os.cpu_count() or 1))


def split(robots, processes):
    """Robot indices of each process, as contiguous blocks of near-equal size."""
    base, extra = divmod(robots, processes)
    out, start = [], 0
    for k in range(processes):
        size = base + (1 if k < extra else 0)
        out.append(list(range(start, start + size)))
        start += size
    return [b for b in out if b]


def build_parser():
    """Command-line options of the spawner."""
    parser = argparse.ArgumentParser(
        prog='spawn_swarm', description='Start N robot nodes (and optionally the world).')
    add_run_options(parser, config_flags=('--params-file', '--config'))
    parser.add_argument('--processes', type=positive_int, metavar='P',
                        help='robot processes (default: one per core; P = N: one per robot)')
    parser.add_argument('--with-world', action='store_true',
                        help='also start the world node (the one-command run)')
    parser.add_argument('--record', metavar='RUN.mcap',
                        help='record the run to MCAP with the metrics node (needs --with-world)')
    parser.add_argument('--force', action='store_true', help='overwrite an existing --record file')
    parser.add_argument('--topics', nargs='+', default=[], metavar='TOPIC',
                        help='with --record: also record these topics (globs, e.g. '
                             "'/robot_*/cmd_vel'); every robot's topics cost N messages a step")
    parser.add_argument('--json', metavar='OUT.json',
                        help='write the run summary (same layout as swarm-polar sim --json)')
    parser.add_argument('--domain-id', type=int, metavar='ID',
                        help='ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID, or a run-specific one '
                             'with --with-world)')
    parser.add_argument('--timeout', type=float, default=0.0, metavar='S',
                        help='give up after S seconds of wall time (0: never)')
    parser.add_argument('--full-nodes', action='store_true',
                        help='robots with parameter services and rosout (more memory)')
    parser.add_argument('--quiet', action='store_true',
                        help='no progress lines (failures are still reported)')
    return parser


class Swarm:
    """The child processes of one run."""

    def __init__(self, env, params_path, groups, with_world, lean, record=None):
        self.env = env
        self.children = []   # (label, Popen)
        ros = ['--ros-args', '--params-file', params_path]
        if record is not None:
            self.start('metrics', ['-m', 'swarm_polar.nodes.metrics', *record, *ros])
        if with_world:
            self.start('world', ['-m', 'swarm_polar.nodes.world', *ros])
        for group in groups:
            cmd = ['-m', 'swarm_polar.nodes.robot_group',
                   '--indices', f'{group[0]}-{group[-1]}', *(['--lean'] if lean else []), *ros]
            self.start(f'robots {group[0]}-{group[-1]}', cmd)

    def start(self, label, args):
        """Start one child in its own session (Ctrl-C reaches only the spawner)."""
        proc = subprocess.Popen([sys.executable, *args], env=self.env, start_new_session=True)
        self.children.append((label, proc))

    def child(self, label):
        """The child process with this label, or None."""
        return next((p for name, p in self.children if name == label), None)

    def world(self):
        """The world process, if started here."""
        return self.child('world')

    def crashed(self):
        """Labels and exit codes of children that exited with an error."""
        return [(label, p.returncode) for label, p in self.children
                if p.poll() is not None and p.returncode not in (0, 130, -2, -15)]

    def stop(self):
        """SIGINT every child, then SIGTERM, then SIGKILL; wait for all of them."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            alive = [p for _, p in self.children if p.poll() is None]
            if not alive:
                return
            for p in alive:
                try:
                    p.send_signal(sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + STOP_GRACE
            while time.monotonic() < deadline and any(p.poll() is None for p in alive):
                time.sleep(0.05)


def run(args):
    """Run the swarm; returns the exit status."""
    # Ctrl-C / SIGINT always stops the swarm, even when the spawner was started from a
    # non-interactive shell in the background (which starts it with SIGINT ignored).
    # The status says so even if the KeyboardInterrupt is swallowed on its way (inside an
    # rclpy callback of the monitor, say).
    interrupted = []

    def on_sigint(signum, frame):
        interrupted.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, on_sigint)
    params, world_params, robot_params = params_from_args(args, extra=(WorldParams,
                                                                       RobotParams))
    record = None
    if args.record:
        if not args.with_world:
            raise SwarmPolarError('--record needs --with-world (the spawner starts the '
                                  'metrics node next to the world it starts)')
        from swarm_polar.recording.mcap_io import check_output
        record = ['--output', check_output(args.record, args.force)]
        record += ['--force'] if args.force else []
        record += ['--topics', *args.topics] if args.topics else []
    if args.with_world:   # the world waits for the monitor (and recorder) before step 0
        world_params = world_params.replace(
            observers=world_params.observers + 1 + (record is not None))
    processes = args.processes or default_processes(params.robots)
    if processes > params.robots:
        msg = f'--processes {processes} is more than --robots {params.robots}'
        raise SwarmPolarError(msg)
    env = dict(os.environ)
    if args.domain_id is not None:
        if not 0 <= args.domain_id <= 101:
            raise SwarmPolarError(f'--domain-id {args.domain_id}: allowed 0..101')
        env['ROS_DOMAIN_ID'] = str(args.domain_id)
    elif 'ROS_DOMAIN_ID' not in env and args.with_world:
        env['ROS_DOMAIN_ID'] = str(random.Random(os.getpid() ^ time.time_ns()).randint(1, 101))
    env.setdefault(RANGE_ENV, 'LOCALHOST')
    tmp = tempfile.TemporaryDirectory(prefix='swarm_polar_')
    own = {k: env[k] for k in ('ROS_DOMAIN_ID', RANGE_ENV, *TRANSPORT_SETTINGS) if k in env}
    few = processes <= MANY_PROCESSES
    use_localhost_profile(env, os.path.join(tmp.name, 'fastdds_children.xml'),
                          shared_memory=few, announce=few)
    from swarm_polar.nodes.params import overrides_yaml

    params_path = os.path.join(tmp.name, 'params.yaml')
    with open(params_path, 'w') as stream:
        stream.write(overrides_yaml(params, world_params, robot_params))
    groups = split(params.robots, processes)

    def say(text):
        print(text, file=sys.stderr, flush=True)

    if not args.quiet:
        say(f'spawn_swarm: {params.behaviour}, {params.robots} robots in {len(groups)} '
            f'process(es), ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0")}'
            f'{", with world" if args.with_world else ""}')
    # The monitor's own participant: UDP only, so that it leaves no shared-memory files
    # behind when the spawner exits without a DDS teardown (see leave()).
    if not use_localhost_profile(own, os.path.join(tmp.name, 'fastdds_monitor.xml'),
                                 shared_memory=False, announce=True) \
            and not TRANSPORT_SETTINGS & set(own):
        own['FASTDDS_BUILTIN_TRANSPORTS'] = 'UDPv4'   # SUBNET etc.: rmw keeps the builtins
    os.environ.update(own)
    from swarm_polar.nodes.monitor import Monitor

    swarm = Swarm(env, params_path, groups, args.with_world, lean=not args.full_nodes,
                  record=record)
    monitor = Monitor(params, say, progress=not args.quiet)
    status = 1
    try:
        status = monitor.watch(swarm, timeout=args.timeout)
        recorder = swarm.child('metrics')
        if recorder is not None:      # let the metrics node finish the file by itself
            try:
                recorder.wait(timeout=30)
            except subprocess.TimeoutExpired:
                say('spawn_swarm: the metrics node did not finish within 30 s: the recording '
                    'is incomplete')
                status = status or 1
    except KeyboardInterrupt:
        say('spawn_swarm: interrupted, stopping every process')
        status = 130
    finally:
        swarm.stop()
        tmp.cleanup()
    if interrupted:
        status = 130
    crashed = swarm.crashed()
    for label, code in crashed:
        say(f'spawn_swarm: process "{label}" exited with status {code}')
    if status == 0 and crashed:
        status = 1
    if args.json and monitor.finished is not None:
        write_summary(args.json, params, monitor, crashed)
        if not args.quiet:
            say(f'spawn_swarm: wrote {args.json}')
    if record is not None and not args.quiet:
        say(f'spawn_swarm: recorded {args.record} (replay: swarm-polar replay {args.record})')
    leave(status)


def leave(status):
    """
    Exit with `status` now, without destroying the monitor's node.

    By then every child is stopped and every file written. Destroying the node could block
    forever inside Fast DDS (seen after the world gave up on 100 robot processes: a thread
    waiting for a writer's mutex while holding the GIL, so no Python timeout could end it),
    and the monitor's participant (UDP only, see run()) leaves nothing behind to clean.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def write_summary(path, params, monitor, crashed):
    """The --json summary, same layout as swarm-polar sim --json (engine 'ros')."""
    from swarm_polar.sim import results, scenarios

    event = monitor.finished
    initial = scenarios.initial_postures(params, params.seed)
    record = results.run_record(params, params.seed, initial, event['final_postures'],
                                monitor.landmarks, timing=monitor.timing(),
                                failed=event['failed'], steps=event['step'])
    record['crashed_processes'] = [label for label, _ in crashed]
    record['rejected_messages'] = event.get('rejected', 0)
    doc = results.summarise('ros', params, [record], wall_seconds=event['wall_seconds'])
    results.write_json(path, doc)


def main(argv=None):
    """Entry point of spawn_swarm."""
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except SwarmPolarError as err:
        print(f'spawn_swarm: error: {err}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
