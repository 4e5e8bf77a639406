# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Differential drive (eq. 6), wheel limits and exact unicycle integration (eq. 1)."""

import numpy as np

from swarm_polar.core import kinematics
from swarm_polar.core.params import SwarmParams

P = SwarmParams()


def test_wheel_speeds_round_trip():
    v, omega = np.array([0.3, -0.7, 0.0]), np.array([1.0, 0.2, -4.0])
    wl, wr = kinematics.wheel_speeds(v, omega, P.wheel_radius, P.wheel_base)
    v2, w2 = kinematics.body_velocity(wl, wr, P.wheel_radius, P.wheel_base)
    np.testing.assert_allclose(v2, v, atol=1e-15)
    np.testing.assert_allclose(w2, omega, atol=1e-13)


def test_saturation_never_exceeds_the_limit_and_keeps_curvature():
    rng = np.random.default_rng(3)
    v = rng.uniform(-5, 5, 10000)
    omega = rng.uniform(-80, 80, 10000)
    vs, ws = kinematics.saturate(v, omega, P.wheel_radius, P.wheel_base, P.wheel_max)
    wl, wr = kinematics.wheel_speeds(vs, ws, P.wheel_radius, P.wheel_base)
    assert np.abs(wl).max() <= P.wheel_max * (1 + 1e-12)
    assert np.abs(wr).max() <= P.wheel_max * (1 + 1e-12)
    np.testing.assert_allclose(ws * v, omega * vs, rtol=1e-12, atol=1e-12)   # same curvature
    assert np.abs(vs).max() <= P.v_max * (1 + 1e-12)
    small = (np.abs(v) < 0.1) & (np.abs(omega) < 1)
    assert np.array_equal(vs[small], v[small]) and np.array_equal(ws[small], omega[small])


def test_exact_step_matches_fine_integration():
    rng = np.random.default_rng(5)
    pose = rng.uniform(-10, 10, (200, 3))
    v = rng.uniform(-1, 1, 200)
    omega = np.concatenate([rng.uniform(-5, 5, 190), np.zeros(5), np.full(5, 1e-12)])
    exact = kinematics.integrate(pose, v, omega, 0.22)
    fine = pose.copy()
    n = 20000
    h = 0.22 / n
    for _ in range(n):   # midpoint rule on eq. 1
        mid = fine[:, 2] + 0.5 * h * omega
        fine[:, 0] += h * v * np.cos(mid)
        fine[:, 1] += h * v * np.sin(mid)
        fine[:, 2] += h * omega
    np.testing.assert_allclose(exact[:, :2], fine[:, :2], atol=1e-9)
    d = np.angle(np.exp(1j * (exact[:, 2] - fine[:, 2])))
    assert np.abs(d).max() < 1e-9


def test_headings_are_wrapped():
    pose = np.array([[0.0, 0.0, 3.1]])
    out = kinematics.integrate(pose, np.array([0.0]), np.array([2.0]), 0.22)
    assert -np.pi <= out[0, 2] < np.pi
