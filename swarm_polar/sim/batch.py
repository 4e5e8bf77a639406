# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Run the batch engine over seeds and summarise the runs (what `swarm-polar sim` does)."""

from typing import TYPE_CHECKING
from collections.abc import Callable
import numpy as np

from swarm_polar.sim import results
from swarm_polar.sim.engine import BatchEngine
from swarm_polar.core import behaviours, collisions
from swarm_polar.sim.engine import Trace

if TYPE_CHECKING:   # only for annotations
    from swarm_polar.core.params import SwarmParams


def trackers_for(params: 'SwarmParams', landmarks: np.ndarray) -> list:
    """
    The timing trackers of a run: its behaviour's (see core.behaviours) and, with bodies, the
    contacts' (core.collisions); a list, maybe empty.
    """
    tracker = behaviours.get(params.behaviour).timing(params, landmarks)
    out = [] if tracker is None else [tracker]
    if params.body_radius > 0.0:
        out.append(collisions.Tracker(params, len(landmarks)))
    return out


def run_batch(params: 'SwarmParams', seeds: list[int] | None, progress: Callable | None = None,
              trace_every: int = 0,
              failures: dict | None = None) -> tuple[dict, BatchEngine, list, Trace | None]:
    """
    Simulate len(seeds) swarms together and summarise them.

    :returns: (summary document, engine, trackers, trace)
    """
    engine = BatchEngine(params, seeds=seeds)
    trackers = trackers_for(params, engine.landmarks)
    trace, wall = engine.run(trackers=trackers, progress=progress, trace_every=trace_every,
                             failures=failures)
    timing = [{} for _ in seeds]
    for tracker in trackers:
        for k, extra in enumerate(tracker.summary()):
            timing[k].update(extra)
    ranks = engine.ranks()
    runs = [results.run_record(params, s, engine.initial[k], engine.poses[k],
                               engine.landmarks[k], timing[k],
                               failed=np.flatnonzero(~engine.alive[k]),
                               ranks=None if ranks is None else ranks[k])
            for k, s in enumerate(engine.seeds)]
    doc = results.summarise('batch', params, runs, wall_seconds=wall)
    return doc, engine, trackers, trace
