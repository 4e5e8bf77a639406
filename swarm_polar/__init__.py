# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""swarm_polar: self-organised aggregation, flocking and rendezvous of differential-drive robots.

The polar posture law of the seed paper as a ROS 2 swarm and a batch engine.
"""

__version__ = '0.1.0'
