# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Helpers shared by the tests: private ROS domains, running the spawner and the batch CLI."""

import itertools
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from conftest import ROOT

SPAWN = [sys.executable, str(ROOT / 'scripts' / 'spawn_swarm.py')]   # the spawner's command

_DOMAINS = itertools.count()


def new_domain():
    # A domain per test, spread by pid so parallel pytest runs rarely collide (1..100).
    return 1 + (os.getpid() * 7 + next(_DOMAINS)) % 100


def reap(proc):
    """Kill a process and its descendants if still running (what a failed test leaves)."""
    import psutil
    try:
        family = psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return
    for p in [psutil.Process(proc.pid), *family]:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass
    proc.wait(timeout=10)


def kill_robots(spawner, indices, start_timeout=30.0):
    """
    Once the spawner's run has started, SIGKILL its robot process for `indices` ('0-3');
    returns (the spawner's descendants as they were, its stderr once it ended).
    """
    import signal

    import psutil
    probe = ClockProbe()
    try:
        assert probe.wait_for(start_timeout), 'the run did not start'
        children = psutil.Process(spawner.pid).children(recursive=True)
        victim = [c for c in children if f'--indices {indices}' in ' '.join(c.cmdline())]
        victim = victim or _forked(children, indices)
        assert len(victim) == 1
        victim[0].send_signal(signal.SIGKILL)
        _, err = spawner.communicate(timeout=180)
    finally:
        probe.close()
    return children, err


def _forked(children, indices):
    """The process of robot group `indices` among a fork server's children (they share its
    command line; it forks them in the order of its --groups, so in increasing pids)."""
    for server in children:
        cmdline = server.cmdline()
        if 'swarm_polar.nodes.robot_forks' in cmdline:
            groups = cmdline[cmdline.index('--groups') + 1].split(';')
            forked = sorted(server.children(), key=lambda c: c.pid)
            return [c for g, c in zip(groups, forked, strict=True) if g == indices]
    return []


def spawn(env, *args, timeout=180, json_path=None):
    """Run scripts/spawn_swarm.py to completion; returns (CompletedProcess, summary or None)."""
    cmd = [*SPAWN, *args]
    if json_path is not None:
        cmd += ['--json', str(json_path)]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    doc = None
    if json_path is not None and pathlib.Path(json_path).exists():
        doc = json.loads(pathlib.Path(json_path).read_text())
    return r, doc


