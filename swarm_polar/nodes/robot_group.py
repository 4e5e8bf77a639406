# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Several robot nodes in one process, on one executor (what the spawner starts). They share a
StepBatch: the robots whose step is ready are evaluated in one vectorised call.

    python -m swarm_polar.nodes.robot_group --indices 0,1,2 [--lean] --ros-args --params-file F
"""

import argparse
import sys

from swarm_polar.graph import parse_indices, robot_name
from swarm_polar.nodes.robot import BATCH_IDLE, RobotNode, StepBatch
from swarm_polar.nodes.runtime import command_line, die_with_parent, run_nodes


def main(argv=None):
    """Run the robots named by --indices until interrupted."""
    argv = sys.argv if argv is None else argv
    parser = argparse.ArgumentParser(prog='robot_group')
    parser.add_argument('--indices', required=True, type=parse_indices)
    parser.add_argument('--lean', action='store_true',
                        help='no parameter services, no rosout (less memory)')
    args = parser.parse_args(command_line(argv, 'robot_group'))
    die_with_parent()
    batch = StepBatch(idle=BATCH_IDLE if len(args.indices) > 1 else None)
    return run_nodes(lambda: [RobotNode(namespace='/' + robot_name(i), lean=args.lean,
                                        batch=batch)
                              for i in args.indices], args=argv, label='robot_group')


if __name__ == '__main__':
    sys.exit(main())
