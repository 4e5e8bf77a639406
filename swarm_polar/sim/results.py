# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Run summaries: the JSON both engines write (`--json`), so their runs compare directly.

{
  "engine": "batch" | "ros",
  "parameters": {...SwarmParams...},
  "seeds": [...],
  "runs": [ {"seed": s, "steps": steps run,
             "initial": {metrics}, "final": {metrics}, "timing": {...},
             "landmarks": [[x, y], ...], "final_postures": [[x, y, theta], ...],
             "failed": [robot indices]} ],
  "summary": {"final.average_distance": {"mean": m, "std": s, "min": a, "max": b}, ...}
}
"""

from typing import TYPE_CHECKING
import json
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from swarm_polar import __version__
from swarm_polar.core import run_metrics
from swarm_polar.core.timebase import step_time

if TYPE_CHECKING:   # only for annotations
    from swarm_polar.core.params import SwarmParams


def run_record(params: 'SwarmParams', seed: int, initial: np.ndarray, final: ArrayLike,
               landmarks: ArrayLike, timing: dict | None = None, failed: Sequence[int] = (),
               ranks: ArrayLike | None = None, steps: int | None = None) -> dict:
    """
    Summary of one swarm's run from its initial and final (N, 3) postures.

    :param landmarks: (L, 2) the beacons the run used [m]
    :param steps: steps run (default params.iterations), for time-dependent final metrics
    """
    first = np.asarray(initial, dtype=float)[:, :2]
    last = np.asarray(final, dtype=float)[:, :2]
    landmarks = np.asarray(landmarks, dtype=float).reshape(-1, 2)
    steps = params.iterations if steps is None else int(steps)
    end = step_time(steps, params.t_s)
    record = {
        'seed': int(seed),
        'steps': steps,
        'initial': run_metrics.snapshot(params, landmarks, 0.0, first, first),
        'final': run_metrics.snapshot(params, landmarks, end, last, first),
        'timing': dict(timing or {}),
        'landmarks': landmarks.tolist(),
        'final_postures': np.asarray(final, dtype=float).tolist(),
        'failed': sorted(int(i) for i in failed),
    }
    if ranks is not None:
        record['ranks'] = [int(r) for r in ranks]
    return record


def flatten(record: dict) -> dict[str, float]:
    """'initial.x' / 'final.x' / 'timing.x' numbers of a run record."""
    out = {}
    for group in ('initial', 'final', 'timing'):
        for key, value in record.get(group, {}).items():
            if isinstance(value, (int, float)):
                out[f'{group}.{key}'] = float(value)
    return out


def _stats(values):
    arr = np.asarray(values, dtype=float)
    ok = arr[np.isfinite(arr)]
    if not len(ok):
        return {'mean': math.nan, 'std': math.nan, 'min': math.nan, 'max': math.nan,
                'count': 0}
    return {'mean': float(ok.mean()), 'std': float(ok.std()), 'min': float(ok.min()),
            'max': float(ok.max()), 'count': int(len(ok))}


def summarise(engine_name: str, params: 'SwarmParams', runs: list[dict],
              wall_seconds: float | None = None) -> dict:
    """The whole JSON document of a run over one or more seeds."""
    flat = [flatten(r) for r in runs]
    keys = sorted({k for f in flat for k in f})
    doc = {
        'engine': engine_name,
        'version': __version__,
        'parameters': params.as_dict(),
        'seeds': [r['seed'] for r in runs],
        'runs': runs,
        'summary': {k: _stats([f.get(k, math.nan) for f in flat]) for k in keys},
    }
    if wall_seconds is not None:
        doc['wall_seconds'] = float(wall_seconds)
    return doc


def _clean(value):
    """JSON has no NaN/inf: NaN becomes null, +-inf the strings 'inf'/'-inf' (params accept)."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, float) and math.isinf(value):
        return 'inf' if value > 0 else '-inf'
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def write_json(path: str, doc: dict) -> None:
    """Write a summary document (NaN as null, inf as 'inf')."""
    with open(path, 'w') as stream:
        json.dump(_clean(doc), stream, indent=1)
        stream.write('\n')


def table(doc: dict) -> str:
    """Human-readable table of initial/final metrics (mean and spread over seeds)."""
    summary = doc['summary']
    names = sorted({k.split('.', 1)[1] for k in summary if k.startswith(('initial.', 'final.'))})
    lines = [f"{doc['engine']} engine: {doc['parameters']['behaviour']}, "
             f"N = {doc['parameters']['robots']}, seeds = {len(doc['seeds'])}",
             f"{'metric':<26}{'initial':>22}{'final':>22}"]

    def cell(key):
        s = summary.get(key)
        if s is None or s['count'] == 0:
            return f"{'-':>22}"
        if s['count'] == 1:
            return f"{s['mean']:>22.4g}"
        return f"{s['mean']:>12.4g} ± {s['std']:<7.3g}"

    for name in names:
        lines.append(f'{name:<26}{cell("initial." + name)}{cell("final." + name)}')
    timing = sorted(k for k in summary if k.startswith('timing.'))
    for key in timing:
        lines.append(f'{key[7:]:<26}{"":>22}{cell(key)}')
    return '\n'.join(lines)


def _mean_cell(doc, key):
    s = doc['summary'].get(key)
    return '-' if s is None or s['count'] == 0 else f"{s['mean']:.4g}"


def sweep_table(docs: list[dict], swept: list[str]) -> str:
    """One line per parameter set: the swept values, then each final metric's and timing's
    mean over the seeds."""
    keys = sorted({k for d in docs for k in d['summary'] if k.startswith(('final.', 'timing.'))})
    header = swept + [k.split('.', 1)[1] for k in keys]
    rows = [[str(d['parameters'][n]) for n in swept] + [_mean_cell(d, k) for k in keys]
            for d in docs]
    width = [max(len(h), *(len(r[c]) for r in rows)) for c, h in enumerate(header)]
    p = docs[0]['parameters']
    lines = [f"batch engine sweep: {p['behaviour']}, N = {p['robots']}, "
             f"{len(docs)} sets x {len(docs[0]['seeds'])} seeds (means over the seeds)",
             '  '.join(h.rjust(w) for h, w in zip(header, width, strict=True))]
    lines += ['  '.join(c.rjust(w) for c, w in zip(r, width, strict=True)) for r in rows]
    return '\n'.join(lines)
