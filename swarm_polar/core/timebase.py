# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Sim time of a step, as a ROS time stamp carries it (integer seconds and nanoseconds).

Step k happens at t = k t_s. Both engines use the nanosecond-quantised value, so a robot that
reads the time from a message stamp gets exactly the batch engine's time.
"""

_NS = 1_000_000_000


def step_stamp(step: int, t_s: float) -> tuple[int, int]:
    """(sec, nanosec) of step `step` for sample period t_s [s]."""
    ns = round(step * t_s * _NS)
    return ns // _NS, ns % _NS


def stamp_seconds(sec: int, nanosec: int) -> float:
    """Seconds [s] of a (sec, nanosec) stamp."""
    return sec + nanosec * 1e-9


def step_time(step: int, t_s: float) -> float:
    """Sim time [s] of step `step`, quantised to nanoseconds."""
    return stamp_seconds(*step_stamp(step, t_s))
