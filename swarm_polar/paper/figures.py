# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Figures of the paper reproduction (PNG, matplotlib), drawn from the tables of DIR/data only.

Each function takes the tables {name: rows} and the output directory and returns the file names
it wrote; a figure whose table is absent is skipped.
"""

import math

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402  (backend first)
import numpy as np  # noqa: E402

from swarm_polar.paper.data import column, values, where  # noqa: E402
from swarm_polar.paper import PAPER  # noqa: E402

DPI = 110
SNAPSHOT_FRACTIONS = (0.0, 0.1, 0.5, 1.0)


def _save(fig, directory, name):
    fig.tight_layout()
    fig.savefig(directory / name, dpi=DPI)
    plt.close(fig)
    return name


def _by_size(rows, key):
    sizes = [int(n) for n in values(rows, 'robots')]
    return sizes, [column(rows, key, robots=float(n)) for n in sizes]


def aggregation(tables, directory):
    """Fig. 9-14."""
    rows, robots = tables.get('aggregation'), tables.get('aggregation_robots')
    if not rows:
        return []
    out = [_fig09(rows, robots, directory), *_fig10_to_12(rows, directory)]
    if tables.get('aggregation_positions'):
        out.append(_fig13(tables['aggregation_positions'], directory))
    if tables.get('aggregation_series'):
        out.append(_fig14(tables['aggregation_series'], directory))
    return out


def _fig09(rows, robots, directory):
    """Fig. 9: average distance per robot, initial and final."""
    sizes = [int(n) for n in values(rows, 'robots')]
    pos = np.arange(len(sizes))
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for key, shift, colour in (('initial_average_distance', -0.2, 'tab:grey'),
                               ('final_average_distance', 0.2, 'tab:blue')):
        data = [column(robots, key, robots=float(n)) for n in sizes]
        box = ax.boxplot(data, positions=pos + shift, widths=0.35, patch_artist=True,
                         showfliers=False)
        for patch in box['boxes']:
            patch.set_facecolor(colour)
        ax.plot([], [], color=colour, lw=8, label=key.split('_')[0])
    ax.set_xticks(pos, [str(n) for n in sizes])
    ax.set(xlabel='robots N', ylabel='average distance of a robot [m]',
           title='Fig. 9: average distance per robot, initial and final (all robots, all seeds)')
    ax.legend()
    return _save(fig, directory, 'fig09_average_distance.png')


def _fig10_to_12(rows, directory):
    """Fig. 10-12: main aggregate, ECS and TD against N."""
    sizes = [int(n) for n in values(rows, 'robots')]
    out = []
    for name, key, label, scale in (
            ('fig10_main_aggregate.png', 'main_aggregate_fraction',
             '% of robots in the main aggregate', 100.0),
            ('fig11_ecs.png', 'ecs', 'expected cluster size ECS (T_close = 1 m)', 1.0),
            ('fig12_td.png', 'td', 'TD = -sum of pairwise distances [m]', 1.0)):
        fig, ax = plt.subplots(figsize=(9, 4))
        for group, colour in (('initial', 'tab:grey'), ('final', 'tab:blue')):
            _, data = _by_size(rows, f'{group}.{key}')
            mean = [scale * d.mean() for d in data]
            std = [scale * d.std() for d in data]
            ax.errorbar(sizes, mean, yerr=std, marker='o', capsize=3, color=colour,
                        label=f'{group} (mean ± std over seeds)')
        ax.set(xlabel='robots N', ylabel=label, title=f'Fig. {name[3:5]}: {label}')
        ax.legend()
        out.append(_save(fig, directory, name))
    return out


def _fig13(positions, directory):
    """Fig. 13: final positions, main aggregate highlighted."""
    shown = [n for n in values(positions, 'robots') if n in (10.0, 100.0)] or \
        values(positions, 'robots')[:2]
    fig, axes = plt.subplots(1, len(shown), figsize=(5.5 * len(shown), 5), squeeze=False)
    for ax, n in zip(axes[0], shown, strict=True):
        sel = where(positions, robots=n)
        x0, y0 = column(sel, 'x0'), column(sel, 'y0')
        x, y = column(sel, 'x'), column(sel, 'y')
        main = column(sel, 'main_aggregate') > 0
        ax.scatter(x0, y0, s=12, c='lightgrey', label='initial')
        ax.scatter(x[main], y[main], s=25, c='tab:blue', label='final, main aggregate')
        ax.scatter(x[~main], y[~main], s=25, c='tab:orange', label='final, others')
        ax.set(xlabel='x [m]', ylabel='y [m]', aspect='equal',
               title=f'Fig. 13: final positions, N = {int(n)} (seed {int(sel[0]["seed"])})')
        ax.legend(fontsize=8)
    return _save(fig, directory, 'fig13_final_positions.png')


def _fig14(series, directory):
    """Fig. 14: average distance over time."""
    t = column(series, 'time')
    seeds = [k for k in series[0] if k.startswith('seed_')]
    fig, ax = plt.subplots(figsize=(8, 4))
    curves = np.array([column(series, k) for k in seeds])
    for c in curves:
        ax.plot(t, c, color='tab:blue', alpha=0.25, lw=0.8)
    ax.plot(t, curves.mean(axis=0), color='tab:blue', lw=2, label='mean over seeds')
    ax.set(xlabel='time [s]', ylabel='average distance [m]',
           title=f'Fig. 14: average distance over time, N = {int(series[0]["robots"])}')
    ax.legend()
    return _save(fig, directory, 'fig14_average_distance_time.png')


def _chain(ax, frame):
    order = np.argsort(column(frame, 'rank'))
    x, y, th = column(frame, 'x')[order], column(frame, 'y')[order], column(frame, 'theta')[order]
    ax.plot(x, y, '-', color='tab:grey', lw=0.8)
    ax.quiver(x[1:], y[1:], np.cos(th[1:]), np.sin(th[1:]), color='tab:blue', scale=25,
              width=0.006)
    ax.quiver(x[:1], y[:1], np.cos(th[:1]), np.sin(th[:1]), color='tab:red', scale=25,
              width=0.008)


def flocking(tables, directory):
    """Fig. 15-19 and the feed-forward comparison."""
    paths = tables.get('flocking_paths')
    if not paths:
        return []
    out = [*_fig15_to_18(paths, directory), _fig19(paths, directory)]
    if tables.get('flocking_series'):
        out.append(_flocking_errors(tables['flocking_series'], directory))
    return out


def _fig15_to_18(paths, directory):
    """Fig. 15-18: snapshots of the chain along each path (paper law)."""
    out = []
    number = 15
    for trajectory in ('circle', 'lemniscate'):
        for n in values(paths, 'robots', trajectory=trajectory):
            sel = where(paths, trajectory=trajectory, robots=n, law='paper')
            times = values(sel, 'time')
            fig, axes = plt.subplots(1, len(SNAPSHOT_FRACTIONS), figsize=(16, 4.3))
            desired = where(sel, robot=0.0)
            for ax, f in zip(axes, SNAPSHOT_FRACTIONS, strict=True):
                t = times[min(len(times) - 1, int(round(f * (len(times) - 1))))]
                ax.plot(column(desired, 'desired_x'), column(desired, 'desired_y'), ':',
                        color='tab:green', lw=1)
                _chain(ax, where(sel, time=t))
                ax.set(aspect='equal', title=f't = {t:.0f} s', xlabel='x [m]')
            axes[0].set_ylabel('y [m]')
            fig.suptitle(f'Fig. {number}: flocking, {trajectory}, N = {int(n)} (paper law; '
                         'leader red, path dotted)')
            out.append(_save(fig, directory, f'fig{number}_flocking_{trajectory}_{int(n)}.png'))
            number += 1
    return out


def _fig19(paths, directory):
    """Fig. 19: every robot's trajectory, both laws."""
    sizes = values(paths, 'robots')
    fig, axes = plt.subplots(2, 2 * len(sizes), figsize=(5 * len(sizes) * 2, 9), squeeze=False)
    for row, law in enumerate(('paper', 'feedforward')):
        col = 0
        for trajectory in ('circle', 'lemniscate'):
            for n in sizes:
                ax = axes[row, col]
                sel = where(paths, trajectory=trajectory, robots=n, law=law)
                desired = where(sel, robot=0.0)
                ax.plot(column(desired, 'desired_x'), column(desired, 'desired_y'), ':',
                        color='k', lw=1)
                for i in values(sel, 'robot'):
                    r = where(sel, robot=i)
                    ax.plot(column(r, 'x'), column(r, 'y'), lw=0.8)
                ax.set(aspect='equal', title=f'{trajectory}, N = {int(n)}, {law} law')
                col += 1
    fig.suptitle('Fig. 19: trajectories of every robot (desired path dotted)')
    return _save(fig, directory, 'fig19_flocking_trajectories.png')


