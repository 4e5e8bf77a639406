# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
`swarm-polar calibrate`: recovery of known parameters, shared storage, determinism, and one
line (exit 2) for every user mistake.
"""

import csv
import subprocess
import sys

import numpy as np
import pytest
import yaml

from swarm_polar.calibrate import outputs, study, targets
from swarm_polar.core.params import SwarmParams
from swarm_polar.core.params_file import read_sections
from swarm_polar.sim.batch import run_batch

TRUTH = {'k1': 0.02, 'k2': 1.0}
QUANTITIES = ('mean_distance_to_point', 'average_distance')


def _known_spec(seeds=10):
    """Targets the batch engine produced at TRUTH (rendezvous, N = 5, 300 iterations)."""
    truth = SwarmParams(behaviour='rendezvous', robots=5, iterations=300, **TRUTH)
    doc, *_ = run_batch(truth, list(range(seeds)))
    found = tuple(targets.Target(q, 'rendezvous', 5, f'final.{q}',
                                 doc['summary'][f'final.{q}']['mean'], objective='fit',
                                 iterations=300) for q in QUANTITIES)
    space = (targets.Dimension('k1', 0.002, 0.2), targets.Dimension('k2', 0.2, 5.0))
    return targets.Spec(found, space, seeds)


def _best(spec, where, name='s', seed=0):
    return outputs.best(outputs.complete(study.open_study(spec, where, name, seed)))


TWO = {'k1': 0.02, 'eps': 0.5}
APPROACH = ((60, 'final.mean_distance_to_point'), (150, 'final.mean_distance_to_point'),
            (1500, 'final.mean_distance_to_point'))


def _two_parameter_spec(seeds=2):
    """Targets the batch engine produced at TWO (rendezvous, N = 5): the mean distance to the
    point early on, which k1 (approach speed) sets, and once arrived, which eps (where a
    robot stops) sets."""
    found = []
    for iterations, quantity in APPROACH:
        truth = SwarmParams(behaviour='rendezvous', robots=5, iterations=iterations, **TWO)
        doc, *_ = run_batch(truth, list(range(seeds)))
        found.append(targets.Target(f'distance_{iterations}', 'rendezvous', 5, quantity,
                                    doc['summary'][quantity]['mean'], objective='fit',
                                    iterations=iterations))
    space = (targets.Dimension('k1', 0.002, 0.2, True), targets.Dimension('eps', 0.05, 0.95))
    return targets.Spec(tuple(found), space, seeds)


def test_two_parameters_are_recovered_and_the_study_beats_random_search():
    # The same budget (64 trials, generations of 8) with optuna's RandomSampler, over three
    # sampler seeds: the study's best is better at every seed. (One parameter over 64 trials
    # lands within 5% by chance about 75% of the time: that could not tell them apart.)
    import optuna
    spec = _two_parameter_spec()
    ours, chance = [], []
    for seed in range(3):
        storage = optuna.storages.InMemoryStorage()
        study.work(spec, storage, 'tpe', trials=64, batch=8, seed=seed)
        best = outputs.best(outputs.complete(study.open_study(spec, storage, 'tpe', seed)))
        found = best.user_attrs['parameters']
        assert found['k1'] == pytest.approx(TWO['k1'], rel=0.15), (seed, found)
        assert found['eps'] == pytest.approx(TWO['eps'], rel=0.1), (seed, found)
        rival = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=seed))
        while len(rival.trials) < 64:
            study.run_generation(rival, spec, 8)
        ours.append(outputs.total(best))
        chance.append(outputs.total(outputs.best(outputs.complete(rival))))
    assert all(a < b for a, b in zip(ours, chance, strict=True)), (ours, chance)
    assert np.median(ours) < 0.5 * np.median(chance), (ours, chance)


def test_the_truth_measures_exactly_the_targets():
    from swarm_polar.calibrate import evaluate
    spec = _known_spec(seeds=3)
    measured = evaluate.evaluate(spec, [TRUTH])[0]
    assert evaluate.losses(spec, measured) == {q: 0.0 for q in QUANTITIES}


def test_the_same_sampler_seed_gives_the_same_best_trial(tmp_path):
    spec = _known_spec(seeds=3)
    bests = []
    for k in range(2):
        where = str(tmp_path / f'{k}.journal')
        study.work(spec, where, 's', trials=20, batch=5, seed=7)
        best = _best(spec, where, seed=7)
        bests.append((best.number, best.user_attrs['parameters'], best.values))
    assert bests[0] == bests[1]


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, '-m', 'swarm_polar', 'calibrate', *args],
                          capture_output=True, text=True, cwd=cwd)


def _target_file(path, spec):
    doc = {'targets': [{'name': t.name, 'behaviour': t.behaviour, 'robots': t.robots,
                        'iterations': t.iterations, 'quantity': t.quantity, 'value': t.value,
                        'objective': t.objective} for t in spec.targets],
           'space': {'k1': {'low': 0.002, 'high': 0.2, 'log': True},
                     'sensing_radius': [5.0, '.inf']},
           'seeds': spec.seeds}
    path.write_text(yaml.safe_dump(doc))
    return path


def test_two_workers_share_one_storage_and_lose_no_trial(tmp_path):
    spec_file = _target_file(tmp_path / 'targets.yaml', _known_spec(seeds=3))
    out = tmp_path / 'out'
    first = _cli('--target', str(spec_file), '--trials', '12', '--batch', '3', '--workers', '2',
                 '--out', str(out))
    assert first.returncode == 0, first.stderr
    again = _cli('--target', str(spec_file), '--trials', '5', '--batch', '3', '--out', str(out))
    assert again.returncode == 0, again.stderr
    with open(out / 'trials.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert sorted(int(r['trial']) for r in rows) == list(range(17))   # none lost, none twice
    proposals = {(r['k1'], r['sensing_radius']) for r in rows}
    assert len(proposals) == 17                  # the workers did not propose the same trial
    assert 'inf' in {r['sensing_radius'] for r in rows}   # the unbounded range reaches inf
    # best.yaml is a params file that sim and the spawner read.
    best = read_sections(str(out / 'best.yaml'))
    assert set(best) == {'k1', 'sensing_radius'}
    sim = subprocess.run([sys.executable, '-m', 'swarm_polar', 'sim', '--config',
                          str(out / 'best.yaml'), '--behaviour', 'rendezvous', '--robots', '5',
                          '--iterations', '50'], capture_output=True, text=True)
    assert sim.returncode == 0, sim.stderr
    for name in ('losses.csv', 'history.png', 'importances.png'):
        assert (out / name).stat().st_size > 0
    assert 'best of 17 trials' in again.stdout
    assert 'Warning' not in first.stderr + again.stderr     # no library warning reaches users


@pytest.mark.parametrize('args, content, message', [
    (['--target', 'nope'], None, "cannot read target file 'nope'"),
    (['--trials', '0'], None, '0 must be >= 1'),
    (['--storage', 'sqlite:////nonexistent/dir/x.db'], None, '--storage sqlite:////nonexist'),
    (['--storage', 'postgresql://nobody@127.0.0.1:9/x'], None, 'cannot open the study'),
    ([], {'targets': [{'behaviour': 'rendezvous', 'robots': 5, 'quantity': 'spread_ratio',
                       'range': [0.5, 0.1]}]}, 'inverted or empty bounds [0.5, 0.1]'),
    ([], {'targets': [{'behaviour': 'rendezvous', 'robots': 5, 'quantity': 'spread_ratio',
                       'value': 0}], 'space': {'k1': [2.0, 0.5]}}, 'space.k1: inverted'),
    ([], {'targets': [{'behaviour': 'rendezvous', 'robots': 5, 'quantity': 'spread_ratio',
                       'value': 0}], 'space': {'robots': [2, 5]}}, 'only these parameters'),
    ([], {'targets': [{'behaviour': 'swim', 'robots': 5, 'quantity': 'spread_ratio',
                       'value': 0}]}, "'swim' is not allowed"),
    ([], {'targets': [{'behaviour': 'rendezvous', 'robots': 5, 'quantity': 'speed',
                       'value': 0}]}, "quantity 'speed' is not"),
])
def test_user_mistakes_exit_2_with_one_line(tmp_path, args, content, message):
    if content is not None:
        (tmp_path / 't.yaml').write_text(yaml.safe_dump(content))
        args = ['--target', str(tmp_path / 't.yaml'), *args]
    r = _cli(*args, '--out', str(tmp_path / 'out'))
    assert r.returncode == 2, r.stderr
    assert message in r.stderr
    assert 'Traceback' not in r.stderr
    assert r.stderr.count('\n') == 1, r.stderr   # argparse's errors too: no usage block


def test_ctrl_c_keeps_the_trials_told_so_far(tmp_path):
    import signal
    import time
    spec_file = _target_file(tmp_path / 'targets.yaml', _known_spec(seeds=3))
    out = tmp_path / 'out'
    # SIGINT as a terminal delivers it, also when the suite itself was started in the
    # background (a shell's background job inherits SIGINT ignored, and Python keeps that)
    proc = subprocess.Popen([sys.executable, '-m', 'swarm_polar', 'calibrate', '--target',
                             str(spec_file), '--trials', '100000', '--batch', '2', '--out',
                             str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    spec = targets.load(str(spec_file))
    deadline = time.monotonic() + 60
    told = 0
    while told < 4 and time.monotonic() < deadline:
        time.sleep(0.5)
        if (out / 'study.journal').exists():
            told = len(outputs.complete(study.open_study(spec, str(out / 'study.journal'),
                                                         'calibration', 0)))
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert 'the trials told so far are kept' in stderr and 'Traceback' not in stderr
    with open(out / 'trials.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) >= told >= 4
    assert f'best of {len(rows)} trials' in stdout
