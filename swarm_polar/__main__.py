# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""`python -m swarm_polar` runs the swarm-polar command."""

import sys

from swarm_polar.cli import main

sys.exit(main())
