# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The live view: a run streamed to Rerun while it runs (`spawn_swarm.py --view`), in the replay's
layout (replay.py: the same entities, colours, overlay and blueprint).

The spawner's monitor hands it every step's ground truth; it logs at most MAX_RATE steps per
wall second (the last one of each interval, and always the first and the last step), so a fast
lockstep run is not slowed down by the viewer: the recorded file, replayed, has every step.
Targets: 'spawn' (a native viewer), 'web' (the web viewer on http://localhost:9090), or a path
ending in .rrd (a file, written as the run goes).
"""

import time

import numpy as np

from swarm_polar.core import run_metrics
from swarm_polar.core.timebase import step_time
from swarm_polar.recording import replay
from swarm_polar.sim import scenarios

MAX_RATE = 20.0   # steps logged per wall second at most


class LiveView:
    """Stream one run's steps to a Rerun viewer (or .rrd file)."""

    def __init__(self, params, target):
        import rerun as rr
        self.params = params
        self.rec = rr.RecordingStream('swarm_polar')
        self.url = None
        self.to_file = target not in ('spawn', 'web')
        layout = replay.blueprint(params.behaviour)
        if target == 'spawn':
            self.rec.spawn(default_blueprint=layout)
        elif target == 'web':
            uri = self.rec.serve_grpc(default_blueprint=layout)
            rr.serve_web_viewer(web_port=replay.WEB_PORT, open_browser=False, connect_to=uri)
            self.url = f'http://localhost:{replay.WEB_PORT}/?url={uri}'
        else:
            self.rec.save(target, default_blueprint=layout)
        self.metrics = run_metrics.StepMetrics(params, scenarios.landmarks(params, params.seed))
        self.columns = self.metrics.columns
        self.families = replay.families(params.behaviour)
        self.first = self.overlay = None
        self.last_logged = -np.inf
        self.pending = None
        self.logged = 0

    def step(self, step: int, poses: np.ndarray, alive: np.ndarray) -> None:
        """The ground truth after `step` steps; logged now or kept for the next interval."""
        if self.first is None:
            self.first = np.array(poses[:, :2])
            self.overlay = replay.run_overlay(self.params, self.first)
            replay.log_static(self.rec, self.params, self.overlay, 'ros (live)')
        self.pending = (step, np.array(poses), np.array(alive))
        now = time.monotonic()
        if step == 0 or step >= self.params.iterations or now - self.last_logged >= 1 / MAX_RATE:
            self.last_logged = now
            self.flush()

    def flush(self) -> None:
        """Log the pending step."""
        import rerun as rr
        if self.pending is None:
            return
        step, poses, alive = self.pending
        self.pending = None
        p, rec = self.params, self.rec
        t = step_time(step, p.t_s)
        rec.set_time(replay.TIMELINE, duration=t)
        colours = replay.colours(p, self.overlay, poses[:, :2])
        colours[~alive] = replay.FAILED
        links = replay.contact_links(p, poses[:, :2], colours)
        rec.log('world/robots', rr.Points2D(poses[:, :2], colors=colours,
                                            radii=replay.body_size(p)))
        if p.body_radius > 0.0:
            rec.log('world/contacts', rr.LineStrips2D(links, colors=replay.TOUCHING))
        rec.log('world/headings', rr.Arrows2D(
            origins=poses[:, :2], vectors=0.8 * np.column_stack([np.cos(poses[:, 2]),
                                                                 np.sin(poses[:, 2])]),
            colors=colours))
        if self.overlay.chain is not None:
            rec.log('world/chain', rr.LineStrips2D([poses[self.overlay.chain, :2]]))
        row = self.metrics.row(t, poses[:, :2], alive)   # contacts: since the last one logged
        for name, value in zip(self.columns, row, strict=True):
            if name != 'time':
                rec.log(replay.metric_path(name, self.families[name]), rr.Scalars(value))
        self.logged += 1

    def close(self) -> None:
        """Log what is pending and flush the stream."""
        self.flush()
        self.rec.flush()
        if self.to_file:
            self.rec.disconnect()   # finishes the file (its footer)
