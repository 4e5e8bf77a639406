# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
REPORT.md of a paper reproduction, written from the tables of DIR/data only.

Cells are 'mean ± std' over seeds (swarm_polar.paper.data.cell); '(k/S)' after a cell says only
k of S seeds had a value (e.g. rendezvoused within the run), 'never' that none had.
"""

import math

import numpy as np

from swarm_polar.paper import calibration_report
from swarm_polar.paper.data import cell, column, stats, values, where
from swarm_polar.paper import PAPER


def _table(header, rows):
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    lines += ['| ' + ' | '.join(str(c) for c in row) + ' |' for row in rows]
    return '\n'.join(lines) + '\n'


def _images(*names):
    """Markdown image links to DIR/figures/<name>, one a line."""
    return ''.join(f'![](figures/{n})\n' for n in names)


def _fmt(x, digits=4):
    return 'n/a' if x is None or (isinstance(x, float) and math.isnan(x)) else f'{x:.{digits}g}'


def _value_text(v):
    return 'inf' if math.isinf(v) else f'{v:g}'


def comparison(tables):
    """Rows (quantity, paper, ours, verdict) against what the paper reports."""
    agg, rdv = tables.get('aggregation', []), tables.get('rendezvous', [])
    rows = []
    ecs0 = column(agg, 'initial.ecs')
    if len(ecs0):
        m = stats(ecs0)[0]
        rows.append(('ECS at the start, every N', _fmt(PAPER['ecs_initial']), cell(ecs0),
                     'same' if abs(m - 1.0) < 0.1 else 'differs'))
    main10 = column(agg, 'final.main_aggregate_fraction', robots=10.0) * 10
    if len(main10):
        m = stats(main10)[0]
        rows.append(('aggregation, N = 10: robots in the main aggregate',
                     _fmt(PAPER['aggregation_main_aggregate_robots_n10']), cell(main10),
                     'same' if abs(m - 7.0) <= 1.0 else 'differs'))
        rows.append(('aggregation, N = 10: largest cluster (T_close = 1 m)', 'not given',
                     cell(column(agg, 'final.largest_cluster', robots=10.0)), ''))
    for n in (10, 100):
        t = column(rdv, 'timing.rendezvous_time', robots=float(n))
        if not len(t):
            rows.append((f'rendezvous time, N = {n} [s]', _fmt(PAPER[f'rendezvous_time_n{n}']),
                         'not run', ''))
            continue
        m = stats(t)[0]
        ref = PAPER[f'rendezvous_time_n{n}']
        verdict = 'never rendezvoused' if math.isnan(m) else f'{100 * (m - ref) / ref:+.0f}%'
        rows.append((f'rendezvous time, N = {n} [s]', _fmt(ref), cell(t), verdict))
        spread = column(rdv, 'timing.arrival_spread', robots=float(n))
        first = column(rdv, 'timing.first_arrival', robots=float(n))
        rows.append((f'rendezvous, N = {n}: spread of arrival times [s]',
                     '"practically simultaneous"', cell(spread),
                     'not simultaneous' if stats(spread)[0] > 0.1 * stats(first)[0]
                     else 'simultaneous'))
    return rows


def _aggregation_section(tables):
    rows = tables.get('aggregation')
    if not rows:
        return ''
    out = ['## Aggregation (Fig. 9-14)\n',
           "Per N: mean ± std over seeds of the swarm's average distance [m], the % of robots "
           'in the main aggregate, ECS (T_close = 1 m), TD [m] and the largest cluster, before '
           'and after the run.\n']
    body = []
    for n in values(rows, 'robots'):
        body.append([int(n)] + [cell(column(rows, k, robots=n), scale=s) for k, s in (
            ('initial.average_distance', 1), ('final.average_distance', 1),
            ('final.main_aggregate_fraction', 100), ('initial.ecs', 1), ('final.ecs', 1),
            ('initial.td', 1), ('final.td', 1), ('final.largest_cluster', 1))])
    out.append(_table(['N', 'avg distance initial', 'avg distance final', 'main aggregate %',
                       'ECS initial', 'ECS final', 'TD initial', 'TD final',
                       'largest cluster'], body))
    out.append(_images('fig09_average_distance.png', 'fig10_main_aggregate.png',
                       'fig11_ecs.png', 'fig12_td.png', 'fig13_final_positions.png',
                       'fig14_average_distance_time.png'))
    return '\n'.join(out)


def _flocking_section(tables):
    rows = tables.get('flocking')
    if not rows:
        return ''
    out = ['## Flocking (Fig. 15-19) and flocking with feed-forward\n',
           'Spacing error = mean over followers of |dist(rank i, rank i-1) - l| [m]; tracking '
           'error = distance of the leader to the desired point [m]. "Settled" = mean over the '
           'second half of the run. The paper law regulates to a moving anchor and lags it by '
           'about speed / k1 = 1.26 m; the feed-forward law (parameter `feedforward`, not in '
           'the paper) aims at anchor + velocity / k1, with the velocity from the '
           "predecessor's broadcast.\n"]
    body = []
    for trajectory in values(rows, 'trajectory'):
        for n in values(rows, 'robots', trajectory=trajectory):
            for law in values(rows, 'law', trajectory=trajectory, robots=n):
                m = {'trajectory': trajectory, 'robots': n, 'law': law}
                body.append([trajectory, int(n), law] + [
                    cell(column(rows, f'timing.{k}', **m)) for k in (
                        'spacing_error_settled', 'spacing_error_max_settled',
                        'tracking_error_settled', 'spacing_error_final')])
    out.append(_table(['path', 'N', 'law', 'spacing settled', 'spacing max settled',
                       'tracking settled', 'spacing final'], body))
    paper = column(rows, 'timing.spacing_error_settled', law='paper')
    ff = column(rows, 'timing.spacing_error_settled', law='feedforward')
    if len(paper) and len(ff):
        out.append(f'Feed-forward divides the settled spacing error by '
                   f"{stats(paper)[0] / stats(ff)[0]:.3g} and the leader's tracking error by "
                   f'{stats(column(rows, "timing.tracking_error_settled", law="paper"))[0] / stats(column(rows, "timing.tracking_error_settled", law="feedforward"))[0]:.3g}'  # noqa: E501
                   ' (mean over every path, N and seed).\n')
    names = [f'fig{15 + k}_flocking_{t}_{int(n)}.png' for k, (t, n) in enumerate(
        (t, n) for t in ('circle', 'lemniscate')
        for n in values(rows, 'robots', trajectory=t))]
    out.append(_images(*names, 'fig19_flocking_trajectories.png', 'flocking_errors.png'))
    return '\n'.join(out)


def _rendezvous_section(tables):
    rows = tables.get('rendezvous')
    if not rows:
        return ''
    out = ['## Rendezvous (Fig. 20-23)\n',
           'Rendezvous time = first time every robot is inside the 5 m zone [s]; first / last '
           'arrival = first time the first / the last robot entered it; spread = last - first '
           'arrival (the paper\'s "practically simultaneous" arrival, quantified).\n']
    body = []
    for n in values(rows, 'robots'):
        body.append([int(n)] + [cell(column(rows, f'timing.{k}', robots=n)) for k in (
            'rendezvous_time', 'first_arrival', 'last_arrival', 'arrival_spread',
            'arrived_fraction')])
    out.append(_table(['N', 'rendezvous time', 'first arrival', 'last arrival', 'spread',
                       'arrived fraction'], body))
    out.append(_images('fig20_rendezvous_time.png', 'fig23_rendezvous_distance.png',
                       'rendezvous_arrival_spread.png'))
    return '\n'.join(out)


def _sensitivity_section(tables):
    rows = tables.get('sensitivity')
    if not rows:
        return ''
    out = ['## Sensitivity to the parameters the paper does not give\n',
           'One parameter at a time, the others at their defaults (docs/PARAMETERS.md). '
           'Aggregation: TD removed = 1 - TD_final / TD_initial, and the robots in the main '
           'aggregate; rendezvous: rendezvous time [s] and spread of arrivals [s].\n']
    sizes = values(rows, 'robots')
    header = ['parameter', 'value']
    for n in sizes:
        header += [f'agg N={int(n)} TD removed %', f'agg N={int(n)} main aggregate',
                   f'rdv N={int(n)} time', f'rdv N={int(n)} spread']
    body = []
    for name in values(rows, 'parameter'):
        for v in values(rows, 'value', parameter=name):
            line = [name, _value_text(v)]
            for n in sizes:
                agg = {'parameter': name, 'value': v, 'robots': n, 'behaviour': 'aggregation'}
                rdv = dict(agg, behaviour='rendezvous')
                if where(rows, **agg):
                    line += [cell(column(rows, 'td_removed', **agg), 3, 100),
                             cell(column(rows, 'main_aggregate_robots', **agg), 3)]
                else:
                    line += ['-', '-']
                line += [cell(column(rows, 'rendezvous_time', **rdv), 4),
                         cell(column(rows, 'arrival_spread', **rdv), 3)]
            body.append(line)
    out.append(_table(header, body))
    out.append(_closest(rows))
    out.append(_images('sensitivity.png'))
    return '\n'.join(out)


def _closest(rows):
    """Which value of each parameter comes closest to the paper's numbers."""
    lines = ['Closest to the paper (N = 10: main aggregate of 7 robots, rendezvous in '
             '403.9 s), per parameter:\n']
    for name in values(rows, 'parameter'):
        parts = []
        for behaviour, key, target in (('aggregation', 'main_aggregate_robots', 7.0),
                                       ('rendezvous', 'rendezvous_time', 403.9)):
            scored = []
            for v in values(rows, 'value', parameter=name, behaviour=behaviour):
                m = stats(column(rows, key, parameter=name, behaviour=behaviour, value=v,
                                 robots=10.0))[0]
                if not math.isnan(m):
                    scored.append((abs(m - target), v, m))
            if scored:
                _, v, m = min(scored)
                parts.append(f'{behaviour}: {name} = {_value_text(v)} ({_fmt(m)})')
        if parts:
            lines.append(f'- {name}: ' + '; '.join(parts))
    return '\n'.join(lines) + '\n'


