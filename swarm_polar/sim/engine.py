# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The batch engine: the core functions vectorised over (seeds, robots).

One step k (at sim time k t_s), for every swarm of the batch at once:
  1. sense: RAB readings of neighbours and beacons, with the payloads broadcast in step k-1;
  2. decide: behaviour + posture law + wheel limits (`robot_step`, the same code a robot node
     runs);
  3. the world applies the wheel limits again (physics), then integrates the exact
     zero-order-hold unicycle step over t_s.
This is the order the ROS world follows in lockstep mode, so both engines give the same
trajectories. Arrays are float64, deterministic for a seed; each seed draws from its own
streams, so a seed gives the same run alone or in a batch.
"""

import dataclasses
import time as wallclock

import numpy as np

from swarm_polar.core import behaviours, kinematics
from swarm_polar.core.timebase import step_time
from swarm_polar.core.errors import ParameterError
from swarm_polar.sim import scenarios
from swarm_polar.sim.sensing import SensingModel


@dataclasses.dataclass
class Trace:
    """Poses recorded every `every` steps: times (T,) [s] and poses (T, B, N, 3)."""

    every: int
    times: list
    poses: list
    commands: list

    def arrays(self):
        """(times (T,), poses (T, B, N, 3), commands (T, B, N, 2))."""
        return np.array(self.times), np.array(self.poses), np.array(self.commands)


def world_limits(v, omega, params):
    """The wheel limits the world applies to any command (a robot cannot cheat physics)."""
    return kinematics.saturate(v, omega, params.wheel_radius, params.wheel_base,
                               params.wheel_max)


class BatchEngine:
    """B swarms of N robots stepped together."""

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
        self.behaviour = behaviours.get(params.behaviour)
        if initial is None:
            initial = np.stack([scenarios.initial_postures(params, s) for s in self.seeds])
        initial = np.broadcast_to(np.asarray(initial, dtype=float),
                                  (len(self.seeds), params.robots, 3)).copy()
        self.poses = initial
        self.initial = initial.copy()
        b, n = len(self.seeds), params.robots
        self.landmarks = np.stack([scenarios.landmarks(params, s) for s in self.seeds])
        self.sensing = SensingModel(params, self.seeds, self.landmarks)
        self.payload = np.full((b, n, len(self.behaviour.PAYLOAD)), np.nan)
        self.memory = behaviours.initial_memory(params.behaviour, (b, n))
        self.alive = np.ones((b, n), dtype=bool)
        self.failed_at = np.full((b, n), -1)
        self.step_index = 0
        self.last_command = np.zeros((b, n, 2))

    @property
    def time(self):
        """Sim time [s] of the next step (nanosecond-quantised, as in a message stamp)."""
        return step_time(self.step_index, self.params.t_s)

    def fail(self, robots, seed_index=None):
        """Mark robots failed from now on: they stop where they are and are no longer sensed."""
        rows = slice(None) if seed_index is None else seed_index
        idx = np.asarray(robots, dtype=int)
        newly = self.alive[rows, idx]
        self.alive[rows, idx] = False
        self.failed_at[rows, idx] = np.where(newly, self.step_index, self.failed_at[rows, idx])

    def step(self):
        """Advance every swarm by one control iteration."""
        p = self.params
        obs = self.sensing.sense(self.poses, self.payload, self.alive, self.time)
        v, omega, payload, memory = behaviours.robot_step(obs, self.memory, p)
        v, omega = world_limits(v, omega, p)
        v = np.where(self.alive, v, 0.0)
        omega = np.where(self.alive, omega, 0.0)
        self.poses = kinematics.integrate(self.poses, v, omega, p.t_s)
        self.payload = np.where(self.alive[..., None], payload, np.nan)
        self.memory = memory
        self.last_command = np.stack([v, omega], axis=-1)
        self.step_index += 1

    def run(self, iterations=None, trace_every=0, trackers=(), progress=None, failures=None):
        """
        Run the remaining iterations.

        :param iterations: steps to run (default params.iterations)
        :param trace_every: record poses every this many steps (0: not at all)
        :param trackers: objects with update(engine) called after every step
        :param progress: callable(done, total) called now and then
        :param failures: {step: [robot indices]} robots to fail at the start of a step
        :returns: (Trace or None, wall seconds)
        """
        total = self.params.iterations if iterations is None else iterations
        failures = failures or {}
        trace = None
        if trace_every:
            trace = Trace(trace_every, [self.time], [self.poses.copy()],
                          [self.last_command.copy()])
        for tracker in trackers:
            tracker.update(self)
        start = wallclock.perf_counter()
        for done in range(1, total + 1):
            if self.step_index in failures:
                self.fail(failures[self.step_index])
            self.step()
            for tracker in trackers:
                tracker.update(self)
            if trace is not None and done % trace_every == 0:
                trace.times.append(self.time)
                trace.poses.append(self.poses.copy())
                trace.commands.append(self.last_command.copy())
            if progress is not None and (done % 50 == 0 or done == total):
                progress(done, total)
        return trace, wallclock.perf_counter() - start

    def ranks(self):
        """(B, N) flocking ranks (0 where unranked); None for other behaviours."""
        if 'rank' not in self.behaviour.MEMORY:
            return None
        return self.memory[..., self.behaviour.MEMORY.index('rank')]
