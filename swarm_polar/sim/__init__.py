# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The batch engine, scenarios and the sensing model (no ROS)."""
