# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The three behaviours, by name (behaviour name = module name = parameter value).

Each module has `PAYLOAD` (names of what it broadcasts), `MEMORY` (names of its state),
`LANDMARKS` (beacons it needs) and `decide(obs, memory, params) -> Decision`.
"""

import numpy as np

from swarm_polar.core import control, kinematics
from swarm_polar.core.behaviours import aggregation, flocking, rendezvous
from swarm_polar.core.errors import ParameterError

BEHAVIOURS = {'aggregation': aggregation, 'flocking': flocking, 'rendezvous': rendezvous}


def get(name):
    """The behaviour module called `name`, or ParameterError."""
    try:
        return BEHAVIOURS[name]
    except KeyError:
        msg = f'unknown behaviour {name!r} (known: {", ".join(BEHAVIOURS)})'
        raise ParameterError(msg) from None


def initial_memory(name, shape):
    """Zeroed memory (..., K) of a behaviour for robots of the given leading shape."""
    return np.zeros(tuple(shape) + (len(get(name).MEMORY),))


def robot_step(obs, memory, params):
    """
    One control iteration of a robot: behaviour, posture law (eq. 5/11), wheel limits (eq. 6).

    :param obs: what the robot(s) sensed this step
    :param memory: (..., K) behaviour state from the previous step
    :param params: SwarmParams
    :returns: (v [m/s], omega [rad/s], payload (..., P), memory (..., K)); the command is
        already within the wheel limits
    """
    decision = get(params.behaviour).decide(obs, memory, params)
    rho = np.hypot(decision.goal_x, decision.goal_y)
    gamma = np.arctan2(decision.goal_y, decision.goal_x)
    v, omega = control.posture_law(
        rho, gamma, obs.heading, decision.theta_d, params.k1, params.k2, params.k3,
        params.eps, gain=decision.gain)
    v = np.where(decision.hold, 0.0, v)
    omega = np.where(decision.hold, 0.0, omega)
    v, omega = kinematics.saturate(v, omega, params.wheel_radius, params.wheel_base,
                                   params.wheel_max)
    return v, omega, decision.payload, decision.memory
