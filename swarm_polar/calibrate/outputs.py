# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
What a calibration writes into its directory, from the trials in its study:

- best.yaml: the best parameters as a params file (`swarm-polar sim --config best.yaml`,
  `spawn_swarm.py --params-file best.yaml`);
- trials.csv: every complete trial, its parameters, measured quantities, losses, objectives;
- losses.csv: each target, its value, the best trial's measurement and loss;
- history.png, importances.png, pareto.png: optuna's own plots of the study.

The best trial is the one with the smallest sum of the objectives (each objective is a mean
relative error, so the sum weighs them alike); the Pareto front shows what the sum hides.
"""

import csv
import math
import pathlib

import yaml

from swarm_polar.calibrate.targets import Spec


def complete(study) -> list:
    """The complete trials of a study, by number."""
    from optuna.trial import TrialState
    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)),
                  key=lambda t: t.number)


def total(trial) -> float:
    """The scalar a best trial minimises: the sum of its objectives."""
    return float(sum(trial.values))


def best(trials: list):
    """The trial with the smallest total loss (the lowest number of equal ones)."""
    return min(trials, key=lambda t: (total(t), t.number))


def _number(value) -> float:
    return float(value)      # 'inf' and 'nan' as optuna's JSON keeps them


def write_params(path: pathlib.Path, trial, spec: Spec) -> None:
    """best.yaml: the trial's parameters in the ROS 2 params-file layout."""
    values = {k: _number(v) for k, v in trial.user_attrs['parameters'].items()}
    doc = {'/**': {'ros__parameters': values}}
    head = (f'# swarm-polar calibrate: best of the study for the targets {spec.name!r} '
            f'(trial {trial.number}, total loss {total(trial):.4g})\n')
    path.write_text(head + yaml.safe_dump(doc, sort_keys=False))


def trial_rows(trials: list, spec: Spec) -> list[dict]:
    """One row per trial: number, parameters, measured quantities, losses, objectives."""
    rows = []
    for t in trials:
        row = {'trial': t.number}
        row.update({k: _number(v) for k, v in t.user_attrs['parameters'].items()})
        row.update({f'measured.{k}': _number(v) for k, v in t.user_attrs['measured'].items()})
        row.update({f'loss.{k}': v for k, v in t.user_attrs['loss'].items()})
        row.update({f'objective.{o}': v for o, v in zip(spec.objectives(), t.values,
                                                       strict=True)})
        row['total_loss'] = total(t)
        rows.append(row)
    return rows


def loss_rows(trial, spec: Spec) -> list[dict]:
    """One row per target: where it comes from, its value, the measurement, the loss."""
    measured, loss = trial.user_attrs['measured'], trial.user_attrs['loss']
    return [{'target': t.name, 'behaviour': t.behaviour, 'robots': t.robots,
             'quantity': t.quantity, 'value': t.shown(), 'measured': _number(measured[t.name]),
             'loss': loss[t.name], 'objective': t.objective or t.name, 'source': t.doc}
            for t in spec.targets]


def write_csv(path: pathlib.Path, rows: list[dict]) -> None:
    """Rows as CSV, columns in first-seen order."""
    names = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, 'w', newline='') as stream:
        writer = csv.DictWriter(stream, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)


def figures(study, directory: pathlib.Path, spec: Spec) -> list[str]:
    """optuna's history, importance and Pareto-front plots of the study, as PNG files."""
    import warnings

    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import optuna
    from optuna.visualization import matplotlib as plots
    warnings.filterwarnings('ignore', category=optuna.exceptions.ExperimentalWarning)
    written = []
    objectives = spec.objectives()

    def save(name, make):
        ax = make()
        ax.figure.set_size_inches(8, 5)
        ax.figure.tight_layout()
        ax.figure.savefig(directory / name, dpi=110)
        plt.close(ax.figure)
        written.append(name)

    save('history.png', lambda: plots.plot_optimization_history(
        study, target=total, target_name='total loss (sum of the objectives)'))
    if len(complete(study)) >= 4 and len(spec.space) > 1:
        with warnings.catch_warnings():
            # The default evaluator says, in a UserWarning on the user's terminal, that it
            # ranks parameters for low target values: the target is a loss, low is wanted.
            warnings.filterwarnings('ignore', message='PedAnovaImportanceEvaluator computes',
                                    category=UserWarning)
            save('importances.png', lambda: plots.plot_param_importances(
                study, target=total, target_name='total loss'))
    if len(objectives) >= 2:
        pair = [objectives.index(o) for o in ('rendezvous_time', 'arrival_spread')
                if o in objectives] or [0, 1]
        pair = pair if len(pair) == 2 else [0, 1]
        save('pareto.png', lambda: plots.plot_pareto_front(
            study, targets=lambda t: tuple(t.values[k] for k in pair),
            target_names=[f'{objectives[k]} loss' for k in pair]))
    return written


def write_all(study, directory: pathlib.Path, spec: Spec) -> dict:
    """Every output of the module docstring; returns the best trial's summary."""
    trials = complete(study)
    if not trials:
        return {}
    top = best(trials)
    write_params(directory / 'best.yaml', top, spec)
    write_csv(directory / 'trials.csv', trial_rows(trials, spec))
    write_csv(directory / 'losses.csv', loss_rows(top, spec))
    names = figures(study, directory, spec)
    return {'trial': top.number, 'total_loss': total(top), 'trials': len(trials),
            'parameters': top.user_attrs['parameters'], 'losses': loss_rows(top, spec),
            'figures': names}


def table(summary: dict) -> str:
    """The best trial as printed: its parameters, then each target's loss."""
    params = ', '.join(f'{k}={_fmt(_number(v))}' for k, v in summary['parameters'].items())
    lines = [f"best of {summary['trials']} trials: trial {summary['trial']}, total loss "
             f"{summary['total_loss']:.4g}", f'  {params}',
             f"  {'target':<24}{'value':>14}{'measured':>14}{'loss':>10}"]
    lines += [f"  {r['target']:<24}{r['value']:>14}{_fmt(r['measured']):>14}{r['loss']:>10.3g}"
              for r in summary['losses']]
    return '\n'.join(lines)


def _fmt(x: float) -> str:
    return 'inf' if math.isinf(x) else f'{x:.4g}'
