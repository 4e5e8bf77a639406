# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Rejected messages warn at most once a second per cause, with a count."""

from swarm_polar.nodes.rejections import Rejections


def test_one_warning_a_second_per_cause_with_the_count():
    now = [0.0]
    said = []
    r = Rejections(said.append, clock=lambda: now[0])
    for k in range(50):                     # 50 bad rab tables in half a second
        now[0] = k * 0.01
        r('rab', 'malformed rab')
    r('imu', 'malformed imu')               # another cause warns at once
    now[0] = 1.2
    assert r('rab', 'malformed rab') == 50  # the 49 held back, and this one
    assert said == ['malformed rab', 'malformed imu',
                    'malformed rab (50 since the last warning, 51 in all)']
    assert r.count() == 52 and r.by_cause() == {'rab': 51, 'imu': 1}
