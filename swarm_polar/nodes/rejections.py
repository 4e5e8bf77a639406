# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Rejected messages: counted by cause, warned about at most once a second per cause.

A flood of bad messages (a buggy robot, a fuzzer, an intruder with the guard's profile) must
neither flood the log nor the events: each cause (the topic and the kind of fault) warns the
first time, then at most once per PERIOD with the number rejected since its last warning.
PERIOD is kept by the node's monotonic clock when it counts a rejection; the log line's stamp
is taken as the line is written, so a node held off the CPU in between (a loaded machine)
stamps it later: two lines of one cause can be stamped closer than PERIOD by that delay (the
fuzz tests allow 0.3 s).
"""

import collections
import time
from collections.abc import Callable

PERIOD = 1.0   # s between two warnings of one cause


class Rejections:
    """Counts and rate-limited warnings of rejected messages."""

    def __init__(self, warn: Callable[[str], None], clock: Callable[[], float] = time.monotonic):
        """:param warn: where a warning goes (a node's logger.warning)"""
        self.warn, self.clock = warn, clock
        self.total = collections.Counter()     # cause -> rejected in all
        self.since = collections.Counter()     # cause -> rejected since its last warning
        self.last = {}                          # cause -> time of its last warning

    def __call__(self, cause: str, text: str) -> int:
        """
        Count one rejection; warn if the cause has been quiet for PERIOD. Returns how many
        the warning covers (0: no warning now).
        """
        self.total[cause] += 1
        self.since[cause] += 1
        now = self.clock()
        if now - self.last.get(cause, -float('inf')) < PERIOD:
            return 0
        covered, self.since[cause], self.last[cause] = self.since[cause], 0, now
        more = f' ({covered} since the last warning, {self.total[cause]} in all)' \
            if self.total[cause] > 1 else ''
        self.warn(f'{text}{more}')
        return covered

    def count(self) -> int:
        """Rejected messages of every cause."""
        return sum(self.total.values())

    def by_cause(self) -> dict[str, int]:
        """{cause: rejected}."""
        return dict(self.total)
