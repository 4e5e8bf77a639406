# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Helpers shared by the tests: private ROS domains, running the spawner and the batch CLI."""

import itertools
import json
import os
import pathlib
import subprocess
import sys
import time

from conftest import ROOT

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


def spawn(env, *args, timeout=180, json_path=None):
    """Run scripts/spawn_swarm.py to completion; returns (CompletedProcess, summary or None)."""
    cmd = [sys.executable, str(ROOT / 'scripts' / 'spawn_swarm.py'), *args]
    if json_path is not None:
        cmd += ['--json', str(json_path)]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    doc = None
    if json_path is not None and pathlib.Path(json_path).exists():
        doc = json.loads(pathlib.Path(json_path).read_text())
    return r, doc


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
