# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Selecting from the tables of DIR/data (lists of row dicts as read by read_table)."""

import numpy as np


def where(rows, **match):
    """Rows whose fields equal every given value."""
    return [r for r in rows if all(r.get(k) == v for k, v in match.items())]


def column(rows, key, **match):
    """Values of `key` (float array) over the rows matching `match`."""
    return np.array([r[key] for r in where(rows, **match)], dtype=float)


def values(rows, key, **match):
    """Distinct values of `key` over the matching rows, in first-seen order."""
    out = []
    for r in where(rows, **match):
        if r[key] not in out:
            out.append(r[key])
    return out


def stats(x):
    """(mean, std, count) over the finite values; nan, nan, 0 when there are none."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if not len(x):
        return float('nan'), float('nan'), 0
    return float(x.mean()), float(x.std()), int(len(x))


def cell(x, digits=4, scale=1.0):
    """'mean ± std' of the finite values (scaled), with how many when some are missing."""
    x = np.asarray(x, dtype=float)
    mean, std, count = stats(x * scale)
    if count == 0:
        return 'never'
    text = f'{mean:.{digits}g} ± {std:.2g}'
    if count < len(x):
        text += f' ({count}/{len(x)})'
    return text
