# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Describe the machine a run ran on (printed with benchmark figures and in paper reports), and
the hypervisor's steal over a stretch of time (benchmarks print it next to their figures).
"""

import os
import platform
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


def reporting_steal(body: Callable[[], int]) -> int:
    """Run a benchmark's body, then print the steal over it (also when it fails)."""
    ticks = cpu_ticks()
    try:
        return body()
    finally:
        print(f'steal over the benchmark: {steal_percent(ticks, cpu_ticks()):.1f}%')
