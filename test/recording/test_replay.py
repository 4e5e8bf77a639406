# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Replay and the live view without ROS: batch runs to MCAP, to Rerun, read back."""

import collections

import numpy as np
import pytest

from swarm_polar.core import behaviours, run_metrics
from swarm_polar.core.params import SwarmParams
from swarm_polar.recording import replay
from swarm_polar.recording.live import LiveView
from swarm_polar.recording.run_layout import write_batch_run
from swarm_polar.sim.engine import BatchEngine


def _entities(path):
    import rerun.chunk as rrc
    by_entity = collections.defaultdict(int)
    for chunk in rrc.RrdReader(str(path)).store().stream().to_chunks():
        by_entity[chunk.entity_path] += chunk.num_rows
    return by_entity


@pytest.mark.parametrize('behaviour', behaviours.NAMES)
def test_every_metric_family_holds_one_unit_and_td_stands_alone(behaviour):
    families = replay.families(behaviour)
    units = run_metrics.units(behaviour)
    assert set(families) == set(run_metrics.step_columns(behaviour)) - {'time'}
    for family in set(families.values()):
        assert len({units[m] for m, f in families.items() if f == family}) == 1, family
    assert [m for m, f in families.items() if f == families['td']] == ['td']


@pytest.mark.parametrize('behaviour', behaviours.NAMES)
def test_a_batch_run_replays_with_its_behaviours_overlay_and_metric_plots(tmp_path,
                                                                           behaviour):
    p = SwarmParams(behaviour=behaviour, robots=6, iterations=40, workspace=10.0,
                    sensing_radius=float('inf'))
    engine = BatchEngine(p)
    trace, _ = engine.run(trace_every=1)
    _, poses, commands = trace.arrays()
    write_batch_run(tmp_path / 'run.mcap', p, (range(len(poses)), poses[:, 0], commands[:, 0]),
                    engine.failed_at[0])
    run = replay.replay(str(tmp_path / 'run.mcap'), save=str(tmp_path / 'run.rrd'))
    assert len(run['times']) == 41
    seen = _entities(tmp_path / 'run.rrd')
    assert seen['/world/robots'] == 41 and seen['/world/workspace'] == 1
    families = replay.families(behaviour)
    for name in run_metrics.step_columns(behaviour)[1:]:
        assert seen[f'/metrics/{families[name]}/{name}'] == 41, name
    overlay = behaviours.get(behaviour).overlay(p, engine.landmarks[0], poses[0, 0, :, :2])
    for shape in overlay.shapes:
        assert seen[f'/world/{shape.name}'] == 1
    assert (seen['/world/chain'] == 41) == (overlay.chain is not None)


def test_the_live_view_logs_first_last_and_at_most_its_rate(tmp_path, monkeypatch):
    p = SwarmParams(behaviour='rendezvous', robots=5, iterations=30)
    clock = iter(np.arange(0.0, 100.0, 0.01))       # 10 ms of wall time per step
    monkeypatch.setattr('swarm_polar.recording.live.time.monotonic', lambda: next(clock))
    view = LiveView(p, str(tmp_path / 'live.rrd'))
    engine = BatchEngine(p)
    view.step(0, engine.poses[0], engine.alive[0])
    for _ in range(p.iterations):
        engine.step()
        view.step(engine.step_index, engine.poses[0], engine.alive[0])
    view.close()
    seen = _entities(tmp_path / 'live.rrd')
    # 20 steps/s at most of a run stepping at 100 steps/s: about one step in five, plus the
    # first and the last.
    assert 6 <= seen['/world/robots'] == view.logged <= 10
    assert seen['/metrics/fraction/in_zone_fraction'] == view.logged
    assert seen['/world/zone'] == 1


def test_bodies_are_drawn_at_their_size_with_contacts_highlighted(tmp_path):
    import rerun.chunk as rrc
    p = SwarmParams(behaviour='aggregation', robots=12, iterations=120, workspace=3.0,
                    body_radius=0.06)
    engine = BatchEngine(p)
    trace, _ = engine.run(trace_every=1)
    _, poses, commands = trace.arrays()
    write_batch_run(tmp_path / 'run.mcap', p, (range(len(poses)), poses[:, 0], commands[:, 0]),
                    engine.failed_at[0])
    replay.replay(str(tmp_path / 'run.mcap'), save=str(tmp_path / 'run.rrd'))
    seen = _entities(tmp_path / 'run.rrd')
    assert seen['/world/contacts'] == 121 and seen['/metrics/contacts/contacts'] == 121
    assert seen['/metrics/gap/min_gap'] == 121
    radii = set()
    for chunk in rrc.RrdReader(str(tmp_path / 'run.rrd')).store().stream().to_chunks():
        if chunk.entity_path == '/world/robots':
            batch = chunk.to_record_batch()
            column = next(n for n in batch.schema.names if 'radii' in n)
            radii |= {r for row in batch.column(column).to_pylist() for r in row}
    assert radii and all(r == pytest.approx(0.06) for r in radii)   # stored as float32
