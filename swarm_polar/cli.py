# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The `swarm-polar` command (also `python -m swarm_polar`).

A thin argparse layer: each verb is a small function; errors that are the user's (bad option,
bad file, bad parameter) become one line on stderr and exit status 2.
"""

import argparse
import sys

from swarm_polar import __version__
from swarm_polar.core.errors import SwarmPolarError
from swarm_polar.run_options import add_run_options, params_from_args, positive_int


def progress_bar(label, total):
    """A tqdm bar on stderr; off when stderr is not a terminal or the run is short."""
    from tqdm import tqdm
    return tqdm(total=total, desc=label, unit='step', file=sys.stderr, leave=False,
                mininterval=0.5, disable=total < 200 or not sys.stderr.isatty())


def cmd_sim(args):
    """Run the batch engine and print (and optionally write) the metrics."""
    from swarm_polar.sim import results
    from swarm_polar.sim.batch import run_batch

    params = params_from_args(args)
    seeds = list(range(params.seed, params.seed + args.seeds))
    bar = progress_bar(f'{params.behaviour} N={params.robots} x{len(seeds)}',
                       params.iterations)

    def progress(done, total):
        bar.n = done
        bar.refresh()

    try:
        doc, *_ = run_batch(params, seeds, progress=progress)
    finally:
        bar.close()
    print(results.table(doc))
    steps = params.iterations * params.robots * len(seeds)
    print(f"{steps / doc['wall_seconds']:,.0f} robot-steps/s "
          f"({doc['wall_seconds']:.2f} s wall)")
    if args.json:
        results.write_json(args.json, doc)
        print(f'wrote {args.json}')
    return 0


def build_parser():
    """The argparse parser of all verbs."""
    parser = argparse.ArgumentParser(
        prog='swarm-polar', description='Self-organised swarm behaviours (polar posture law).')
    parser.add_argument('--version', action='version', version=f'swarm_polar {__version__}')
    verbs = parser.add_subparsers(dest='verb', metavar='VERB', required=True)

    sim = verbs.add_parser('sim', help='simulate on the batch engine (no ROS)',
                           description='Simulate swarms on the batch engine and print metrics.')
    add_run_options(sim)
    sim.add_argument('--seeds', type=positive_int, default=1, metavar='S',
                     help='number of seeds, batched (seed, seed+1, ...)')
    sim.add_argument('--json', metavar='OUT.json', help='write the full summary as JSON')
    sim.set_defaults(func=cmd_sim)
    return parser


def main(argv=None):
    """Entry point: returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except SwarmPolarError as err:
        print(f'swarm-polar: error: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('swarm-polar: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
