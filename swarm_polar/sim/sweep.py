# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Parameter sweeps as one batch: `swarm-polar sim --sweep k1=0.2,0.5 --sweep k2=1,3`.

The grid of every combination of the swept values (k1 = 0.2 with k2 = 1, then k2 = 3, ...)
runs over the seeds as one vectorised batch of B = sets x seeds rows (sim/rows.py), and each
set is summarised as a run of its own would be.
"""

import itertools
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from swarm_polar.core.errors import ParameterError
from swarm_polar.core.params import parse_assignment
from swarm_polar.sim import results
from swarm_polar.sim.batch import run_rows
from swarm_polar.sim.rows import RowParams, per_row_names

if TYPE_CHECKING:   # only for annotations
    from swarm_polar.core.params import SwarmParams


def parse(texts: Sequence[str], params: 'SwarmParams') -> dict[str, list[str]]:
    """{name: [value strings]} of `name=v1,v2,...` options; only per-row parameters."""
    allowed = per_row_names(params)
    out = {}
    for text in texts:
        name, values = parse_assignment(text, '--sweep')
        if name not in allowed:
            msg = f'--sweep {name}: only these parameters can be swept: {", ".join(allowed)}'
            raise ParameterError(msg)
        if name in out:
            msg = f'--sweep {name} is given twice'
            raise ParameterError(msg)
        out[name] = [v.strip() for v in values.split(',') if v.strip()]
        if not out[name]:
            msg = f'--sweep {name}= needs at least one value'
            raise ParameterError(msg)
    return out


def grid(params: 'SwarmParams', sweep: dict[str, list]) -> list['SwarmParams']:
    """Every combination of the swept values (the last name varies fastest), validated."""
    names = list(sweep)
    return [params.replace(**dict(zip(names, combo, strict=True)))
            for combo in itertools.product(*(sweep[n] for n in names))]


def rows_of(sets: Sequence['SwarmParams'], seeds: Sequence[int]) -> tuple[RowParams, list[int]]:
    """The rows of sets x seeds: (RowParams, seed of each row), set-major."""
    rows = [p for p in sets for _ in seeds]
    return RowParams(rows), [int(s) for _ in sets for s in seeds]


def run_sweep(sets: Sequence['SwarmParams'], seeds: Sequence[int],
              progress: Callable | None = None, retire: bool = False) -> list[dict]:
    """
    Run every parameter set over the seeds in one batch; one summary document per set.

    :param retire: end each row once its run is over (run_rows)
    """
    rows, row_seeds = rows_of(sets, seeds)
    runs, *_, wall = run_rows(rows, row_seeds, progress=progress, retire=retire)
    s = len(seeds)
    return [results.summarise('batch', p, runs[k * s:(k + 1) * s], wall_seconds=wall)
            for k, p in enumerate(sets)]
