# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Describe the machine a run ran on (printed with benchmark figures and in paper reports)."""

import os
import platform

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
            f' numpy {np.__version__}')
