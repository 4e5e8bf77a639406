# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The science, written once as pure numpy: control law, kinematics, behaviours, metrics."""
