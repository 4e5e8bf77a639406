# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Layering: core/, sim/ and paper/ never import ROS; only nodes/ touches message packages."""

import subprocess
import sys

from conftest import ROOT
ROS_MODULES = ('rclpy', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'rosgraph_msgs',
               'builtin_interfaces')


def test_importing_core_and_sim_imports_no_ros_module():
    code = ('import sys, pkgutil, importlib, swarm_polar.core, swarm_polar.sim\n'
            'import swarm_polar.paper\n'
            'for pkg in (swarm_polar.core, swarm_polar.sim, swarm_polar.paper):\n'
            '    for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):\n'
            '        importlib.import_module(m.name)\n'
            'import swarm_polar.cli, swarm_polar.sim.batch\n'
            f'print(sorted(m for m in sys.modules if m.split(".")[0] in {ROS_MODULES!r}))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert out.stdout.strip() == '[]', out.stdout


def test_no_source_outside_nodes_mentions_ros_packages():
    for path in (ROOT / 'swarm_polar').rglob('*.py'):
        rel = path.relative_to(ROOT / 'swarm_polar')
        if rel.parts[0] in ('nodes', 'recording', 'spawner'):
            continue
        text = path.read_text()
        for name in ROS_MODULES:
            assert f'import {name}' not in text and f'from {name}' not in text, (rel, name)
