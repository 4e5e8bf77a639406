#!/usr/bin/env python3
# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Start a swarm of robot nodes (and optionally the world): see `spawn_swarm.py --help`."""

import sys

from swarm_polar.spawner import main

if __name__ == '__main__':
    sys.exit(main())
