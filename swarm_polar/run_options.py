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


def int_at_least(lowest):
    """Argparse type: an integer >= lowest (raises ArgumentTypeError otherwise)."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
        if value < lowest:
            raise argparse.ArgumentTypeError(f'{value} must be >= {lowest}')
        return value
    return parse


positive_int = int_at_least(1)
non_negative_int = int_at_least(0)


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


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a mistake is one line (`prog: error: ...`, exit 2) without the usage
    block: the promise of every command here. --help still shows the usage."""

    def error(self, message):
        self.exit(2, f'{self.prog}: error: {message}\n')


def params_from_args(args, extra=()):
    """
    SwarmParams (and instances of the `extra` parameter classes) from parsed run options.

    :param extra: further _Validated classes (e.g. WorldParams) that --set may address
    :returns: SwarmParams if no extra, else a tuple (SwarmParams, *extras)
    :raises ParameterError, InputError: bad value, unknown name, unreadable file
    """
    classes = (SwarmParams, *extra)
    file_values = read_sections(args.config) if args.config else {}
    values = [{k: v for k, v in file_values.items() if k in cls.names()} for cls in classes]
    for name in ('behaviour', 'robots', 'seed', 'iterations', 'initial'):
        value = getattr(args, name)
        if value is not None:
            values[0][name] = value
    for text in args.set:
        name, value = parse_assignment(text)
        owner = [k for k, cls in enumerate(classes) if name in cls.names()]
        if not owner:
            known = sorted(n for cls in classes for n in cls.names())
            msg = f'unknown parameter {name!r} in --set (known: {", ".join(known)})'
            raise ParameterError(msg)
        values[owner[0]][name] = value
    built = tuple(cls.from_mapping(v) for cls, v in zip(classes, values, strict=True))
    return built[0] if not extra else built