def _flocking_errors(series, directory):
    """Spacing and tracking errors over time: paper law against feed-forward."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    n = max(values(series, 'robots'))
    for col, trajectory in enumerate(('circle', 'lemniscate')):
        for law, colour in (('paper', 'tab:orange'), ('feedforward', 'tab:blue')):
            sel = where(series, trajectory=trajectory, robots=n, law=law)
            t = column(sel, 'time')
            axes[0, col].semilogy(t, column(sel, 'spacing_error'), color=colour, label=law)
            axes[1, col].semilogy(t, column(sel, 'tracking_error'), color=colour,
                                  label=law)
        axes[0, col].set(title=f'{trajectory}, N = {int(n)}',
                         ylabel='mean |spacing error| [m]')
        axes[1, col].set(xlabel='time [s]', ylabel='leader tracking error [m]')
        axes[0, col].legend()
    fig.suptitle('Flocking errors over time, mean over seeds: paper law vs feed-forward')
    return _save(fig, directory, 'flocking_errors.png')


def rendezvous(tables, directory):
    """Fig. 20 and 23, and the spread of arrival times."""
    out = []
    rows = tables.get('rendezvous')
    if not rows:
        return out
    sizes, times = _by_size(rows, 'timing.rendezvous_time')
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.errorbar(sizes, [np.nanmean(t) if np.isfinite(t).any() else np.nan for t in times],
                yerr=[np.nanstd(t) if np.isfinite(t).any() else 0 for t in times],
                marker='o', capsize=3, label='swarm_polar (mean ± std over seeds)')
    ax.plot([10, 100], [PAPER['rendezvous_time_n10'], PAPER['rendezvous_time_n100']], 's',
            color='tab:red', ms=9, label='paper')
    ax.set(xlabel='robots N', ylabel='rendezvous time [s]',
           title='Fig. 20: time until every robot is inside the 5 m zone')
    ax.legend()
    out.append(_save(fig, directory, 'fig20_rendezvous_time.png'))

    series = tables.get('rendezvous_series')
    if series:
        fig, ax = plt.subplots(figsize=(9, 4.5))
        t = column(series, 'time')
        for key in [k for k in series[0] if k.startswith('robot_')]:
            ax.plot(t, column(series, key), lw=0.6, alpha=0.7)
        radius = 5.0
        ax.axhline(radius, color='k', ls='--', label='zone radius 5 m')
        ax.set(xlabel='time [s]', ylabel='distance to the rendezvous point [m]',
               title=f'Fig. 23: distance to the point, N = {int(series[0]["robots"])} '
                     f'(seed {int(series[0]["seed"])})')
        ax.legend()
        out.append(_save(fig, directory, 'fig23_rendezvous_distance.png'))

    fig, ax = plt.subplots(figsize=(9, 4))
    for key, colour in (('timing.first_arrival', 'tab:green'),
                        ('timing.last_arrival', 'tab:red'),
                        ('timing.arrival_spread', 'tab:blue')):
        _, data = _by_size(rows, key)
        ax.plot(sizes, [np.nanmean(d) if np.isfinite(d).any() else np.nan for d in data],
                marker='o', color=colour, label=key.split('.')[1].replace('_', ' '))
    ax.set(xlabel='robots N', ylabel='time [s]',
           title='Arrival at the zone: first, last, spread (mean over seeds)')
    ax.legend()
    out.append(_save(fig, directory, 'rendezvous_arrival_spread.png'))
    return out


def sensitivity(tables, directory):
    """Each parameter's effect on aggregation and rendezvous."""
    rows = tables.get('sensitivity')
    if not rows:
        return []
    names = values(rows, 'parameter')
    fig, axes = plt.subplots(2, len(names), figsize=(3.6 * len(names), 7), squeeze=False)
    for col, name in enumerate(names):
        for behaviour, key, row, label in (
                ('aggregation', 'td_removed', 0, 'TD removed [fraction]'),
                ('rendezvous', 'rendezvous_time', 1, 'rendezvous time [s]')):
            sel = where(rows, parameter=name, behaviour=behaviour)
            ax = axes[row, col]
            for n in values(sel, 'robots'):
                vals = values(sel, 'value', robots=n)
                xs = [v if math.isfinite(v) else 2 * max(u for u in vals if math.isfinite(u))
                      for v in vals]
                ys = [np.nanmean(column(sel, key, robots=n, value=v))
                      if np.isfinite(column(sel, key, robots=n, value=v)).any() else np.nan
                      for v in vals]
                ax.plot(xs, ys, marker='o', label=f'N = {int(n)}')
            ax.set(xlabel=name + (' (rightmost: inf)' if name == 'sensing_radius' else ''),
                   ylabel=label)
            if sel:
                ax.legend(fontsize=8)
    fig.suptitle('Sensitivity (one parameter at a time, others at their defaults)')
    return [_save(fig, directory, 'sensitivity.png')]


