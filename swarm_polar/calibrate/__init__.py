# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
`swarm-polar calibrate`: which setting of the paper's unreported parameters reproduces a target.

- targets.py: what to match (the paper's numbers, or a YAML file) and the search space;
- evaluate.py: a generation of trials as one batch of B = trials x seeds rows per target group;
- study.py: the optuna study (storage, sampler, workers, the ask-and-tell loop);
- outputs.py: the best parameters as a params YAML, the losses, the figures.
"""
