# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
`swarm-polar paper --out DIR`: run every experiment, then write DIR/data/*.csv, DIR/figures/*.png
and DIR/REPORT.md (figures and report are made from the CSV files as read back).
"""

import json
import pathlib
import time as wallclock

from swarm_polar import __version__
from swarm_polar.core.errors import InputError
from swarm_polar.machine import describe
from swarm_polar.paper import experiments, figures, report

STUDIES = ('aggregation', 'rendezvous', 'flocking', 'sensitivity', 'robustness', 'scalability',
           'bodies')


def prepare(out, force=False):
    """Create DIR (refusing a non-empty one that holds no earlier report unless force)."""
    out = pathlib.Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f'--out {out}: exists and is not a directory')
    if out.is_dir() and any(out.iterdir()) and not (out / 'REPORT.md').exists() and not force:
        raise InputError(f'--out {out}: directory is not empty and holds no earlier report '
                         '(use --force to write into it)')
    if not out.parent.is_dir():
        raise InputError(f'--out {out}: parent directory {out.parent} does not exist')
    for sub in ('data', 'figures'):
        (out / sub).mkdir(parents=True, exist_ok=True)
    return out


def run(out, seeds=20, quick=False, ros=False, force=False, quiet=False, studies=STUDIES):
    """Run the plan; returns (path of REPORT.md, tables as read back, figure names)."""
    out = prepare(out, force)
    plan = experiments.make_plan(seeds, quick)
    ros_runs = None
    if ros:
        from swarm_polar.paper import ros_runs
        ros_runs.check_available()
    progress = experiments.Progress(quiet)
    start = wallclock.perf_counter()
    tables = {}
    for name in studies:
        tables.update(getattr(experiments, name)(plan, progress))
        experiments.write_tables(out / 'data', tables)
    note = ('Not run: `swarm-polar paper --ros` runs it (needs ROS 2 Jazzy rclpy; '
            'about a minute per run).')
    if ros_runs is not None:
        tables.update(ros_runs.ros_subset(plan, out / 'ros', progress))
        experiments.write_tables(out / 'data', tables)
    wall = wallclock.perf_counter() - start
    progress.stage('figures and report')
    read = {name: experiments.read_table(out / 'data' / f'{name}.csv') for name in tables}
    names = figures.draw_all(read, out / 'figures')
    header = {
        'swarm_polar': __version__,
        'plan': ('quick (reduced sizes, seeds and iterations)' if quick else 'full')
        + f'; seeds {plan.seeds[0]}..{plan.seeds[-1]} ({len(plan.seeds)})',
        'aggregation and rendezvous sizes': ', '.join(str(n) for n in plan.sizes),
        'iterations': f'{plan.iterations} (flocking {plan.flock_iterations}), t_s = 0.22 s, '
                      '80 x 80 m, uniform random initial postures',
        'parameters': 'the defaults of docs/PARAMETERS.md (flocking: sensing radius inf)',
        'wall time of the experiments': f'{wall:.0f} s',
        describe().split(':', 1)[0]: describe().split(':', 1)[1].strip(),
    }
    report.write(out / 'REPORT.md', read, header, ros_note=note)
    (out / 'data' / 'plan.json').write_text(json.dumps(
        {'plan': plan.describe(), 'wall_seconds': wall, 'figures': names,
         'tables': sorted(tables)}, indent=1, default=str) + '\n')
    return out / 'REPORT.md', read, names
