# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Describe the machine a run ran on (printed with benchmark figures and in paper reports), and
the hypervisor's steal over a stretch of time (benchmarks print it next to their figures);
`recorded` keeps what a benchmark printed, with both, in benchmarks/results/ (the figures of
docs/PERFORMANCE.md come from there).
"""

import contextlib
import datetime
import io
import json
import os
import platform
import re
import sys
from collections.abc import Callable

import numpy as np


def describe():
    """One line: CPU model, cores, memory, Python and numpy versions."""
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    mem = ''
    try:
        with open('/proc/meminfo') as f:
            kb = int(f.readline().split()[1])
        mem = f', {kb / 2**20:.0f} GiB'
    except (OSError, ValueError, IndexError):
        pass
    return (f'machine: {cpu}, {os.cpu_count()} cores{mem}, Python {platform.python_version()},'
            f' numpy {np.__version__} ({simd()})')


def simd() -> str:
    """The SIMD targets numpy dispatches to here: its functions' bits depend on them."""
    from numpy._core import _multiarray_umath as umath
    found = [t for t in umath.__cpu_dispatch__ if umath.__cpu_features__.get(t)]
    return 'SIMD: ' + (' '.join(found) if found else 'baseline only')


def cpu_ticks() -> list[int] | None:
    """/proc/stat's first line (user ... steal jiffies of all cores), or None off Linux."""
    try:
        with open('/proc/stat') as f:
            return [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None


def steal_percent(before: list[int] | None, after: list[int] | None) -> float:
    """Share of the machine's CPU time the hypervisor gave to other guests in between: on a
    shared VM the same run is that much slower in wall time (CPU seconds are not)."""
    if before is None or after is None:
        return float('nan')
    d = [b - a for a, b in zip(before, after, strict=True)]
    return 100.0 * d[7] / max(sum(d), 1)


RESULTS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                       'benchmarks', 'results')


class _Tee(io.TextIOBase):
    """Writes to a stream and keeps a copy."""

    def __init__(self, stream):
        self.stream, self.kept = stream, []

    def write(self, text):
        self.kept.append(text)
        return self.stream.write(text)

    def flush(self):
        self.stream.flush()


def results_path(argv: list[str]) -> str:
    """benchmarks/results/<script>[--<options>].json of a benchmark's command line."""
    name = os.path.splitext(os.path.basename(argv[0]))[0]
    options = re.sub(r'[^\w.=,-]+', '_', '_'.join(argv[1:])).strip('_-')
    return os.path.join(RESULTS, f'{name}{"--" + options if options else ""}.json')


def recorded(body: Callable[[], int | None], argv: list[str] | None = None) -> int:
    """Run a benchmark's body (its main), print the steal over it, and write what it printed,
    the command, the machine, the steal and the exit status to results_path (also when it
    fails: a benchmark that misses its target exits non-zero, and that is kept too)."""
    argv = sys.argv if argv is None else argv
    ticks, tee, status = cpu_ticks(), _Tee(sys.stdout), 1
    try:
        with contextlib.redirect_stdout(tee):
            status = body() or 0
        return status
    finally:
        steal = steal_percent(ticks, cpu_ticks())
        print(f'steal over the benchmark: {steal:.1f}%')
        os.makedirs(RESULTS, exist_ok=True)
        with open(results_path(argv), 'w') as stream:
            json.dump({'command': ' '.join(['.venv/bin/python', os.path.relpath(argv[0]),
                                            *argv[1:]]),
                       'date': datetime.date.today().isoformat(), 'machine': describe(),
                       'steal_percent': round(steal, 1), 'exit_status': status,
                       'lines': ''.join(tee.kept).splitlines()}, stream, indent=1)
            stream.write('\n')
