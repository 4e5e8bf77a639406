# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Run parameters: the one place where defaults live.

`SwarmParams` holds everything that defines a run of either engine (behaviour, swarm, robot,
gains, sensing, scenario). `WorldParams` holds what only the ROS world needs (stepping mode,
deadlines). Both are frozen dataclasses; every field carries its unit, allowed range and a doc
line in its metadata, and construction validates every value.

How the gains were chosen is written in docs/PARAMETERS.md.
"""

import dataclasses
import math
from typing import Any

from swarm_polar.core.errors import ParameterError

BEHAVIOURS = ('aggregation', 'flocking', 'rendezvous')
TRAJECTORIES = ('circle', 'lemniscate')
MODES = ('lockstep', 'realtime')


def _field(default, doc, unit='', lo=None, hi=None, lo_open=False, hi_open=False,
           choices=None):
    meta = {'doc': doc, 'unit': unit, 'lo': lo, 'hi': hi, 'lo_open': lo_open,
            'hi_open': hi_open, 'choices': choices}
    return dataclasses.field(default=default, metadata=meta)


def _range_text(meta):
    if meta['choices'] is not None:
        return 'one of ' + ', '.join(meta['choices'])
    lo, hi = meta['lo'], meta['hi']
    left = '(' if meta['lo_open'] or lo is None else '['
    right = ')' if meta['hi_open'] or hi is None else ']'
    return f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"


def _coerce(name, value, kind):
    """Convert `value` to the field type `kind`, or raise ParameterError naming `name`."""
    if kind is bool:
        if isinstance(value, str) and value.lower() in ('true', 'false', '1', '0'):
            return value.lower() in ('true', '1')
        if isinstance(value, (bool, int)) and value in (0, 1):
            return bool(value)
    elif kind is int:
        if isinstance(value, bool):
            pass
        elif isinstance(value, int):
            return value
        elif isinstance(value, float) and value.is_integer():
            return int(value)
        elif isinstance(value, str):
            try:
                return int(value)
            except ValueError:
                pass
    elif kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if isinstance(value, str):
            try:
                return float(value.replace('.inf', 'inf'))   # YAML writes infinity as .inf
            except ValueError:
                pass
    elif kind is str:
        if isinstance(value, str):
            return value
    msg = f'parameter {name!r}: {value!r} is not a {kind.__name__}'
    raise ParameterError(msg)


class _Validated:
    """Mixin: validate every field against its metadata, build from dicts and overrides."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = _coerce(f.name, getattr(self, f.name), _TYPES[f.type])
            object.__setattr__(self, f.name, value)
            meta = f.metadata
            if meta['choices'] is not None:
                if value not in meta['choices']:
                    msg = (f'parameter {f.name!r}: {value!r} is not allowed '
                           f'(allowed: {_range_text(meta)})')
                    raise ParameterError(msg)
                continue
            if isinstance(value, str) or isinstance(value, bool):
                continue
            if math.isnan(value):
                msg = f'parameter {f.name!r}: NaN is not allowed (allowed: {_range_text(meta)})'
                raise ParameterError(msg)
            lo, hi = meta['lo'], meta['hi']
            bad = ((lo is not None and (value < lo or (meta['lo_open'] and value == lo)))
                   or (hi is not None and (value > hi or (meta['hi_open'] and value == hi))))
            if bad:
                unit = f" {meta['unit']}" if meta['unit'] else ''
                msg = (f'parameter {f.name!r}: {value!r} is out of range '
                       f'(allowed: {_range_text(meta)}{unit})')
                raise ParameterError(msg)

    @classmethod
    def names(cls):
        """Names of all parameters, in declaration order."""
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def describe(cls):
        """Yield (name, default, unit, allowed range, doc) for documentation and --help."""
        for f in dataclasses.fields(cls):
            yield f.name, f.default, f.metadata['unit'], _range_text(f.metadata), f.metadata['doc']

    @classmethod
    def from_mapping(cls, values: dict[str, Any], *, ignore_unknown=False):
        """Build from a mapping; unknown names are refused unless ignore_unknown."""
        known = set(cls.names())
        unknown = sorted(set(values) - known)
        if unknown and not ignore_unknown:
            msg = (f'unknown parameter {unknown[0]!r} '
                   f'(known: {", ".join(sorted(known))})')
            raise ParameterError(msg)
        return cls(**{k: v for k, v in values.items() if k in known})

    def replace(self, **changes):
        """Return a copy with some parameters changed (validated)."""
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            msg = f'unknown parameter {unknown[0]!r}'
            raise ParameterError(msg)
        return dataclasses.replace(self, **changes)

    def as_dict(self):
        """Plain dict of all parameters."""
        return dataclasses.asdict(self)


_TYPES = {'int': int, 'float': float, 'str': str, 'bool': bool,
          int: int, float: float, str: str, bool: bool}

INF = math.inf