def _robustness_section(tables):
    rows = tables.get('robustness')
    if not rows:
        return ''
    out = ['## Robustness: failed robots, noise, dropout\n',
           f'N = {int(rows[0]["robots"])}. Failures: that fraction of the robots stops at a '
           'tenth of the run, before the swarm has gathered (the same robots for every seed); '
           'the metrics are over the survivors. '
           'Noise: Gaussian range [m] / bearing [rad] noise, dropout: probability that a '
           'reading is lost, all through the run.\n']
    body = []
    for behaviour in values(rows, 'behaviour'):
        for kind in values(rows, 'kind', behaviour=behaviour):
            for level in values(rows, 'level', behaviour=behaviour, kind=kind):
                m = {'behaviour': behaviour, 'kind': kind, 'level': level}
                line = [behaviour, kind, _value_text(level),
                        cell(column(rows, 'survivors', **m), 3),
                        cell(column(rows, 'td_removed', **m), 3, 100),
                        cell(column(rows, 'largest_cluster_fraction', **m), 3, 100)]
                if behaviour == 'rendezvous':
                    line += [cell(column(rows, 'in_zone_fraction', **m), 3, 100),
                             cell(column(rows, 'rendezvous_time', **m), 4)]
                else:
                    line += ['-', '-']
                body.append(line)
    out.append(_table(['behaviour', 'perturbation', 'level', 'survivors', 'TD removed %',
                       'largest cluster %', 'in zone %', 'rendezvous time'], body))
    out.append(_images('robustness.png'))
    return '\n'.join(out)


