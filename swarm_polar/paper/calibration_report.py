# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""REPORT.md's section "Which unreported parameters reproduce the paper", from its CSV files."""

import math

import numpy as np

from swarm_polar.calibrate.targets import DEFAULT_SPACE, INF_CAP
from swarm_polar.paper.data import cell, column, values, where

CLOSE = 0.1     # a target is reproduced when the best fit is within 10% of it
SIMULTANEOUS = 0.1   # "practically simultaneous": spread below 10% of the rendezvous time


def _fmt(x, digits=4):
    return 'inf' if isinstance(x, float) and math.isinf(x) else f'{x:.{digits}g}'


def _table(header, rows):
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    lines += ['| ' + ' | '.join(str(c) for c in row) + ' |' for row in rows]
    return '\n'.join(lines) + '\n'


def section(tables: dict) -> str:
    """The whole section, or '' when the study was not run."""
    trials = tables.get('calibration_trials')
    if not trials:
        return ''
    best = min(trials, key=lambda r: (r['total_loss'], r['trial']))
    parts = ['## Which unreported parameters reproduce the paper\n',
             f"`swarm-polar calibrate --target paper`: {len(trials)} trials of optuna's TPE "
             '(multi-objective: the rendezvous time, the arrival spread and the aggregation '
             'objectives, each the mean relative error of its targets), each trial a batch of '
             'seeds 0-9 run as rows of one vectorised batch with the other trials of its '
             f"generation. Best trial: {int(best['trial'])} (smallest sum of the objectives, "
             f"{best['total_loss']:.3g}).\n",
             _space(tables, best), _targets(tables), _simultaneous(trials),
             _scan(tables), _rerun(tables), _verdict(tables, trials),
             '![](figures/calibration.png)\n']
    return '\n'.join(parts)


def _space(tables, best):
    importance = {r['parameter']: r['importance']
                  for r in tables.get('calibration_importance') or []}
    rows = []
    for name, (lo, hi, log) in DEFAULT_SPACE.items():
        span = f"[{lo:g}, {'inf' if math.isinf(hi) else f'{hi:g}'}]"
        if math.isinf(hi):
            span += f' (finite values up to {INF_CAP:g}, or inf)'
        rows.append([name, span + (' log' if log else ''), _fmt(float(best[name])),
                     _fmt(importance.get(name, math.nan), 2)])
    return 'Search space and the best fit:\n\n' + _table(
        ['parameter', 'range', 'best', 'importance'], rows)


def _targets(tables):
    rows = [[r['target'], r['source'], r['value'], _fmt(r['measured']), _fmt(r['loss'], 3),
             'yes' if r['loss'] <= CLOSE else 'no']
            for r in tables['calibration_targets']]
    return (f'The best fit per target (reproduced: within {CLOSE:.0%}; a spread ratio '
            f'target is met below {SIMULTANEOUS:g}):\n\n'
            + _table(['target', 'in the paper', 'paper value', 'best fit', 'loss',
                      'reproduced'], rows))


def _simultaneous(trials):
    lines = ['Simultaneous arrivals: the smallest arrival spread, relative to the rendezvous '
             'time, found by any trial, and by trials whose rendezvous time is within '
             f"{CLOSE:.0%} of the paper's:\n"]
    for n, paper in ((10, 403.9), (100, 256.3)):
        t = column(trials, f'measured.rendezvous_time_n{n}')
        r = column(trials, f'measured.spread_ratio_n{n}')
        # A spread ratio of 1 is a run in which some seed never rendezvoused (its time is
        # then the run's end, a lower bound): not a rendezvous near the paper's.
        near = (np.abs(t - paper) <= CLOSE * paper) & (r < 1.0)
        k = int(np.argmin(r))
        close = f'{r[near].min():.3g}' if near.any() else 'no trial came that close'
        lines.append(f'- N = {n}: smallest spread ratio {r[k]:.3g} (at rendezvous time '
                     f"{t[k]:.4g} s); near the paper's {paper} s: {close}.")
    return '\n'.join(lines) + '\n'


def _scan(tables):
    scan = tables.get('calibration_scan') or []
    rows = []
    for name in values(scan, 'parameter'):
        loss = column(scan, 'total_loss', parameter=name)
        at = [r for r in where(scan, parameter=name) if r['at_best'] in (True, 'True')][0]
        rows.append([name, _fmt(at['value']), _fmt(at['total_loss'], 3),
                     _fmt(float(loss.min()), 3), _fmt(float(loss.max()), 3)])
    return ('The total loss along each parameter through the optimum (the others held at '
            'the best fit):\n\n' + _table(['parameter', 'best', 'loss at best', 'smallest',
                                           'largest'], rows))


def _rerun(tables):
    rerun = tables.get('calibration_rerun') or []
    rows = []
    for behaviour in values(rerun, 'behaviour'):
        for n in values(rerun, 'robots', behaviour=behaviour):
            for setting in values(rerun, 'setting', behaviour=behaviour, robots=n):
                m = {'behaviour': behaviour, 'robots': n, 'setting': setting}
                if behaviour == 'rendezvous':
                    own = [cell(column(rerun, 'rendezvous_time', **m)),
                           cell(column(rerun, 'arrival_spread', **m)), '-', '-']
                else:
                    own = ['-', '-', cell(column(rerun, 'main_aggregate', **m), 3),
                           cell(column(rerun, 'average_distance', **m), 3)]
                rows.append([behaviour, int(n), setting] + own)
    return ("The report's rendezvous and aggregation measures at the defaults and at the "
            "fitted parameters, over the report's seeds:\n\n" + _table(
                ['behaviour', 'N', 'parameters', 'rendezvous time [s]', 'arrival spread [s]',
                 'main aggregate [robots]', 'average distance [m]'], rerun and rows))


def _verdict(tables, trials):
    failed = [r for r in tables['calibration_targets'] if r['loss'] > CLOSE]
    lines = ['What no setting found reproduces:\n']
    if not failed:
        lines.append('- nothing: the best fit is within 10% of every target.')
    for r in failed:
        lines.append(f"- {r['target']} ({r['source']}): paper {r['value']}, best fit "
                     f"{_fmt(r['measured'])} (loss {r['loss']:.3g}).")
    both = [t for t in trials
            if all(t[f'loss.rendezvous_time_n{n}'] <= CLOSE
                   and t[f'measured.spread_ratio_n{n}'] <= SIMULTANEOUS for n in (10, 100))]
    lines.append(f"- Rendezvous times within {CLOSE:.0%} of the paper's together with "
                 f'practically simultaneous arrivals (spread below {SIMULTANEOUS:g} of the '
                 f'time), at N = 10 and N = 100 at once: {len(both)} of {len(trials)} trials.')
    return '\n'.join(lines) + '\n'
