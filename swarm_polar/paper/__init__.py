# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Reproduction of the paper's experiments (`swarm-polar paper`): data, figures, REPORT.md."""

# The studies of a full run, in order (swarm_polar.paper.run; `--only` picks some).
STUDIES = ('aggregation', 'rendezvous', 'flocking', 'sensitivity', 'robustness', 'scalability',
           'bodies', 'calibration')
