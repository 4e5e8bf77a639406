# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The robot groups of a many-process run, forked from one parent after the imports (what the
spawner starts for many small groups: spawner.processes.forked):

    python -m swarm_polar.nodes.robot_forks --groups '0-9;10-19' [--lean] --ros-args ...

A hundred Python processes each importing rclpy and numpy cost ~0.5 CPU-s apiece: on 2 cores
the world itself came up a minute after the command. This process imports once, waits for a
line on stdin (the spawner sends it once the world is up, so that the world's participant is
among the first few the robots announce themselves to: spawner/dds.py), then forks one child
per group; each child is a `robot_group` process (its own rclpy context, created after the
fork). It reports on stdout, one line each:

    started <pid> <indices>
    exited <indices> <status>       (status as subprocess gives it: -9 for SIGKILL)

and exits once every child has. Children write their own stdout to stderr (stdout is the
report). SIGINT and SIGTERM do not stop this process: the spawner signals every child itself,
and a child's parent-death signal (SIGTERM) covers this process dying first.
"""

import os
import signal
import sys

from geometry_msgs.msg import Twist
from rclpy.type_support import check_for_type_support
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray

from swarm_polar.nodes import robot_group
from swarm_polar.nodes.runtime import die_with_parent


def _fork(group, argv):
    """Fork one robot_group child for the indices `group`; its pid (the child never returns)."""
    pid = os.fork()
    if pid:
        return pid
    try:
        os.dup2(2, 1)                                   # stdout is the parent's report
        os.dup2(os.open(os.devnull, os.O_RDONLY), 0)
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_DFL)
        status = robot_group.main([argv[0], '--indices', group, *argv[1:]])
    except BaseException:   # noqa: B036 - a child must never return into the parent's loop
        import traceback
        traceback.print_exc()
        status = 1
    finally:
        sys.stderr.flush()
    os._exit(status or 0)


def main(argv=None):
    """Fork the --groups once stdin says so; report their pids and statuses; 0 when done."""
    argv = sys.argv if argv is None else argv
    plain = remove_ros_args(argv)
    if '--groups' not in plain[:-1]:
        print('robot_forks: error: --groups is required', file=sys.stderr)
        return 2
    groups = plain[plain.index('--groups') + 1].split(';')
    rest = [a for k, a in enumerate(argv[1:], 1)
            if a != '--groups' and argv[k - 1] != '--groups']
    die_with_parent()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    for message in (Twist, Imu, Float64MultiArray):   # load the type support before forking
        check_for_type_support(message)
    if not sys.stdin.readline():   # the spawner went away before the world was up
        return 0
    children = {_fork(group, [argv[0], *rest]): group for group in groups}
    for pid, group in children.items():
        print(f'started {pid} {group}', flush=True)
    while children:
        pid, status = os.wait()
        group = children.pop(pid, None)
        if group is not None:
            print(f'exited {group} {os.waitstatus_to_exitcode(status)}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
