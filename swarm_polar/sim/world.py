# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The world both engines step: ground truth of B swarms and the one step function.

`World` holds the postures, the beacons, the payloads robots broadcast, which robots are
alive, and the sensing model. `World.sense()` gives every robot its readings of the current
step; `World.advance(v, omega, payload)` applies one step of physics to whatever the robots
commanded:

  1. the wheel limits (a robot cannot cheat physics: eq. 6 saturation, again);
  2. failed robots stand still;
  3. the exact zero-order-hold unicycle step over t_s (eq. 1);
  4. with bodies (body_radius > 0), contacts: overlapping bodies pushed apart and back into
     the workspace square, in sub-steps where bodies could otherwise pass through each other
     (sim/contacts.py);
  5. payloads: a live robot's finite broadcast reaches its neighbours next step; a failed
     robot, or a malformed or non-finite broadcast, broadcasts nothing (NaN).

The batch engine (engine.py) computes the commands with `robot_step` for all robots at once;
the ROS world node (nodes/world.py) takes them from the robots' messages. Both call this
`advance`, so a lockstep ROS run and a batch run give the same trajectories.
"""

from typing import TYPE_CHECKING
import numpy as np
from numpy.typing import ArrayLike

from swarm_polar.core import behaviours, kinematics
from swarm_polar.core.errors import ParameterError
from swarm_polar.core.timebase import step_time
from swarm_polar.sim import contacts, scenarios
from swarm_polar.sim.rows import take_rows
from swarm_polar.sim.sensing import SensingModel
from swarm_polar.core.observation import Observation

if TYPE_CHECKING:   # only for annotations
    from swarm_polar.core.params import SwarmParams


def world_limits(v: np.ndarray, omega: np.ndarray,
                 params: 'SwarmParams') -> tuple[np.ndarray, np.ndarray]:
    """The wheel limits the world applies to any command (a robot cannot cheat physics)."""
    return kinematics.saturate(v, omega, params.wheel_radius, params.wheel_base,
                               params.wheel_max)


def step(poses: np.ndarray, alive: np.ndarray, v: np.ndarray, omega: np.ndarray,
         payload: np.ndarray,
         params: 'SwarmParams') -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """
    One step of physics for B swarms of N robots (the module docstring's steps 1-5).

    :param poses: (B, N, 3) [m, m, rad]
    :param alive: (B, N) bool
    :param v: (B, N) commanded linear speeds [m/s]
    :param omega: (B, N) commanded angular speeds [rad/s]
    :param payload: (B, N, P) what each robot broadcast this step
    :returns: (poses (B, N, 3), payload (B, N, P) heard next step, applied (B, N, 2) v, omega,
        held (B,) the robots a jam held: contacts.project)
    """
    v, omega = world_limits(v, omega, params)
    v = np.where(alive, v, 0.0)
    omega = np.where(alive, omega, 0.0)
    if params.body_radius > 0.0:
        poses, held = contacts.move(poses, alive, v, omega, params.t_s, params.body_radius,
                                    params.workspace)
    else:
        poses, held = kinematics.integrate(poses, v, omega, params.t_s), np.zeros(len(poses), int)
    heard = alive[..., None] & np.isfinite(payload).all(axis=-1, keepdims=True)
    return poses, np.where(heard, payload, np.nan), np.stack([v, omega], axis=-1), held


class World:
    """Ground truth of B swarms of N robots, stepped by `advance`."""

    def __init__(self, params, seeds=None, initial=None):
        """
        :param params: SwarmParams of the run (params.seed is used when seeds is None)
        :param seeds: seeds of the B swarms
        :param initial: optional (N, 3) or (B, N, 3) initial postures, overriding the seeds'
        """
        self.params = params
        self.seeds = [params.seed] if seeds is None else [int(s) for s in seeds]
        if not self.seeds:
            raise ParameterError('seeds: at least one seed is needed')
        behaviour = behaviours.get(params.behaviour)
        b, n = len(self.seeds), params.robots
        if initial is None:
            initial = np.stack([scenarios.initial_postures(params, s) for s in self.seeds])
        self.poses = np.broadcast_to(np.asarray(initial, dtype=float), (b, n, 3)).copy()
        self.initial = self.poses.copy()
        self.landmarks = np.stack([scenarios.landmarks(params, s) for s in self.seeds])
        self.sensing = SensingModel(params, self.seeds, self.landmarks)
        self.payload = np.full((b, n, len(behaviour.PAYLOAD)), np.nan)
        self.alive = np.ones((b, n), dtype=bool)
        self.failed_at = np.full((b, n), -1)
        self.step_index = 0
        self.last_command = np.zeros((b, n, 2))
        self.held = np.zeros(b, dtype=int)   # robot-steps a jam held (contacts.project)

    @property
    def time(self) -> float:
        """Sim time [s] of the current step (nanosecond-quantised, as in a message stamp)."""
        return step_time(self.step_index, self.params.t_s)

    def sense(self) -> Observation:
        """Observation of every robot at the current step (failed robots are not sensed)."""
        return self.sensing.sense(self.poses, self.payload, self.alive, self.time)

    def fail(self, robots: ArrayLike, seed_index: int | None = None) -> None:
        """Mark robots failed from now on: they stop where they are and are no longer sensed."""
        rows = slice(None) if seed_index is None else seed_index
        idx = np.asarray(robots, dtype=int)
        newly = self.alive[rows, idx]
        self.alive[rows, idx] = False
        self.failed_at[rows, idx] = np.where(newly, self.step_index, self.failed_at[rows, idx])

    def take(self, rows: np.ndarray) -> None:
        """
        Keep only the given rows (indices, in order), e.g. to drop swarms whose run is over.
        Every row's state is its own, so the kept rows go on exactly as they would have.
        """
        rows = np.asarray(rows, dtype=np.intp)
        self.params = take_rows(self.params, rows)
        self.seeds = [self.seeds[k] for k in rows]
        for name in ('poses', 'initial', 'landmarks', 'payload', 'alive', 'failed_at',
                     'last_command', 'held'):
            setattr(self, name, getattr(self, name)[rows])
        self.sensing.take(rows, self.params)

    def advance(self, v: np.ndarray, omega: np.ndarray, payload: np.ndarray) -> None:
        """Apply one step of physics to the robots' commands (see `step`)."""
        self.poses, self.payload, self.last_command, held = step(
            self.poses, self.alive, v, omega, payload, self.params)
        self.held += held
        self.step_index += 1