def _scalability_section(tables):
    rows = tables.get('scalability')
    if not rows:
        return ''
    out = ['## Scalability: N = 100 ... 10,000\n',
           "Batch engine, one seed, sensing radius 20 m, at the paper's density (100 robots "
           'in 80 x 80 m: the workspace side grows as 80 sqrt(N / 100)). A run stops at its '
           'planned steps or at the wall-time budget, whichever comes first; the metrics are '
           'those at the last step run; the cost is timed from the second step (the first loads '
           'the compiled kernels).\n']
    body = []
    for r in rows:
        extra = (f'{100 * r["in_zone_fraction"]:.3g}% in zone' if r['behaviour'] == 'rendezvous'
                 else f'{int(r["leaders"])} local leaders' if r['behaviour'] == 'flocking'
                 else '')
        body.append([r['behaviour'], int(r['robots']), f'{r["workspace"]:.0f}',
                     f'{int(r["steps"])}/{int(r["planned_steps"])}',
                     f'{r["us_per_step"]:.4g}', f'{r["us_per_robot_step"]:.3g}',
                     f'{100 * r["td_removed"]:.3g}', f'{100 * r["largest_cluster_fraction"]:.3g}',
                     int(r['clusters']), extra])
    out.append(_table(['behaviour', 'N', 'side [m]', 'steps run', 'µs/step',
                       'µs/robot-step', 'TD removed %', 'largest cluster %', 'clusters',
                       ''], body))
    lines = []
    for behaviour in values(rows, 'behaviour'):
        c = column(rows, 'us_per_robot_step', behaviour=behaviour)
        n = column(rows, 'robots', behaviour=behaviour)
        if len(c) > 1:
            growth = math.log(c[-1] / c[0]) / math.log(n[-1] / n[0])
            peak = int(np.argmax(c))
            lines.append(f'- {behaviour}: cost per robot-step grows as N^{growth:.2f} from '
                         f'N = {int(n[0])} to N = {int(n[-1])} ({c[0]:.3g} -> {c[-1]:.3g} µs); '
                         f'the most expensive was N = {int(n[peak])} ({c[peak]:.3g} µs)')
    out.append('\n'.join(lines) + '\n')
    out.append("Reading: a robot's work depends on the neighbours within its sensing radius, "
               'not on N, so at constant density nothing in the algorithm bounds N. What grows '
               'is the crowding once a behaviour gathers robots (rendezvous puts everyone in '
               'one 5 m zone: every robot then senses every other, and a step costs O(N^2) in '
               'any implementation that models a range-and-bearing board faithfully), and the '
               'distances to cover (the workspace grows, the speed limit does not).\n')
    out.append(_images('scalability.png'))
    return '\n'.join(out)


