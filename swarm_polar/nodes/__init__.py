# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""rclpy nodes and the message <-> numpy conversions (the only place that touches messages)."""
