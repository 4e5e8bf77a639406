# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The report's calibration study: which unreported parameters reproduce the paper.

`swarm-polar calibrate --target paper` with the plan's budget (an in-memory study), then:
- calibration_trials: every trial (parameters, measurements, losses, objectives);
- calibration_targets: the best fit, per target;
- calibration_importance: each parameter's importance for the total loss (optuna's default
  evaluator);
- calibration_scan: the loss along each parameter through the optimum, the others held;
- calibration_rerun: the report's rendezvous and aggregation measures at the fitted
  parameters next to the defaults, over the report's seeds (one batch per run: two rows sets).
"""

import math
import warnings

import numpy as np

from swarm_polar.calibrate import evaluate, outputs, study, targets
from swarm_polar.paper import targets as paper_targets
from swarm_polar.sim.sweep import run_sweep
from swarm_polar.paper.experiments import base_params

RERUN = (('rendezvous', 10), ('rendezvous', 100), ('aggregation', 10))


def calibration(plan, progress) -> dict:
    """Run the calibration and its analysis (module docstring)."""
    import optuna
    spec = paper_targets.spec()
    spec = targets.Spec(spec.targets, spec.space, plan.calib_seeds, name='paper')
    storage = optuna.storages.InMemoryStorage()
    progress.stage(f'calibration: {plan.calib_trials} trials x {spec.seeds} seeds '
                   f'({plan.calib_batch} a batch)')
    done = [0]

    def tick(s):
        done[0] = len(outputs.complete(s))
        progress.stage(f'calibration: {done[0]} / {plan.calib_trials} trials')
    study.work(spec, storage, 'paper', plan.calib_trials, plan.calib_batch, 0, tick)
    found = study.open_study(spec, storage, 'paper', 0)
    trials = outputs.complete(found)
    top = outputs.best(trials)
    best = {k: float(v) for k, v in top.user_attrs['parameters'].items()}
    with warnings.catch_warnings():
        # The default evaluator says it ranks parameters for *low* target values, in a
        # UserWarning on the user's terminal: the target here is a loss, low is what we want.
        warnings.filterwarnings('ignore', message='PedAnovaImportanceEvaluator computes',
                                category=UserWarning)
        importance = optuna.importance.get_param_importances(found, target=outputs.total)
    tables = {'calibration_trials': outputs.trial_rows(trials, spec),
              'calibration_targets': outputs.loss_rows(top, spec),
              'calibration_importance': [{'parameter': k, 'importance': v}
                                         for k, v in importance.items()]}
    progress.stage('calibration: the loss along each parameter through the optimum')
    tables['calibration_scan'] = _scan(spec, best, plan.calib_scan_points)
    tables['calibration_rerun'] = _rerun(plan, best, progress)
    return tables


def _grid(dim: targets.Dimension, points: int) -> list[float]:
    """Values across a dimension's range (log-spaced on a log scale), inf last if allowed."""
    space = np.geomspace if dim.log else np.linspace
    values = [float(v) for v in space(dim.low, dim.finite_high, points)]
    return values + ([math.inf] if math.isinf(dim.high) else [])


def _scan(spec, best, points) -> list[dict]:
    """Every dimension's grid with the others at the best values, as one generation."""
    trials, keys = [], []
    for dim in spec.space:
        for value in _grid(dim, points) + [best[dim.name]]:
            trials.append({**best, dim.name: value})
            keys.append((dim.name, value))
    rows = []
    for (name, value), measured in zip(keys, evaluate.evaluate(spec, trials), strict=True):
        loss = evaluate.losses(spec, measured)
        values = evaluate.objective_values(spec, loss)
        row = {'parameter': name, 'value': value, 'at_best': value == best[name],
               'total_loss': float(sum(values))}
        row.update({f'objective.{o}': v for o, v in zip(spec.objectives(), values,
                                                       strict=True)})
        rows.append(row)
    return rows


def _rerun(plan, best, progress) -> list[dict]:
    """Defaults and fitted parameters side by side, over the report's seeds."""
    rows = []
    for behaviour, n in RERUN:
        progress.stage(f'calibration: {behaviour} N = {n} at the fitted parameters')
        default = base_params(behaviour, n, plan.iterations)
        docs = run_sweep([default, default.replace(**best)], list(plan.seeds))
        for setting, doc in zip(('defaults', 'fitted'), docs, strict=True):
            for run in doc['runs']:
                final, timing = run['final'], run['timing']
                rows.append({'behaviour': behaviour, 'robots': n, 'setting': setting,
                             'seed': run['seed'],
                             'rendezvous_time': timing.get('rendezvous_time', math.nan),
                             'arrival_spread': timing.get('arrival_spread', math.nan),
                             'main_aggregate': final['main_aggregate_fraction'] * n,
                             'average_distance': final['average_distance'],
                             'ecs_initial': run['initial']['ecs']})
    return rows
