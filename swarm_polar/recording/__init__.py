# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""MCAP recording (rosbag2's layout) and Rerun replay; no rclpy needed."""
