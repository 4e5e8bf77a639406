# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Calibration targets and search spaces, with units and bounds.

A target is a number a run over seeds should give (the mean over the seeds), or a range it
should fall in:

    targets:                              # a target file (YAML)
      - name: rendezvous_time_n10
        behaviour: rendezvous             # the run: behaviour, robots, iterations
        robots: 10
        quantity: timing.rendezvous_time  # a run-record key, or one of DERIVED
        value: 403.9                      # or: range: [lo, hi]
        objective: rendezvous_time        # targets of one objective are averaged
    space:                                # optional: the parameters searched, and how
      k1: {low: 0.005, high: 5.0, log: true}
      sensing_radius: {low: 2.0, high: .inf, log: true}
    seeds: 10                             # optional
    parameters: config/rendezvous.yaml    # optional base parameters (params YAML)

The loss of a target is its relative error |m - v| / |v| (|m| when v = 0), or for a range
the distance outside it relative to its width (0 inside). An objective is the mean loss of its
targets; the study minimises every objective (multi-objective when there are several).
"""

import dataclasses
import math
from collections.abc import Sequence

import yaml

from swarm_polar.core.errors import InputError, ParameterError
from swarm_polar.core.params import SwarmParams

# Quantities computed from a run record beyond its own keys (initial.*, final.*, timing.*).
DERIVED = {
    'main_aggregate_robots': 'robots in the main aggregate at the end (fraction x N)',
    'spread_ratio': 'arrival spread / rendezvous time (0: simultaneous arrivals)',
}
# The paper's unreported parameters and the default search over them.
DEFAULT_SPACE = {
    'k1': (0.002, 5.0, True),
    'k2': (0.05, 10.0, True),
    'k3': (0.05, 5.0, True),
    'eps': (0.01, 0.9, True),
    'sensing_radius': (2.0, math.inf, True),
    'd_lim': (1.0, 160.0, True),
}
INF_CAP = 160.0   # [m] the finite part of an unbounded range (twice the paper's workspace)


@dataclasses.dataclass(frozen=True)
class Target:
    """One number to match: a quantity of a run (behaviour, robots, iterations) over seeds."""

    name: str
    behaviour: str
    robots: int
    quantity: str
    value: float | None = None
    range: tuple[float, float] | None = None
    objective: str = ''
    iterations: int = 2000
    doc: str = ''

    def loss(self, measured: float) -> float:
        """Relative error of the measured mean (module docstring); inf when not measured."""
        if not math.isfinite(measured):
            return math.inf
        if self.range is not None:
            lo, hi = self.range
            width = hi - lo if hi > lo else max(abs(hi), 1.0)
            return max(lo - measured, measured - hi, 0.0) / width
        if self.value == 0.0:
            return abs(measured)
        return abs(measured - self.value) / abs(self.value)

    def shown(self) -> str:
        """The target value as written in tables."""
        if self.range is not None:
            return f'[{self.range[0]:g}, {self.range[1]:g}]'
        return f'{self.value:g}'


@dataclasses.dataclass(frozen=True)
class Dimension:
    """One searched parameter: bounds [low, high] in its unit; high may be inf."""

    name: str
    low: float
    high: float
    log: bool = True

    @property
    def unit(self) -> str:
        """The parameter's unit, from its field (parameters are defined once)."""
        return next(f.metadata['unit'] for f in dataclasses.fields(SwarmParams)
                    if f.name == self.name)

    @property
    def finite_high(self) -> float:
        """The upper bound of the finite values (INF_CAP when high is inf)."""
        return max(INF_CAP, self.low * 2.0) if math.isinf(self.high) else self.high


@dataclasses.dataclass(frozen=True)
class Spec:
    """Everything a calibration matches and searches."""

    targets: tuple[Target, ...]
    space: tuple[Dimension, ...]
    seeds: int = 10
    base: dict = dataclasses.field(default_factory=dict)
    name: str = 'custom'

    def objectives(self) -> list[str]:
        """Objective names, in the order of their first target."""
        return list(dict.fromkeys(t.objective or t.name for t in self.targets))


def default_space(names: Sequence[str] | None = None) -> tuple[Dimension, ...]:
    """The default search over the unreported parameters (or the named ones of them)."""
    names = list(DEFAULT_SPACE) if names is None else names
    return tuple(Dimension(n, *DEFAULT_SPACE[n]) for n in names)