def robustness(tables, directory):
    """Metrics against failures, noise and dropout."""
    rows = tables.get('robustness')
    if not rows:
        return []
    kinds = values(rows, 'kind')
    fig, axes = plt.subplots(1, len(kinds), figsize=(4 * len(kinds), 4), squeeze=False)
    for ax, kind in zip(axes[0], kinds, strict=True):
        for behaviour, key, colour in (
                ('aggregation', 'largest_cluster_fraction', 'tab:blue'),
                ('aggregation', 'td_removed', 'tab:cyan'),
                ('rendezvous', 'in_zone_fraction', 'tab:red')):
            sel = where(rows, kind=kind, behaviour=behaviour)
            levels = values(sel, 'level')
            ax.plot(levels, [column(sel, key, level=v).mean() for v in levels], marker='o',
                    color=colour, label=f'{behaviour}: {key}')
        ax.set(xlabel=kind + (' (fraction of N)' if kind == 'failures' else ''),
               ylabel='fraction of survivors', ylim=(0, 1.05))
        ax.legend(fontsize=7)
    fig.suptitle(f'Robustness, N = {int(rows[0]["robots"])} (mean over seeds)')
    return [_save(fig, directory, 'robustness.png')]


def scalability(tables, directory):
    """Cost per robot-step against N."""
    rows = tables.get('scalability')
    if not rows:
        return []
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for behaviour in values(rows, 'behaviour'):
        sel = where(rows, behaviour=behaviour)
        axes[0].loglog(column(sel, 'robots'), column(sel, 'us_per_robot_step'), marker='o',
                       label=behaviour)
        axes[1].semilogx(column(sel, 'robots'), column(sel, 'largest_cluster_fraction'),
                         marker='o', label=behaviour)
    axes[0].set(xlabel='robots N', ylabel='µs per robot-step (batch engine, one seed)')
    axes[1].set(xlabel='robots N', ylabel='largest cluster / N at the end')
    for ax in axes:
        ax.legend()
    fig.suptitle("Scalability at the paper's density (workspace grows with N)")
    return [_save(fig, directory, 'scalability.png')]


