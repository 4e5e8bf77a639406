# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Run options shared by `swarm-polar sim` and `spawn_swarm.py` (same names, same meaning).

Precedence: defaults < parameter file (--config / --params-file) < explicit options
(--behaviour, --robots, ...) < --set name=value.
"""

import argparse

from swarm_polar.core.errors import ParameterError
from swarm_polar.core.params import BEHAVIOURS, parse_assignment, SwarmParams
from swarm_polar.core.params_file import read_sections


def positive_int(text):
    """Argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'{value} must be >= 1')
    return value


def non_negative_int(text):
    """Argparse type: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
    if value < 0:
        raise argparse.ArgumentTypeError(f'{value} must be >= 0')
    return value


def add_run_options(parser, config_flags=('--config',)):
    """Add --behaviour, --robots, --seed, --iterations, --initial, --set and the config file."""
    parser.add_argument(*config_flags, dest='config', metavar='FILE.yaml',
                        help='ROS 2 parameter file (/** and world sections are read)')
    parser.add_argument('--behaviour', choices=BEHAVIOURS, help='behaviour to run')
    parser.add_argument('--robots', type=positive_int, metavar='N', help='number of robots')
    parser.add_argument('--seed', type=non_negative_int, metavar='K',
                        help='seed of the run (first seed with --seeds)')
    parser.add_argument('--iterations', type=positive_int, help='steps to run (2000)')
    parser.add_argument('--initial', metavar='FILE.csv',
                        help='initial postures, CSV with header x,y,theta')
    parser.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                        help='override any parameter (repeatable), e.g. --set k1=0.5')


def params_from_args(args):
    """SwarmParams from parsed run options (validated; raises ParameterError/InputError)."""
    values = {}
    if args.config:
        values.update(read_sections(args.config))
        known = set(SwarmParams.names())
        values = {k: v for k, v in values.items() if k in known}
    for name in ('behaviour', 'robots', 'seed', 'iterations', 'initial'):
        value = getattr(args, name)
        if value is not None:
            values[name] = value
    for text in args.set:
        name, value = parse_assignment(text)
        if name not in SwarmParams.names():
            msg = (f'unknown parameter {name!r} in --set '
                   f'(known: {", ".join(SwarmParams.names())})')
            raise ParameterError(msg)
        values[name] = value
    return SwarmParams.from_mapping(values)
