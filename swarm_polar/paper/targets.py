# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The paper's calibration target (`swarm-polar calibrate --target paper`): what it reports,
as calibration targets over the default search space."""

from swarm_polar.calibrate.targets import default_space, Spec, Target
from swarm_polar.paper import PAPER


def paper_targets() -> tuple[Target, ...]:
    """What the paper reports (PAPER; docs/paper/REPORT.md)."""
    out = []
    for n, figure in ((10, 'Fig. 20'), (100, 'Fig. 22')):
        out.append(Target(f'rendezvous_time_n{n}', 'rendezvous', n, 'timing.rendezvous_time',
                          PAPER[f'rendezvous_time_n{n}'], objective='rendezvous_time',
                          doc=figure))
    for n in (10, 100):
        out.append(Target(f'spread_ratio_n{n}', 'rendezvous', n, 'spread_ratio', 0.0,
                          objective='arrival_spread', doc='"practically simultaneous" arrivals'))
    out.append(Target('main_aggregate_n10', 'aggregation', 10, 'main_aggregate_robots',
                      PAPER['aggregation_main_aggregate_robots_n10'], objective='aggregation',
                      doc='Fig. 13: 7 of 10 robots'))
    out.append(Target('ecs_initial_n10', 'aggregation', 10, 'initial.ecs', PAPER['ecs_initial'],
                      objective='aggregation', doc='Fig. 11: ECS 1 at the start'))
    return tuple(out)


def spec() -> Spec:
    """The `paper` target."""
    return Spec(paper_targets(), default_space(), name='paper')