def run_pausing(env, args, match, after, pause, json_path, timeout=300):
    """
    Run scripts/spawn_swarm.py with `args` and --json json_path; `after` s after "all robots
    connected", stop the robot process whose command line holds `match` for `pause` s.
    Returns (the spawner's stderr lines, the summary's run); fails unless it exits 0.
    """
    import psutil
    cmd = [*SPAWN, *args, '--json', str(json_path)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    try:
        lines = []
        while not lines or 'spawn_swarm: all robots connected' not in lines[-1]:
            lines.append(proc.stderr.readline())
            assert lines[-1], 'the run did not start'
        [victim] = [c for c in psutil.Process(proc.pid).children(recursive=True)
                    if match in ' '.join(c.cmdline())]
        time.sleep(after)
        victim.suspend()
        time.sleep(pause)
        victim.resume()
        _, err = proc.communicate(timeout=timeout)
    finally:
        reap(proc)
    assert proc.returncode == 0, err[-2000:]
    return lines + err.splitlines(), json.loads(pathlib.Path(json_path).read_text())['runs'][0]


def assert_same_bits(got, want):
    """Assert two float arrays hold the same bits (NaN and -0.0 included); name where not."""
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    assert got.shape == want.shape, (got.shape, want.shape)
    differ = got.view(np.int64) != want.view(np.int64)
    if differ.any():
        first = tuple(int(k) for k in np.argwhere(differ)[0])
        raise AssertionError(f'{int(differ.sum())} values differ; the first at {first}: '
                             f'{got[first]!r} against {want[first]!r}')


def batch(config, *args, json_path):
    """Run swarm-polar sim with the same options; returns its summary."""
    cmd = [sys.executable, '-m', 'swarm_polar', 'sim', '--config', str(config), *args,
           '--json', str(json_path)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(pathlib.Path(json_path).read_text())


class ClockProbe:
    """Follow /clock of the current domain from the test process."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rosgraph_msgs.msg import Clock
        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = Node('clock_probe', context=self.ctx)
        self.t = 0.0
        self.node.create_subscription(Clock, '/clock', self.on_clock, 10)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)

    def on_clock(self, msg):
        self.t = msg.clock.sec + msg.clock.nanosec * 1e-9

    def wait_for(self, t, timeout=60.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end and self.t < t:
            self.executor.spin_once(timeout_sec=0.1)
        return self.t >= t

    def close(self):
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


def clock_reached(t, timeout=60.0):
    """Whether the current domain's /clock reaches t [s] within timeout (a probe node)."""
    probe = ClockProbe()
    try:
        return probe.wait_for(t, timeout=timeout)
    finally:
        probe.close()


class Hosts:
    """
    Network namespaces as hosts: host k is namespace `<prefix>h<k>` with the address
    10.213.<net>.<k + 1>/24 on a veth joined to one bridge (no address of its own, no other
    port), so traffic reaches only these namespaces. Faults are nftables rules inside a host.
    A `with` block (or close()) removes everything, also when the test fails.
    """

    _made = itertools.count()

    def __init__(self, count, tag=None):
        # Names of their own for every instance: a namespace's veths go away asynchronously.
        tag = (os.getpid() * 7 + next(Hosts._made)) % 9000 if tag is None else tag
        self.prefix, self.net = f'sp{tag}', tag % 250
        self.bridge = f'{self.prefix}br'
        self.names = [f'{self.prefix}h{k}' for k in range(count)]
        self.addresses = [f'10.213.{self.net}.{k + 1}' for k in range(count)]

    def __enter__(self):
        try:
            self._create()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()

    @staticmethod
    def _ip(*args, netns=None):
        cmd = ['ip', *(['netns', 'exec', netns, 'ip'] if netns else []), *args]
        subprocess.run(cmd, check=True, capture_output=True, text=True)

    def _create(self):
        self._ip('link', 'add', 'name', self.bridge, 'type', 'bridge')
        self._ip('link', 'set', self.bridge, 'up')
        for k, (name, address) in enumerate(zip(self.names, self.addresses, strict=True)):
            outer, inner = f'{self.prefix}v{k}', f'{self.prefix}p{k}'
            self._ip('netns', 'add', name)
            self._ip('link', 'add', outer, 'type', 'veth', 'peer', 'name', inner)
            self._ip('link', 'set', inner, 'netns', name)
            self._ip('link', 'set', outer, 'master', self.bridge)
            self._ip('link', 'set', outer, 'up')
            self._ip('link', 'set', 'lo', 'up', netns=name)
            self._ip('addr', 'add', f'{address}/24', 'dev', inner, netns=name)
            self._ip('link', 'set', inner, 'up', 'multicast', 'on', netns=name)
            self._ip('route', 'add', '224.0.0.0/4', 'dev', inner, netns=name)
        time.sleep(1.0)   # the new links and bridge ports come up (the first DDS announcements)

    def close(self):
        """Delete the veths (both ends at once), the namespaces and the bridge."""
        for k in range(len(self.names)):
            subprocess.run(['ip', 'link', 'del', f'{self.prefix}v{k}'], capture_output=True)
        for name in self.names:
            subprocess.run(['ip', 'netns', 'del', name], capture_output=True)
        subprocess.run(['ip', 'link', 'del', self.bridge], capture_output=True)

    def popen(self, k, cmd, env, **kwargs):
        """Start cmd in host k."""
        return subprocess.Popen(['ip', 'netns', 'exec', self.names[k], *cmd], env=env,
                                **kwargs)

    def receive_buffer_drops(self, k):
        """Datagrams host k's UDP sockets dropped so far because their receive buffer was full
        (RcvbufErrors of the namespace's /proc/net/snmp)."""
        out = subprocess.run(['ip', 'netns', 'exec', self.names[k], 'cat', '/proc/net/snmp'],
                             check=True, capture_output=True, text=True).stdout
        names, values = (line.split()[1:] for line in out.splitlines()
                         if line.startswith('Udp:'))
        return int(dict(zip(names, values, strict=True))['RcvbufErrors'])

    def nft(self, k, script):
        """Run an nftables script in host k."""
        subprocess.run(['ip', 'netns', 'exec', self.names[k], 'nft', '-f', '-'], input=script,
                       check=True, capture_output=True, text=True)

    def counters(self, k, table):
        """The packet counters of host k's nftables `table`, rule by rule in order."""
        out = subprocess.run(['ip', 'netns', 'exec', self.names[k], 'nft', '-j', 'list', 'table',
                              'inet', table], check=True, capture_output=True, text=True).stdout
        rules = [item['rule'] for item in json.loads(out)['nftables'] if 'rule' in item]
        return [next(e['counter']['packets'] for e in rule['expr'] if 'counter' in e)
                for rule in rules]

    def loss(self, k, percent):
        """Drop `percent`% of the packets host k receives from the others, at random; counted
        (counters(k, 'faults'): [received, dropped])."""
        self.nft(k, 'table inet faults {\n chain input { type filter hook input priority 0;\n'
                    '  iifname != "lo" counter\n'
                    f'  iifname != "lo" numgen random mod 100 < {int(percent)} counter drop\n'
                    ' }\n}\n')

    def partition(self, k):
        """Cut host k off: every packet to or from another host is dropped (counted)."""
        self.nft(k, 'table inet cut {\n'
                    ' chain input { type filter hook input priority 0;'
                    ' iifname != "lo" counter drop; }\n'
                    ' chain output { type filter hook output priority 0;'
                    ' oifname != "lo" counter drop; }\n'
                    '}\n')

    def heal(self, k):
        """Undo partition(k); returns the packets it dropped, [in, out]."""
        dropped = self.counters(k, 'cut')
        self.nft(k, 'delete table inet cut\n')
        return dropped


def zombie_segments():
    """Clean Fast DDS's shared-memory leftovers of dead processes (the spawner's
    `dds.clean_segments`: `fastdds shm clean`, which keeps what a live participant holds): how
    many segments there were (None: the tool could not run)."""
    from swarm_polar.spawner import dds
    return dds.clean_segments(timeout=60)


class Postgres:
    """
    A PostgreSQL server of the test's own (Debian's postgresql): a new cluster in a temporary
    folder of /tmp (pytest's are closed to other users), trust authentication, on a free
    port of 127.0.0.1, with an empty database `optuna`; stopped and removed on exit. As root
    it runs as the postgres user (initdb refuses root).
    """

    def __init__(self):
        import glob
        found = sorted(glob.glob('/usr/lib/postgresql/*/bin/initdb')) or [shutil.which('initdb')]
        if not found[-1]:
            raise RuntimeError('PostgreSQL is not installed: scripts/setup_env.sh installs it')
        self.bin = pathlib.Path(found[-1]).parent
        self.folder = pathlib.Path(tempfile.mkdtemp(prefix='swarm_polar_pg_'))
        self.data = self.folder / 'data'
        self.user = ['runuser', '-u', 'postgres', '--'] if os.geteuid() == 0 else []
        self.port = _free_port()
        self.url = f'postgresql://postgres@127.0.0.1:{self.port}/optuna'

    def _run(self, tool, *args):
        subprocess.run([*self.user, str(self.bin / tool), *args], check=True,
                       capture_output=True, text=True)

    def __enter__(self):
        if self.user:
            shutil.chown(self.folder, user='postgres', group='postgres')
        self._run('initdb', '-D', str(self.data), '--auth=trust', '-U', 'postgres', '--no-sync')
        self._run('pg_ctl', '-D', str(self.data), '-w', '-l', str(self.folder / 'log'), '-o',
                  f'-p {self.port} -c listen_addresses=127.0.0.1 -k {self.folder}', 'start')
        self._run('createdb', '-h', '127.0.0.1', '-p', str(self.port), '-U', 'postgres', 'optuna')
        return self

    def __exit__(self, *exc):
        self._run('pg_ctl', '-D', str(self.data), '-m', 'immediate', '-w', 'stop')
        shutil.rmtree(self.folder, ignore_errors=True)


def _free_port():
    import socket
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]
