# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Per-step metric trackers for the batch engine (cheap, O(N) per step per swarm).

Each has update(engine), called at the start and after every step, and summary() -> one dict
per swarm.
"""

import numpy as np

from swarm_polar.core import metrics
from swarm_polar.sim import scenarios


class RendezvousTracker:
    """First time each robot is inside the zone, and the first time all are at once."""

    def __init__(self, params, landmarks):
        self.params = params
        self.point = np.asarray(landmarks)[:, 0, :]     # (B, 2)
        b = len(self.point)
        self.arrival = np.full((b, params.robots), np.nan)
        self.all_in = np.full(b, np.nan)
        self.times, self.distances = [], []

    def update(self, engine):
        """Record distances to the rendezvous point at the engine's current time."""
        d = np.linalg.norm(engine.poses[..., :2] - self.point[:, None, :], axis=-1)
        inside = d <= self.params.zone_radius
        t = engine.time
        self.arrival = np.where(np.isnan(self.arrival) & inside, t, self.arrival)
        live = engine.alive
        everyone = np.all(inside | ~live, axis=-1)
        self.all_in = np.where(np.isnan(self.all_in) & everyone, t, self.all_in)
        self.times.append(t)
        self.distances.append(d)

    def summary(self):
        """Per-swarm rendezvous timing."""
        return [metrics.arrival_summary(a, t) for a, t in zip(self.arrival, self.all_in)]


class FlockingTracker:
    """Spacing error along the chain and the leader's tracking error, every step."""

    def __init__(self, params):
        self.params = params
        self.times, self.spacing, self.tracking = [], [], []

    def update(self, engine):
        """Record the errors at the engine's current time (once ranks are known)."""
        ranks = engine.ranks()
        if not np.all(ranks > 0):
            return
        p = self.params
        desired = scenarios.desired_point(p, engine.time)
        spacing, tracking = [], []
        for k in range(len(ranks)):
            xy = engine.poses[k, :, :2]
            leader = metrics.chain_order(ranks[k])[0]
            spacing.append(np.abs(metrics.spacing_errors(xy, ranks[k], p.spacing)))
            tracking.append(metrics.tracking_error(xy[leader], desired))
        self.times.append(engine.time)
        self.spacing.append(np.array(spacing))
        self.tracking.append(np.array(tracking))

    def summary(self, settle_fraction=0.5):
        """Per-swarm errors: final, and mean over the last (1 - settle_fraction) of the run."""
        if not self.times:
            return []
        spacing = np.array(self.spacing)          # (T, B, N-1)
        tracking = np.array(self.tracking)        # (T, B)
        late = slice(int(len(self.times) * settle_fraction), None)
        out = []
        for k in range(spacing.shape[1]):
            s = spacing[:, k]
            mean_s = s.mean(axis=-1) if s.shape[-1] else np.zeros(len(s))
            out.append({
                'spacing_error_final': float(mean_s[-1]),
                'spacing_error_settled': float(mean_s[late].mean()),
                'spacing_error_max_settled': float(s[late].max()) if s.shape[-1] else 0.0,
                'tracking_error_final': float(tracking[-1, k]),
                'tracking_error_settled': float(tracking[late, k].mean()),
            })
        return out


def trackers_for(params, engine):
    """The trackers that apply to the run's behaviour."""
    if params.behaviour == 'rendezvous':
        return [RendezvousTracker(params, engine.landmarks)]
    if params.behaviour == 'flocking':
        return [FlockingTracker(params)]
    return []
