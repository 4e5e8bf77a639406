# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Validated parameter fields: how every parameter of swarm_polar is declared.

A parameter is a field of a frozen dataclass made with `spec()`: its default, a doc line, its
unit and its allowed range (or choices) live next to each other, and `Validated.__post_init__`
converts and checks every value, raising ParameterError with the name, the value and the
allowed range. `core/params.py` assembles the run's parameters from such dataclasses: the
common ones and each behaviour's own `Parameters` (core/behaviours/).

Field types: int, float, str, bool, and `Point`, an optional 2-D point [x, y] (empty: unset),
written `[41, 37]` in YAML and `41,37` on a command line.
"""

import dataclasses
import math
from typing import Any
from collections.abc import Iterator

from swarm_polar.core.errors import ParameterError

Point = tuple   # an optional (x, y): () when unset


def spec(default: Any, doc: str, unit: str  =  '', lo: float | None  =  None,
         hi: float | None  =  None, lo_open: bool  =  False, hi_open: bool  =  False,
         choices: tuple | None  =  None, allowed: str  =  '', per_row: bool  =  False) -> Any:
    """
    A dataclass field with its documentation, unit and allowed range in its metadata.

    :param allowed: how to write the allowed values when lo/hi/choices do not say it
    :param per_row: the rows of one batch may each have their own value (sim/rows.py): a
        number the behaviours and the sensing use only elementwise
    """
    meta = {'doc': doc, 'unit': unit, 'lo': lo, 'hi': hi, 'lo_open': lo_open,
            'hi_open': hi_open, 'choices': choices, 'allowed': allowed, 'per_row': per_row}
    return dataclasses.field(default=default, metadata=meta)


def range_text(meta: dict) -> str:
    """The allowed values of a field, as written in errors and docs."""
    if meta.get('allowed'):
        return meta['allowed']
    if meta['choices'] is not None:
        return 'one of ' + ', '.join(meta['choices'])
    lo, hi = meta['lo'], meta['hi']
    left = '(' if meta['lo_open'] or lo is None else '['
    right = ')' if meta['hi_open'] or hi is None else ']'
    return f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"


def _as_int(value):
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, str):
        try:
            return int(value)
        except ValueError:
            return None
    return None


def _as_float(value):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value.replace('.inf', 'inf'))   # YAML writes infinity as .inf
        except ValueError:
            return None
    return None


def _as_bool(value):
    if isinstance(value, str) and value.lower() in ('true', 'false', '1', '0'):
        return value.lower() in ('true', '1')
    if isinstance(value, (bool, int)) and value in (0, 1):
        return bool(value)
    return None


def _as_point(value):
    if value is None or (isinstance(value, str) and not value.strip()):
        return ()
    if isinstance(value, str):
        value = value.strip().strip('[]()')
        value = value.split(',') if value.strip() else ()
    try:
        point = tuple(_as_float(v) for v in value)
    except TypeError:
        return None
    if point == ():
        return ()
    if len(point) != 2 or None in point or not all(map(math.isfinite, point)):
        return None
    return point


_CONVERT = {int: _as_int, float: _as_float, bool: _as_bool, Point: _as_point,
            str: lambda v: v if isinstance(v, str) else None}
_TYPES = {'int': int, 'float': float, 'str': str, 'bool': bool, 'Point': Point, 'tuple': Point}


def coerce(name: str, value: Any, kind: type | str) -> Any:
    """Convert `value` to the field type `kind`, or raise ParameterError naming `name`."""
    kind = _TYPES.get(kind, kind)
    out = _CONVERT[kind](value)
    if out is None:
        what = 'point x,y of two finite numbers' if kind is Point else kind.__name__
        msg = f'parameter {name!r}: {value!r} is not a {what}'
        raise ParameterError(msg)
    return out


def check(name: str, value: Any, meta: dict) -> None:
    """Raise ParameterError if `value` is outside the allowed range of its field."""
    if meta['choices'] is not None:
        if value not in meta['choices']:
            msg = (f'parameter {name!r}: {value!r} is not allowed '
                   f'(allowed: {range_text(meta)})')
            raise ParameterError(msg)
        return
    if isinstance(value, (str, bool, tuple)):
        return
    if math.isnan(value):
        msg = f'parameter {name!r}: NaN is not allowed (allowed: {range_text(meta)})'
        raise ParameterError(msg)
    lo, hi = meta['lo'], meta['hi']
    bad = ((lo is not None and (value < lo or (meta['lo_open'] and value == lo)))
           or (hi is not None and (value > hi or (meta['hi_open'] and value == hi))))
    if bad:
        unit = f" {meta['unit']}" if meta['unit'] else ''
        msg = (f'parameter {name!r}: {value!r} is out of range '
               f'(allowed: {range_text(meta)}{unit})')
        raise ParameterError(msg)


class Validated:
    """Mixin of the parameter dataclasses: validate, build from mappings, describe."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = coerce(f.name, getattr(self, f.name), f.type)
            object.__setattr__(self, f.name, value)
            check(f.name, value, f.metadata)

    @classmethod
    def names(cls) -> list[str]:
        """Names of all parameters, in declaration order."""
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def describe(cls) -> Iterator[tuple]:
        """Yield (name, default, unit, allowed range, doc) for documentation and --help."""
        yield from describe(cls)

    @classmethod
    def from_mapping(cls, values: dict[str, Any], *,
                     ignore_unknown: bool  =  False) -> 'Validated':
        """Build from a mapping; unknown names are refused unless ignore_unknown."""
        known = set(cls.names())
        unknown = sorted(set(values) - known)
        if unknown and not ignore_unknown:
            msg = (f'unknown parameter {unknown[0]!r} '
                   f'(known: {", ".join(sorted(known))})')
            raise ParameterError(msg)
        return cls(**{k: v for k, v in values.items() if k in known})

    def replace(self, **changes) -> 'Validated':
        """Return a copy with some parameters changed (validated)."""
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            msg = f'unknown parameter {unknown[0]!r}'
            raise ParameterError(msg)
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """Plain dict of all parameters."""
        return dataclasses.asdict(self)


def describe(cls) -> Iterator[tuple]:
    """Yield (name, default, unit, allowed range, doc) of every field of a dataclass of specs."""
    for f in dataclasses.fields(cls):
        yield f.name, f.default, f.metadata['unit'], range_text(f.metadata), f.metadata['doc']


def copy_fields(cls) -> list[tuple[str, Any, Any]]:
    """(name, type, field) of every field of a parameter dataclass, to build another from."""
    return [(f.name, f.type, dataclasses.field(default=f.default, metadata=f.metadata))
            for f in dataclasses.fields(cls)]