def _number(where: str, value) -> float:
    """A float from YAML (.inf allowed), or InputError naming where it is."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise InputError(f'{where}: {value!r} is not a number')
    try:
        return float(value.replace('.inf', 'inf') if isinstance(value, str) else value)
    except ValueError:
        raise InputError(f'{where}: {value!r} is not a number') from None


def _bounds(where: str, pair) -> tuple[float, float]:
    """[lo, hi] with lo <= hi, or InputError."""
    if not isinstance(pair, (list, tuple)) or len(pair) != 2:
        raise InputError(f'{where}: expected [low, high]')
    lo, hi = (_number(where, v) for v in pair)
    if math.isnan(lo) or math.isnan(hi) or lo > hi:
        raise InputError(f'{where}: inverted or empty bounds [{lo:g}, {hi:g}]')
    return lo, hi


_TARGET_KEYS = {'name', 'behaviour', 'robots', 'quantity', 'value', 'range', 'objective',
                'iterations', 'doc'}


def _target(k: int, entry) -> Target:
    """One entry of a target file's `targets`."""
    where = f'targets[{k}]'
    if not isinstance(entry, dict):
        raise InputError(f'{where}: expected a mapping')
    unknown = sorted(set(entry) - _TARGET_KEYS)
    missing = sorted({'behaviour', 'robots', 'quantity'} - set(entry))
    if unknown or missing:
        raise InputError(f'{where}: ' + (f'unknown key {unknown[0]!r}' if unknown
                                         else f'missing {missing[0]!r}'))
    if ('value' in entry) == ('range' in entry):
        raise InputError(f'{where}: give exactly one of value and range')
    quantity = str(entry['quantity'])
    if quantity not in DERIVED and not quantity.startswith(('initial.', 'final.', 'timing.')):
        raise InputError(f'{where}: quantity {quantity!r} is not initial.*, final.*, timing.* '
                         f'or one of {", ".join(DERIVED)}')
    run = SwarmParams(behaviour=entry['behaviour'], robots=entry['robots'],
                      iterations=entry.get('iterations', 2000))
    value = _number(f'{where}.value', entry['value']) if 'value' in entry else None
    if value is not None and not math.isfinite(value):
        raise InputError(f'{where}.value: must be finite')
    return Target(str(entry.get('name', f'target_{k}')), run.behaviour, run.robots, quantity,
                  value, _bounds(f'{where}.range', entry['range']) if 'range' in entry else None,
                  str(entry.get('objective', '')), run.iterations, str(entry.get('doc', '')))


def _dimension(name: str, entry) -> Dimension:
    """One entry of a target file's `space`: {low, high, log} or [low, high]."""
    where = f'space.{name}'
    allowed = [f.name for f in dataclasses.fields(SwarmParams) if f.metadata.get('per_row')]
    if name not in allowed:
        raise InputError(f'{where}: only these parameters can be searched: {", ".join(allowed)}')
    if isinstance(entry, dict):
        log = bool(entry.get('log', True))
        lo, hi = _bounds(where, [entry.get('low'), entry.get('high')])
    else:
        log, (lo, hi) = True, _bounds(where, entry)
    if lo == hi or (log and lo <= 0.0):
        raise InputError(f'{where}: needs low < high' + (' and low > 0 on a log scale'
                                                         if log else ''))
    for bound in (lo, hi):
        SwarmParams().replace(**{name: bound})          # each bound is an allowed value
    return Dimension(name, lo, hi, log)


def load(path: str, named: dict | None = None) -> Spec:
    """A target file (module docstring), or one of the `named` specs (name -> a function
    returning its Spec: 'paper' from the entry point, paper/targets.py)."""
    if named and path in named:
        return named[path]()
    try:
        with open(path) as stream:
            doc = yaml.safe_load(stream)
    except OSError as err:
        raise InputError(f'cannot read target file {path!r}: {err.strerror}') from err
    except yaml.YAMLError as err:
        raise InputError(f'{path}: not valid YAML ({err.__class__.__name__})') from err
    if not isinstance(doc, dict) or not doc.get('targets'):
        raise InputError(f"{path}: expected a mapping with a list 'targets' (or use 'paper')")
    try:
        targets = tuple(_target(k, e) for k, e in enumerate(doc['targets']))
        space = (tuple(_dimension(n, e) for n, e in doc['space'].items())
                 if doc.get('space') else default_space())
    except (InputError, ParameterError) as err:
        raise InputError(f'{path}: {err}') from err
    seeds = doc.get('seeds', 10)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise InputError(f'{path}: seeds must be an integer >= 1')
    base = doc.get('parameters') or {}
    if isinstance(base, str):
        from swarm_polar.core.params_file import read_sections
        base = read_sections(base)
    return Spec(targets, space, seeds, dict(base), name=path)