BODY_COLUMNS = (('collisions_per_robot_minute', 'collisions / robot-min', 3, 1.0),
                ('average_distance', 'average distance [m]', 3, 1.0),
                ('largest_cluster_fraction', 'largest cluster %', 3, 100.0),
                ('in_zone_fraction', 'in zone %', 3, 100.0),
                ('rendezvous_time', 'rendezvous time [s]', 4, 1.0),
                ('mean_distance_to_point', 'distance to the point [m]', 3, 1.0),
                ('spacing_error', 'spacing error [m]', 3, 1.0),
                ('min_distance', 'smallest distance [m]', 3, 1.0))


def _bodies_section(tables):
    rows = tables.get('bodies')
    if not rows:
        return ''
    out = ['## Bodies and collision avoidance (not in the paper)\n',
           "Each behaviour with the paper's point robots, with disc bodies of radius 0.06 m "
           '(contacts resolved by the world), and with bodies and the barrier-certificate '
           "avoidance (margin 0.05 m): the behaviours' own measures at the end of the run, "
           'and collisions (new contacts) per robot-minute. Dispersion starts crowded (20 '
           'robots in 5 x 5 m, the area scaled with N). With bodies the workspace square has '
           "walls; point robots, as in the paper, may leave it. A dash: not that behaviour's "
           'measure.\n']
    body = []
    for behaviour in values(rows, 'behaviour'):
        for n in values(rows, 'robots', behaviour=behaviour):
            for variant in values(rows, 'variant', behaviour=behaviour, robots=n):
                m = {'behaviour': behaviour, 'robots': n, 'variant': variant}
                line = [behaviour, int(n), variant]
                for key, _, digits, scale in BODY_COLUMNS:
                    x = column(rows, key, **m)
                    ours = np.isfinite(x).any() or (key, behaviour) == ('rendezvous_time',
                                                                       'rendezvous')
                    line.append(cell(x, digits, scale) if ours else '-')
                body.append(line)
    out.append(_table(['behaviour', 'N', 'robots'] + [c[1] for c in BODY_COLUMNS], body))
    out.append(_bodies_findings(rows))
    out.append(_images('bodies.png'))
    return '\n'.join(out)


BODY_OWN = {'aggregation': ('average_distance', 'average distance', 'm', 1),
            'rendezvous': ('mean_distance_to_point', 'distance to the point', 'm', 1),
            'flocking': ('spacing_error', 'spacing error', 'm', 1),
            'dispersion': ('min_distance', 'smallest distance', 'm', -1)}   # sign: worse when up


def _body_means(rows, behaviour, n):
    """{variant: {measure: mean over seeds}} of one behaviour at N = n."""
    out = {}
    for v in values(rows, 'variant', behaviour=behaviour, robots=n):
        out[v] = {k: stats(column(rows, k, behaviour=behaviour, robots=n, variant=v))[0]
                  for k, *_ in BODY_COLUMNS}
    return out


