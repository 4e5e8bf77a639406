# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The processes of a run: start the world, the metrics node and the robot groups, watch for
crashes, stop them all (SIGINT, then SIGTERM, then SIGKILL, STOP_GRACE s apart).

Children run in their own sessions with a parent-death signal (nodes/runtime.py), so Ctrl-C
reaches only the spawner, and the spawner's death stops them all. Many small robot groups
(`forked`) are forked by one fork server (nodes/robot_forks.py) once the world is up
(`release`), each watched through a `Forked` handle as the others are through their Popen.
"""

import os
import signal
import subprocess
import sys
import threading
import time

from swarm_polar.spawner import dds

STOP_GRACE = 3.0      # seconds between SIGINT, SIGTERM and SIGKILL when stopping children
FINE = (0, 130, -signal.SIGINT, -signal.SIGTERM)   # exit statuses that are not a crash
# Beyond MANY_PROCESSES robot groups of at most this many robots each, the groups are forked
# once the world is up (100 Python start-ups at once starved the world on 2 cores); bigger
# groups forked at once met the world too slowly, so they are started one by one.
FORK_GROUP_MAX = 16


def default_processes(robots):
    """A few processes: one per core, and no more than the robots."""
    return max(1, min(robots, os.cpu_count() or 1))


def forked(groups):
    """Whether the robot groups (lists of indices) are forked by a fork server."""
    return len(groups) > dds.MANY_PROCESSES and max(map(len, groups)) <= FORK_GROUP_MAX


def split(robots, processes):
    """
    Robot indices of each process, as blocks of near-equal size.

    :param robots: N (robots 0..N-1) or the indices this host owns, in order
    """
    ids = list(range(robots)) if isinstance(robots, int) else list(robots)
    base, extra = divmod(len(ids), processes)
    out, start = [], 0
    for k in range(processes):
        size = base + (1 if k < extra else 0)
        out.append(ids[start:start + size])
        start += size
    return [b for b in out if b]


def indices_text(group):
    """'0-49' for a contiguous block, else '0,2,7' (what robot_group --indices takes)."""
    if group == list(range(group[0], group[-1] + 1)):
        return f'{group[0]}-{group[-1]}'
    return ','.join(str(i) for i in group)


class Forked:
    """A robot group forked by the fork server: the part of a Popen that Swarm uses."""

    def __init__(self):
        self.pid = None
        self.returncode = None

    def poll(self):
        """The exit status, or None while it runs (or was not forked yet)."""
        return self.returncode

    def send_signal(self, sig):
        """Signal the group's process if it runs."""
        if self.pid is not None and self.returncode is None:
            try:
                os.kill(self.pid, sig)
            except ProcessLookupError:
                pass


class ForkServer:
    """The fork server's process and a handle for each of its groups."""

    def __init__(self, env, groups, lean, ros):
        self.groups = {indices_text(g): Forked() for g in groups}
        cmd = [sys.executable, '-m', 'swarm_polar.nodes.robot_forks',
               '--groups', ';'.join(self.groups), *(['--lean'] if lean else []), *ros]
        self.proc = subprocess.Popen(cmd, env=env, start_new_session=True, text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        threading.Thread(target=self._follow, daemon=True).start()

    def release(self):
        """Fork the groups now."""
        try:
            self.proc.stdin.write('go\n')
            self.proc.stdin.close()
        except (BrokenPipeError, ValueError):   # it died already: crashed() says so
            pass

    def _follow(self):
        """Keep the handles up to date from the server's report lines."""
        for line in self.proc.stdout:
            kind, *fields = line.split()
            if kind == 'started':
                self.groups[fields[1]].pid = int(fields[0])
            elif kind == 'exited':
                self.groups[fields[0]].returncode = int(fields[1])
        status = self.proc.wait()   # a group it could not report on went with it
        for handle in self.groups.values():
            if handle.returncode is None:
                handle.returncode = status if status not in FINE else -signal.SIGTERM


class Swarm:
    """The child processes of one run."""

    def __init__(self, env, params_path, groups, with_world, lean, metrics=None,
                 robot_env=None, fork=False):
        """
        :param robot_env: the robot groups' environment (None: env)
        :param fork: the groups are forked by a fork server (`forked`), else one process is
            started per group
        """
        self.env = env
        self.children = []   # (label, Popen or Forked)
        self.forks = None
        ros = ['--ros-args', '--params-file', params_path]
        recording = metrics is not None and '--output' in metrics
        if recording:   # up before the world, which waits for it
            self.start('metrics', ['-m', 'swarm_polar.nodes.metrics', *metrics, *ros])
        if with_world:
            self.start('world', ['-m', 'swarm_polar.nodes.world', *ros])
        robot_env = env if robot_env is None else robot_env
        if fork and groups:
            self.forks = ForkServer(robot_env, groups, lean, ros)
            self.children.append(('robot fork server', self.forks.proc))
            self.children += [(f'robots {text}', h) for text, h in self.forks.groups.items()]
            groups = []
        for group in groups:
            cmd = ['-m', 'swarm_polar.nodes.robot_group',
                   '--indices', indices_text(group), *(['--lean'] if lean else []), *ros]
            self.start(f'robots {indices_text(group)}', cmd, robot_env)
        if metrics is not None and not recording:   # it only publishes: joins when it is up
            self.start('metrics', ['-m', 'swarm_polar.nodes.metrics', *metrics, *ros])

    def start(self, label, args, env=None):
        """Start one child in its own session (Ctrl-C reaches only the spawner), with env (None:
        the children's)."""
        proc = subprocess.Popen([sys.executable, *args], env=self.env if env is None else env,
                                start_new_session=True)
        self.children.append((label, proc))

    @property
    def waiting(self):
        """Whether robot groups wait for `release` (the fork server's)."""
        return self.forks is not None and not self.forks.proc.stdin.closed

    def release(self):
        """Start the robot groups that wait (once the world is up)."""
        if self.waiting:
            self.forks.release()

    def child(self, label):
        """The child process with this label, or None."""
        return next((p for name, p in self.children if name == label), None)

    def world(self):
        """The world process, if started here."""
        return self.child('world')

    def crashed(self):
        """Labels and exit codes of children that exited with an error."""
        return [(label, p.returncode) for label, p in self.children
                if p.poll() is not None and p.returncode not in FINE]

    def signalled(self):
        """Labels of children that ended by a signal (they did not tear down their DDS)."""
        return [label for label, p in self.children
                if p.poll() is not None and p.returncode < 0]

    def stop(self):
        """SIGINT every child, then SIGTERM, then SIGKILL; wait for all of them. Children
        that ended by a signal leave their shared-memory files: remove them."""
        if self.waiting:   # a fork server that forked nothing leaves at once
            self.forks.proc.stdin.close()
        self._terminate()
        if self.signalled():
            dds.clean_segments()

    def _terminate(self):
        """The signals of stop(), STOP_GRACE s apart, until every child has exited."""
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


def leave(status):
    """
    Exit with `status` now, without destroying the monitor's node.

    By then every child is stopped and every file written. Destroying the node could block
    forever inside Fast DDS (seen after the world gave up on 100 robot processes: a thread
    waiting for a writer's mutex while holding the GIL, so no Python timeout could end it),
    and the monitor's participant (UDP only, see dds.environments) leaves nothing behind to clean.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
