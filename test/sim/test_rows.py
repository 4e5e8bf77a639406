# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Rows with their own parameters (sim/rows.py, sim/sweep.py): each row equals its run alone."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from swarm_polar.core.errors import ParameterError
from swarm_polar.core.params import SwarmParams
from swarm_polar.sim import sweep
from swarm_polar.sim.engine import BatchEngine
from swarm_polar.sim.rows import RowParams


@pytest.mark.parametrize('behaviour, robots, swept, extra', [
    ('rendezvous', 10, {'k1': ['0.3', '0.9'], 'd_lim': ['5', '40'], 'eps': ['0.1', '0.3']}, {}),
    ('aggregation', 30, {'sensing_radius': ['5', 'inf', '12'], 'k3': ['0.2', '1']}, {}),
    ('flocking', 10, {'k1': ['0.3', '0.9'], 'k2': ['1', '2']}, {}),
    # Above ALL_PAIRS_MAX: cell lists (finite radii) or all pairs (one of them inf).
    ('aggregation', 450, {'sensing_radius': ['6', '9']}, {}),
    ('rendezvous', 450, {'sensing_radius': ['6', 'inf']}, {}),
    # Bodies and avoidance: the contacts and the barrier read the per-row radius too.
    ('rendezvous', 30, {'sensing_radius': ['3', '20'], 'k1': ['0.5', '2']},
     {'body_radius': 0.06, 'avoidance': True}),
])
def test_each_row_equals_its_run_alone(behaviour, robots, swept, extra):
    base = SwarmParams(behaviour=behaviour, robots=robots, iterations=40, **extra)
    sets = sweep.grid(base, swept)
    seeds = [0, 3]
    rows, row_seeds = sweep.rows_of(sets, seeds)
    batch = BatchEngine(rows, seeds=row_seeds)
    batch.run()
    for k, seed in enumerate(row_seeds):
        alone = BatchEngine(sets[k // len(seeds)], seeds=[seed])
        alone.run()
        assert np.array_equal(alone.poses[0], batch.poses[k]), (k, sets[k // len(seeds)])


def test_sweep_documents_match_runs_of_their_own():
    base = SwarmParams(behaviour='rendezvous', robots=8, iterations=300)
    sets = sweep.grid(base, {'k1': ['0.05', '0.5']})
    docs = sweep.run_sweep(sets, [1, 2])
    from swarm_polar.sim.batch import run_batch
    for doc, p in zip(docs, sets, strict=True):
        alone, *_ = run_batch(p, [1, 2])
        assert doc['parameters'] == alone['parameters']
        assert json.dumps(doc['runs']) == json.dumps(alone['runs'])   # NaN != NaN in ==


def test_rows_may_differ_only_in_per_row_parameters():
    p = SwarmParams()
    RowParams([p, p.replace(k1=2.0)])
    with pytest.raises(ParameterError, match="'robots' differs between the rows"):
        RowParams([p, p.replace(robots=3)])
    with pytest.raises(ParameterError, match='only these parameters can be swept'):
        sweep.parse(['wheel_max=1,2'], p)
    assert sweep.parse(['sensing_radius=10, inf'], p) == {'sensing_radius': ['10', 'inf']}
    assert math.isinf(sweep.grid(p, {'sensing_radius': ['inf']})[0].sensing_radius)


def test_sim_sweep_prints_one_line_per_set_and_writes_json(tmp_path):
    out = tmp_path / 'sweep.json'
    r = subprocess.run([sys.executable, '-m', 'swarm_polar', 'sim', '--behaviour', 'rendezvous',
                        '--robots', '6', '--iterations', '200', '--seeds', '3',
                        '--sweep', 'k1=0.05,0.5', '--sweep', 'd_lim=5,40', '--json', str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert '4 sets x 3 seeds' in lines[0] and lines[1].split()[:2] == ['k1', 'd_lim']
    assert [ln.split()[:2] for ln in lines[2:6]] == [['0.05', '5.0'], ['0.05', '40.0'],
                                                      ['0.5', '5.0'], ['0.5', '40.0']]
    doc = json.loads(out.read_text())
    assert doc['sweep'] == ['k1', 'd_lim'] and len(doc['sets']) == 4
    assert [s['parameters']['k1'] for s in doc['sets']] == [0.05, 0.05, 0.5, 0.5]
    bad = subprocess.run([sys.executable, '-m', 'swarm_polar', 'sim', '--sweep', 'robots=3,4'],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count('\n') == 1
    assert 'only these parameters can be swept' in bad.stderr


def test_a_retired_row_is_the_run_alone_up_to_its_last_step():
    from swarm_polar.sim.batch import RETIRE_EVERY, run_rows
    base = SwarmParams(behaviour='rendezvous', robots=12, iterations=900)
    sets = sweep.grid(base, {'k1': ['0.05', '0.5', '3']})
    rows, row_seeds = sweep.rows_of(sets, [0, 1])
    retired, engine, *_ = run_rows(rows, row_seeds, retire=True)
    kept, *_ = run_rows(rows, row_seeds)
    assert len(engine.seeds) < len(row_seeds)        # some rows did leave the batch early
    for k, (early, full) in enumerate(zip(retired, kept, strict=True)):
        assert json.dumps(early['timing']) == json.dumps(full['timing'])
        time = early['timing']['rendezvous_time']
        step = early['steps']
        assert step == base.iterations or (step % RETIRE_EVERY == 0
                                           and time <= step * base.t_s)
        alone = BatchEngine(sets[k // 2], seeds=[row_seeds[k]])
        alone.run(iterations=step)
        assert np.array_equal(alone.poses[0], early['final_postures'])
