# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
When the world steps: the two strategies of the world node's parameter `mode`.

- `Lockstep` advances as soon as every live robot answered the step, and a robot's first
  answer of a step is its answer. While it waits longer than KEEPALIVE for a slow robot, it
  sends the robots that answered their compass of the step again every KEEPALIVE (same stamp:
  the robots take it as fresh sensing, not as a new step), so their sensing does not go stale
  and they publish no stop that could land in a step. A robot that has not answered within
  `deadline` s of its readings going out is failed.
- `Realtime` advances on a wall-clock timer (t_s / realtime_factor) with the latest commands;
  a robot that has not answered readings sent more than `deadline` s ago is failed (so the
  time the world's own thread spent blocked in a send counts against nobody). Its timing (in
  the 'finished' event and the summary's `realtime`) counts the periods that overran the
  target by more than OVERRUN and the late commands: robot-steps at which a robot heard from
  before had not answered the step's readings yet, and so moved on its previous command (a
  slow host or a lossy network).

  A robot's first command may take up to `start_timeout` (when longer than `deadline`). DDS
  matches the two ends of a topic separately: the world starts once it has matched every
  robot's writer, but a robot can publish only once its own writer has matched the world's
  reader. At N = 1000 the world announces over 3000 endpoints to every robot process; the last
  robots matched it only 0.3 s before it started on this machine, and a robot still matching
  after the start would be failed for silence after `deadline`. Lockstep keeps
  `deadline` for the first step: it waits for every answer anyway, and a robot killed at the
  start is failed after `deadline`, not `start_timeout`.

Each strategy talks to the node through: node.answers / node.expected (answers of the step),
node.advance(), node.fail(i, reason), node.answered() (mask), node.resend_compass(i),
node.sent_at (when the step's sensing had gone out), node.alive (live robots), node.last_heard and
node.heard (when a robot's last command came, and whether one came since the start).
"""

import collections
import time

import numpy as np

KEEPALIVE = 0.25    # s: lockstep, waiting for a slow robot: resend the others' compass this often
OVERRUN = 0.010     # s: realtime, a period longer than the target by more than this overran it


class Lockstep:
    """Step when every live robot answered."""

    first_answer_wins = True

    def __init__(self, node, world_params):
        self.node = node
        self.deadline = world_params.deadline
        self.last_keepalive = 0.0

    def begin(self):
        """Nothing to start: the first step's sensing is out, answers drive the rest."""

    def on_answer(self):
        """An answer came in: advance once the step's answers are complete."""
        node = self.node
        if node.answers >= node.expected:
            node.maybe_advance()

    def on_timer(self, now):
        """Keepalives for the robots that answered; fail the ones past the deadline."""
        node = self.node
        if now - node.sent_at > KEEPALIVE and now - self.last_keepalive > KEEPALIVE:
            self.last_keepalive = now
            for i in np.flatnonzero(node.alive & node.answered()):
                node.resend_compass(i)
        if now - node.sent_at > self.deadline:
            for i in np.flatnonzero(node.alive & ~node.answered()):
                node.fail(i, f'no answer within deadline = {self.deadline} s')
            if node.alive.any():
                node.maybe_advance()

    def timing(self):
        """No period to report."""
        return {}


class Realtime:
    """Step on a wall-clock timer with the latest commands."""

    first_answer_wins = False

    def __init__(self, node, world_params):
        self.node = node
        self.deadline = world_params.deadline
        self.start_timeout = world_params.start_timeout
        self.period = node.params.t_s / world_params.realtime_factor
        self.command_timeout = world_params.command_timeout
        self.ticks = []
        self.sends = collections.deque()   # when each step's readings had gone out
        self.late = 0   # commands that missed their step (robot-steps)

    def begin(self):
        """Start the step timer (the first step's readings are out)."""
        self.sends.append(self.node.sent_at)
        self.node.create_timer(self.period, self.tick)

    def tick(self):
        """One step with the latest commands."""
        node = self.node
        if node.state != 'running':
            return
        now = time.monotonic()
        self.ticks.append(now)
        # A live robot heard from before that has not answered this step's readings yet
        # moves on its last command: its answer comes too late for the step.
        self.late += int(np.count_nonzero(node.alive & node.heard & ~node.answered()))
        # A robot not heard from for command_timeout stands still, as a real base whose
        # cmd_vel stopped coming (a robot cut off by the network): it moves again with its
        # next command.
        node.command[node.alive & (now - node.last_heard > self.command_timeout)] = 0.0
        node.advance()
        self.sends.append(node.sent_at)

    def on_answer(self):
        """Answers only update the latest commands."""

    def on_timer(self, now):
        """Fail the robots that have not answered readings sent more than the deadline ago
        (start_timeout before their first answer)."""
        node = self.node
        first = max(self.start_timeout, self.deadline)   # before a robot's first command
        sends = self.sends
        while len(sends) > 1 and sends[1] <= now - first:
            sends.popleft()                   # the newest send older than either limit stays
        limit = np.where(node.heard, self.deadline, first)
        due = np.array([self._sent_before(now - t) for t in (self.deadline, first)])
        silent = node.last_heard < np.where(node.heard, due[0], due[1])
        for i in np.flatnonzero(node.alive & silent):
            name = 'deadline' if limit[i] == self.deadline else 'start_timeout'
            node.fail(i, f'silent for more than {name} = {limit[i]} s')

    def _sent_before(self, when):
        """When the newest readings sent by `when` had gone out (-inf: none yet)."""
        sent = [t for t in self.sends if t <= when]
        return sent[-1] if sent else -np.inf

    def timing(self):
        """How closely the step period was held [s]; the periods more than OVERRUN over it,
        and the robot-steps that went on a late command."""
        period = np.diff(self.ticks)
        if not len(period):
            return {}
        return {'period_mean': float(period.mean()), 'period_std': float(period.std()),
                'period_max': float(period.max()),
                'period_p95': float(np.percentile(period, 95)), 'period_target': self.period,
                'period_overruns': int(np.count_nonzero(period > self.period + OVERRUN)),
                'late_commands': self.late}


STRATEGIES = {'lockstep': Lockstep, 'realtime': Realtime}
