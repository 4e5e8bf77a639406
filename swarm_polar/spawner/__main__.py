# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""`python -m swarm_polar.spawner`: the spawner (as scripts/spawn_swarm.py)."""

import sys

from swarm_polar.spawner.cli import main

sys.exit(main())
