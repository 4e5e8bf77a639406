# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The metrics of a run at one step: the common swarm metrics (core.metrics, eq. 12-14), the
behaviour's own (its METRICS and step_metrics), then the contacts between bodies
(core.collisions). Both engines record these columns on /swarm/metrics; the JSON summary's
initial and final metrics hold the first two groups, its timing the contact totals.
"""

from typing import TYPE_CHECKING
import numpy as np

from swarm_polar.core import behaviours, metrics
from swarm_polar.core.collisions import ContactLog

if TYPE_CHECKING:   # the run parameters (core.params imports the behaviours)
    from swarm_polar.core.params import SwarmParams

COMMON = {'time': 's', 'average_distance': 'm', 'main_aggregate_fraction': 'fraction',
          'ecs': 'robots', 'td': 'm (sum)', 'largest_cluster': 'robots', 'live_robots': 'robots'}


CONTACTS = {'contacts': 'contacts', 'new_collisions': 'contacts', 'min_gap': 'm (gap)'}


def step_columns(behaviour: str) -> list[str]:
    """Names of the per-step metrics of a behaviour (the columns of /swarm/metrics)."""
    return list(units(behaviour))


def units(behaviour: str) -> dict[str, str]:
    """{column: unit} of the per-step metrics of a behaviour."""
    return {**COMMON, **behaviours.get(behaviour).METRICS, **CONTACTS}


def step_metrics(params: 'SwarmParams', landmarks: np.ndarray, time: float, positions: np.ndarray,
                 alive: np.ndarray, first: np.ndarray) -> np.ndarray:
    """
    Per-step metrics of one swarm, in the order of step_columns.

    :param landmarks: (L, 2) the run's beacons [m]
    :param time: sim time [s]
    :param positions: (N, 2) ground truth [m]
    :param alive: (N,) bool; swarm metrics are over every robot, live_robots counts the alive
    :param first: (N, 2) the run's first positions [m]
    """
    m = metrics.aggregation_metrics(positions, params.t_close)
    row = [time, m['average_distance'], m['main_aggregate_fraction'], m['ecs'], m['td'],
           m['largest_cluster'], float(np.count_nonzero(alive))]
    row += behaviours.get(params.behaviour).step_metrics(params, landmarks, time, positions,
                                                         alive, first)
    return np.array(row, dtype=float)


class StepMetrics:
    """The rows of /swarm/metrics of one swarm, step after step (the contacts need the last)."""

    def __init__(self, params: 'SwarmParams', landmarks: np.ndarray):
        self.params, self.landmarks = params, landmarks
        self.columns = step_columns(params.behaviour)
        self.contacts = ContactLog(params.robots, params.body_radius, params.t_s)
        self.first = None

    def row(self, time: float, positions: np.ndarray, alive: np.ndarray) -> np.ndarray:
        """The metrics of the positions (N, 2) [m] at sim time `time` [s]."""
        if self.first is None:
            self.first = np.array(positions, dtype=float)
        row = step_metrics(self.params, self.landmarks, time, positions, alive, self.first)
        return np.concatenate([row, self.contacts.update(positions)])


def snapshot(params: 'SwarmParams', landmarks: np.ndarray, time: float, positions: np.ndarray,
             first: np.ndarray) -> dict:
    """Every metric of one swarm at one moment, as a dict (the JSON summary's initial/final)."""
    out = metrics.aggregation_metrics(positions, params.t_close)
    own = behaviours.get(params.behaviour)
    values = own.step_metrics(params, landmarks, time, positions,
                              np.ones(len(positions), dtype=bool), first)
    out.update(zip(own.METRICS, values, strict=True))
    return out