def ros(tables, directory):
    """The ROS-swarm subset: recomputed from MCAP, batch engine overlaid."""
    series, positions = tables.get('ros_series'), tables.get('ros_positions')
    if not series:
        return []
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    seed = series[0]['seed']
    agg = where(series, behaviour='aggregation', seed=seed)
    rdv = where(series, behaviour='rendezvous', seed=seed)
    for sel, ax, key, title in ((agg, axes[0], 'average_distance',
                                 'aggregation: average distance (Fig. 14)'),
                                (rdv, axes[2], 'distance_to_point',
                                 'rendezvous: distance to the point (Fig. 23)')):
        if not sel:
            continue
        t = column(sel, 'time')
        if key == 'distance_to_point':
            for k in [k for k in sel[0] if k.startswith('robot_')]:
                ax.plot(t, column(sel, k), lw=0.7)
            ax.axhline(5.0, color='k', ls='--', label='zone radius')
        ax.plot(t, column(sel, f'ros.{key}'), color='tab:blue', lw=2.5, label='ROS swarm mean')
        ax.plot(t, column(sel, f'batch.{key}'), color='tab:orange', lw=1.2, ls='--',
                label='batch engine mean')
        ax.set(xlabel='time [s]', ylabel='[m]', title=title)
        ax.legend(fontsize=8)
    if positions:
        sel = where(positions, behaviour='aggregation')
        axes[1].scatter(column(sel, 'x'), column(sel, 'y'), c=column(sel, 'cluster'),
                        cmap='tab10', s=30)
        axes[1].set(aspect='equal', xlabel='x [m]', ylabel='y [m]',
                    title='aggregation: final positions, ROS (Fig. 13a)')
    fig.suptitle(f'ROS swarm (N = 10, seed {int(seed)}), recomputed from the MCAP recordings')
    return [_save(fig, directory, 'ros_subset.png')]