@dataclasses.dataclass(frozen=True)
class SwarmParams(_Validated):
    """Everything that defines a run, shared by the batch engine and the ROS swarm."""

    behaviour: str = _field('aggregation', 'self-organised behaviour', choices=BEHAVIOURS)
    robots: int = _field(10, 'number of robots N', lo=1, hi=100000)
    seed: int = _field(0, 'seed of initial postures, scenario and sensing noise', lo=0)
    iterations: int = _field(2000, 'control iterations (steps) of a run', lo=1)
    t_s: float = _field(0.22, 'sample period', 's', lo=0.0, lo_open=True, hi=10.0)
    workspace: float = _field(80.0, 'side of the square workspace of initial postures', 'm',
                              lo=0.0, lo_open=True)
    initial: str = _field('', 'CSV of initial postures (header x,y,theta); empty: random')
    # Robot (paper, section "Numerical results").
    wheel_radius: float = _field(0.0205, 'wheel radius r', 'm', lo=0.0, lo_open=True)
    wheel_base: float = _field(0.08841, 'distance between the wheels d', 'm',
                               lo=0.0, lo_open=True)
    wheel_max: float = _field(50.0, 'wheel speed limit', 'rad/s', lo=0.0, lo_open=True)
    # Posture law (eq. 4-5). Not given by the paper; chosen by experiment (docs/PARAMETERS.md).
    k1: float = _field(0.5, 'posture law gain on distance', '1/s', lo=0.0, lo_open=True)
    k2: float = _field(1.5, 'posture law gain on bearing', '1/s', lo=0.0, lo_open=True)
    k3: float = _field(0.5, 'posture law gain on goal-frame direction', '', lo=0.0,
                       lo_open=True)
    eps: float = _field(0.1, 'switching radius of eq. 5', 'm', lo=0.0, lo_open=True,
                        hi=1.0, hi_open=True)
    theta_d: float = _field(0.0, 'goal orientation (aggregation, rendezvous), world x-axis = 0',
                            'rad', lo=-math.pi, hi=math.pi)
    # Sensing (range-and-bearing board and beacons).
    sensing_radius: float = _field(20.0, 'range of the robot-to-robot sensor (inf allowed)', 'm',
                                   lo=0.0, lo_open=True)
    landmark_range: float = _field(INF, 'range at which beacons are sensed (inf allowed)', 'm',
                                   lo=0.0, lo_open=True)
    range_noise: float = _field(0.0, 'std of additive Gaussian range noise', 'm', lo=0.0)
    bearing_noise: float = _field(0.0, 'std of additive Gaussian bearing noise', 'rad', lo=0.0)
    dropout: float = _field(0.0, 'probability that a reading is lost in a step', '',
                            lo=0.0, hi=1.0, hi_open=True)
    # Flocking (Algorithm 2, eq. 7-8).
    trajectory: str = _field('circle', 'desired path of the flock leader', choices=TRAJECTORIES)
    trajectory_radius: float = _field(20.0, 'radius of the desired path', 'm',
                                      lo=0.0, lo_open=True)
    trajectory_omega: float = _field(2.0 * math.pi / 200.0, 'angular frequency of the path',
                                     'rad/s', lo=0.0, lo_open=True)
    spacing: float = _field(0.5, 'distance l of the anchor point behind the predecessor', 'm',
                            lo=0.0, lo_open=True)
    feedforward: bool = _field(False, 'flocking, not in the paper: add the anchor velocity '
                               '(predecessor broadcast, or path) to the posture law')
    # Rendezvous (Algorithm 3, eq. 10-11).
    zone_radius: float = _field(5.0, 'radius of the rendezvous zone', 'm', lo=0.0, lo_open=True)
    d_lim: float = _field(20.0, 'threshold of Algorithm 3: below it, gain from the farthest',
                          'm', lo=0.0, lo_open=True)
    # Metrics.
    t_close: float = _field(1.0, 'cluster neighbourhood threshold T_close (eq. 12)', 'm',
                            lo=0.0, lo_open=True)

    @property
    def v_max(self):
        """Largest linear speed the wheels allow [m/s]."""
        return self.wheel_max * self.wheel_radius


@dataclasses.dataclass(frozen=True)
class WorldParams(_Validated):
    """What only the ROS world node needs on top of SwarmParams."""

    mode: str = _field('lockstep', 'stepping: wait for every robot, or a wall-clock timer',
                       choices=MODES)
    deadline: float = _field(5.0, 'a robot that has not answered a step within this is failed',
                             's', lo=0.0, lo_open=True)
    realtime_factor: float = _field(1.0, 'realtime mode: sim seconds per wall second', '',
                                    lo=0.0, lo_open=True)
    start_timeout: float = _field(60.0, 'wait at most this long for all robots to connect', 's',
                                  lo=0.0, lo_open=True)
    observers: int = _field(0, 'swarm/poses subscribers (monitor, recorder) to wait for', '',
                            lo=0)


@dataclasses.dataclass(frozen=True)
class RobotParams(_Validated):
    """What only a robot node needs on top of SwarmParams."""

    stale_after: float = _field(1.0, 'stop (zero velocity) when sensing is older than this',
                                's', lo=0.0, lo_open=True)


def parse_assignment(text):
    """Split a `name=value` command-line override into (name, value string)."""
    name, sep, value = text.partition('=')
    if not sep or not name.strip():
        msg = f'--set expects name=value, got {text!r}'
        raise ParameterError(msg)
    return name.strip(), value.strip()
