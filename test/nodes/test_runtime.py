# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The node executables' shared main (nodes/runtime.py)."""

import json
import subprocess
import sys

_SPUN = """
import gc, json
import rclpy
from swarm_polar.nodes.runtime import run_nodes

seen = {}

def build():
    node = rclpy.create_node('runtime_probe')
    node.ballast = [[] for _ in range(1_000_000)]   # what 1000 robot nodes hold, roughly
    return [node]

def until():   # the first check, before the first spin
    seen.update(frozen=gc.get_freeze_count())
    return True

status = run_nodes(build, ['probe'], until)
print(json.dumps(dict(seen, status=status)))
"""


def test_the_objects_built_with_the_nodes_are_out_of_the_collectors_reach_while_spinning(
        ros_env):
    # A process of 1000 robot nodes ran full collections of 100-200 ms every 10-30 s of a run,
    # each a step's period lost; frozen, a collection skips them.
    out = subprocess.run([sys.executable, '-c', _SPUN], env=ros_env, capture_output=True,
                         text=True, timeout=120, check=True).stdout
    found = json.loads(out.splitlines()[-1])
    assert found['status'] == 0
    assert found['frozen'] >= 1_000_000   # a full collection skips them (~0.05 s of scanning)
