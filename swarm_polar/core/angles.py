# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Angle helpers. Every angle swarm_polar returns is wrapped to [-pi, pi)."""

import numpy as np


def wrap(angle):
    """Wrap an angle [rad] (any shape) to [-pi, pi)."""
    return np.remainder(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