def _bodies_findings(rows):
    """What changed against point robots, at the largest N of each behaviour, in words."""
    lines = []
    for behaviour in values(rows, 'behaviour'):
        n = max(values(rows, 'robots', behaviour=behaviour))
        mean = _body_means(rows, behaviour, n)
        key, name, unit, sign = BODY_OWN[behaviour]
        points, body, safe = (mean[v][key] for v in ('points', 'bodies', 'bodies + avoidance'))
        hits = [mean[v]['collisions_per_robot_minute'] for v in ('bodies', 'bodies + avoidance')]
        cost = sign * (safe - body) / abs(body) if body else math.nan
        verdict = (f'avoidance makes its {name} {100 * cost:.0f}% worse' if cost > 0.05 else
                   f'avoidance costs it nothing measurable ({name} within 5%)')
        lines.append(f'- {behaviour}, N = {int(n)}: {_fmt(hits[0], 3)} collisions per '
                     f'robot-minute with bodies, {_fmt(hits[1], 3)} with avoidance; {name} '
                     f'{_fmt(points, 3)} {unit} as points, {_fmt(body, 3)} with bodies, '
                     f'{_fmt(safe, 3)} with avoidance: {verdict}.')
        if behaviour == 'rendezvous':
            area = n * math.pi * 0.06 ** 2
            lines.append(f'- The switching circle (eps = 0.1 m) cannot hold {int(n)} bodies: '
                         f'their discs cover {area:.2g} m^2, a disc of radius '
                         f'{math.sqrt(area / math.pi):.2g} m; they end {_fmt(body, 3)} m from '
                         f'the point on average (point robots: {_fmt(points, 3)} m).')
    return '\n'.join(lines) + '\n'


def _ros_section(tables, ros_note):
    rows = tables.get('ros_runs')
    out = ['## The ROS 2 swarm subset (N = 10, aggregation and rendezvous)\n']
    if not rows:
        out.append(ros_note + '\n')
        return '\n'.join(out)
    out.append('Each run is a lockstep ROS 2 swarm (world node, one node per robot, metrics '
               'node recording to MCAP: `spawn_swarm --with-world --record`); every number '
               'below for the ROS engine is recomputed from the MCAP file alone (ground-truth '
               "poses of every step), next to the batch engine's run of the same seed.\n")
    body = []
    for r in rows:
        body.append([r['behaviour'], int(r['seed']), r['engine'], int(r['steps']),
                     _fmt(r['final.average_distance'], 6),
                     _fmt(r['final.main_aggregate_fraction'] * 10, 3),
                     _fmt(r['final.ecs'], 4), _fmt(r['final.td'], 6),
                     _fmt(r.get('timing.rendezvous_time', math.nan), 5),
                     _fmt(r.get('timing.arrival_spread', math.nan), 5),
                     f'{r["max_position_difference"]:.3g}'])
    out.append(_table(['behaviour', 'seed', 'engine', 'steps', 'final avg distance',
                       'main aggregate', 'ECS', 'TD', 'rendezvous time', 'spread',
                       'max ROS-batch difference [m]'], body))
    worst = max(r['max_position_difference'] for r in rows)
    out.append(f'Largest difference between the ROS swarm and the batch engine over every '
               f'robot and step: {worst:.3g} m.\n')
    out.append(_images('ros_subset.png'))
    return '\n'.join(out)


def write(path, tables, header, ros_note=''):
    """Write REPORT.md from the tables; header: dict of set-up lines."""
    parts = ['# swarm_polar: reproduction of the paper\n',
             '"Control algorithms for the emergence of self-organized behaviours in swarms of '
             'differential-traction wheeled mobile robots" (IJARS, 2018), on the batch engine '
             '(and, for a subset, on the ROS 2 swarm). Every number is mean ± std over seeds '
             'and is recomputed from the CSV files in `data/`.\n',
             '## Set-up\n',
             '\n'.join(f'- {k}: {v}' for k, v in header.items()) + '\n',
             '## Comparison with the numbers the paper reports\n',
             _table(['quantity', 'paper', 'swarm_polar', 'difference'], comparison(tables)),
             _aggregation_section(tables), _flocking_section(tables),
             _rendezvous_section(tables), _sensitivity_section(tables),
             _robustness_section(tables), _scalability_section(tables),
             _ros_section(tables, ros_note), _bodies_section(tables),
             calibration_report.section(tables),
             '## Where we differ from the paper, and why\n', _differences(tables)]
    path.write_text('\n'.join(p for p in parts if p))


def _differences(tables):
    rows = comparison(tables)
    lines = []
    for quantity, paper, ours, verdict in rows:
        if verdict and verdict != 'same':
            lines.append(f'- {quantity}: paper {paper}, ours {ours} ({verdict}).')
    lines.append('- The paper shows single runs and gives no gains, sensing radius or d_lim; '
                 'ours are chosen by experiment (docs/PARAMETERS.md) and every number here is '
                 'over seeds.')
    lines.append('- The printed equations are corrected as in docs/ERRATA.md (stable sign of the '
                 'posture law, eq. 8 for the follower goal, wrapped switching angle).')
    lines.append('- Rendezvous: with the wheel limit (1.025 m/s) the farthest robot sets the '
                 'rendezvous time, and the gain K of eq. 10 (between 0 and 2) cannot slow the '
                 'near robots enough to equalise arrivals.')
    return '\n'.join(lines) + '\n'