BODY_MEASURES = {'aggregation': ('average_distance', 'average distance [m]'),
                 'rendezvous': ('mean_distance_to_point', 'distance to the point [m]'),
                 'flocking': ('spacing_error', 'settled spacing error [m]'),
                 'dispersion': ('min_distance', 'smallest distance [m]')}


def bodies(tables, directory):
    """Each behaviour's own measure and the collisions, points / bodies / avoidance, vs N."""
    rows = tables.get('bodies')
    if not rows:
        return []
    kinds = values(rows, 'behaviour')
    fig, axes = plt.subplots(2, len(kinds), figsize=(4 * len(kinds), 7), squeeze=False)
    for col, behaviour in enumerate(kinds):
        key, label = BODY_MEASURES[behaviour]
        for variant in values(rows, 'variant', behaviour=behaviour):
            sizes = values(rows, 'robots', behaviour=behaviour, variant=variant)
            for row, (what, ylabel) in enumerate(((key, label), (
                    'collisions_per_robot_minute', 'collisions per robot-minute'))):
                mean = [np.nanmean(column(rows, what, behaviour=behaviour, robots=n,
                                          variant=variant)) for n in sizes]
                axes[row, col].plot(sizes, mean, marker='o', label=variant)
                axes[row, col].set(xlabel='robots N', ylabel=ylabel)
        axes[0, col].set_title(behaviour)
        axes[0, col].legend(fontsize=8)
    fig.suptitle('Bodies (radius 0.06 m) and collision avoidance against point robots')
    return [_save(fig, directory, 'bodies.png')]


def _pareto(x, y):
    """Indices of the points no other point beats in both x and y (the lower the better)."""
    order = np.lexsort((y, x))
    front, best = [], np.inf
    for k in order:
        if y[k] < best:
            front.append(k)
            best = y[k]
    return front


def calibration(tables, directory):
    """The calibration: history, importances, rendezvous time against spread, the scans."""
    trials = tables.get('calibration_trials')
    if not trials:
        return []
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    loss = column(trials, 'total_loss')
    axes[0, 0].plot(loss, '.', color='0.6', label='trial')
    axes[0, 0].plot(np.minimum.accumulate(loss), color='C3', label='best so far')
    axes[0, 0].set(xlabel='trial', ylabel='total loss (sum of the objectives)', yscale='log',
                   title='optimisation history')
    axes[0, 0].legend()
    imp = tables.get('calibration_importance') or []
    axes[0, 1].barh([r['parameter'] for r in imp], [r['importance'] for r in imp])
    axes[0, 1].set(xlabel='importance for the total loss', title='parameter importances')
    for n, colour in ((10, 'C0'), (100, 'C1')):
        t = column(trials, f'measured.rendezvous_time_n{n}')
        r = column(trials, f'measured.spread_ratio_n{n}')
        axes[1, 0].plot(t, r, '.', color=colour, alpha=0.3)
        front = _pareto(t, r)
        axes[1, 0].plot(t[front], r[front], '-o', color=colour, label=f'N = {n}: Pareto front')
    for target, colour in ((403.9, 'C0'), (256.3, 'C1')):
        axes[1, 0].plot([target], [0.0], '*', ms=16, color=colour, mec='k')
    axes[1, 0].set(xlabel='rendezvous time [s]', ylabel='arrival spread / rendezvous time',
                   title='rendezvous time against arrival spread (stars: the paper)')
    axes[1, 0].legend()
    scan = tables.get('calibration_scan') or []
    for name in values(scan, 'parameter'):
        rows = [r for r in where(scan, parameter=name) if np.isfinite(r['value'])]
        best = [r['value'] for r in rows if r['at_best'] in (True, 'True')][0]
        rows.sort(key=lambda r: r['value'])
        axes[1, 1].plot([r['value'] / best for r in rows], [r['total_loss'] for r in rows],
                        marker='.', label=name)
    axes[1, 1].set(xscale='log', xlabel='value / best value', ylabel='total loss',
                   title='the loss along each parameter through the optimum')
    axes[1, 1].legend(fontsize=8)
    fig.suptitle('Which unreported parameters reproduce the paper')
    return [_save(fig, directory, 'calibration.png')]


ALL = (aggregation, flocking, rendezvous, sensitivity, robustness, scalability, ros, bodies,
       calibration)


def draw_all(tables, directory):
    """Every figure; returns the file names written."""
    directory.mkdir(parents=True, exist_ok=True)
    out = []
    for draw in ALL:
        out += draw(tables, directory)
    return out
