# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Rows with their own parameters: one batch of B = parameter sets x seeds.

The batch engine's rows are swarms of the same size, behaviour and length; by default they
differ only in their seed. `RowParams` lets them differ in the parameters declared
`per_row` too (the posture-law gains, the switching and sensing radii, d_lim: numbers the
behaviours and the sensing use only elementwise). It reads like the SwarmParams of the
first row, except that a per-row parameter whose rows differ is a (B, 1) array, which
broadcasts against the (B, N) arrays of a step. Every elementwise operation gives the bits it
gives with the row's own scalar, so each row equals the same run done alone (tested).

    rows = RowParams([p.replace(k1=0.2), p.replace(k1=0.5)] * 10)   # 2 sets x 10 seeds
    BatchEngine(rows, seeds=[0, 0, 1, 1, ...])
"""

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from swarm_polar.core.errors import ParameterError

if TYPE_CHECKING:   # only for annotations
    from swarm_polar.core.params import SwarmParams


def per_row_names(params: 'SwarmParams') -> list[str]:
    """The parameters rows may differ in (their fields say `per_row`)."""
    return [f.name for f in dataclasses.fields(params) if f.metadata.get('per_row')]


class RowParams:
    """The parameters of every row of a batch, read as one SwarmParams (module docstring)."""

    def __init__(self, rows: Sequence['SwarmParams']):
        """:param rows: the SwarmParams of each row (B of them, the same type)"""
        if not rows:
            raise ParameterError('a batch needs at least one row')
        self.rows = list(rows)
        base = self.rows[0]
        allowed = per_row_names(base)
        varying = {}
        for name in base.names():
            values = [getattr(r, name) for r in self.rows]
            if all(v == values[0] for v in values):
                continue
            if name not in allowed:
                msg = (f'parameter {name!r} differs between the rows of one batch '
                       f'(rows may differ in: {", ".join(allowed)})')
                raise ParameterError(msg)
            varying[name] = np.array(values, dtype=float)[:, None]
        self._base, self.varying = base, varying

    def __getattr__(self, name: str) -> Any:
        """A per-row parameter as a (B, 1) array where the rows differ, else the scalar."""
        varying = self.__dict__.get('varying', {})
        if name in varying:
            return varying[name]
        return getattr(self.__dict__['_base'], name)

    def row(self, k: int) -> 'SwarmParams':
        """The SwarmParams of row k."""
        return self.rows[k]

    def column(self, name: str) -> np.ndarray:
        """(B,) values of one parameter, one per row."""
        return np.array([getattr(r, name) for r in self.rows], dtype=float)


def take_rows(params: Any, rows: Sequence[int]) -> Any:
    """The parameters of some rows of a batch (RowParams, or SwarmParams as it is)."""
    if isinstance(params, RowParams):
        return RowParams([params.rows[k] for k in rows])
    return params


def row_params(params: Any, k: int) -> 'SwarmParams':
    """The SwarmParams of row k of a batch run with `params` (RowParams or SwarmParams)."""
    return params.row(k) if isinstance(params, RowParams) else params


def per_row(params: Any, name: str) -> np.ndarray | float:
    """A parameter as a (B,) array when the rows differ in it, else the plain scalar."""
    if isinstance(params, RowParams) and name in params.varying:
        return params.column(name)
    return getattr(params, name)
