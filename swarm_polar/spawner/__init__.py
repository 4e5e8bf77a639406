# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Start a ROS 2 swarm: N robot nodes over P processes, optionally the world (and metrics node).

Split by job: `cli` (the command line and a run's course), `dds` (ROS_DOMAIN_ID, discovery range
and the Fast DDS profile of the processes), `processes` (starting, watching and stopping the
children). The monitor node the spawner hosts is nodes/monitor.py.
"""

from swarm_polar.spawner.cli import main

__all__ = ['main']
