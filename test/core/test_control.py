# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The posture law (eq. 2-5, ERRATA form): convergence, Lyapunov decrease, switching."""

import itertools
import math

import numpy as np
import pytest

from swarm_polar.core import control, kinematics
from swarm_polar.core.angles import wrap
from swarm_polar.core.params import SwarmParams

P = SwarmParams()


def test_sin_cos_over_is_safe_at_zero():
    g = np.array([0.0, 1e-300, -1e-12, 0.5, -2.0])
    out = control.sin_cos_over(g)
    assert np.all(np.isfinite(out))
    assert out[0] == 1.0
    np.testing.assert_allclose(out[3:], np.sin(g[3:]) * np.cos(g[3:]) / g[3:], rtol=1e-14)


def _drive(pose, theta_d, steps=1500, p=P):
    """Discrete closed loop with saturation for (n, 3) start postures: goal at the origin."""
    pose = np.array(pose, dtype=float)
    for _ in range(steps):
        rho, gamma, _ = control.polar_coordinates(pose[:, 0], pose[:, 1], pose[:, 2], theta_d)
        v, omega = control.posture_law(rho, gamma, pose[:, 2], theta_d, p.k1, p.k2, p.k3,
                                       p.eps)
        v, omega = kinematics.saturate(v, omega, p.wheel_radius, p.wheel_base, p.wheel_max)
        pose = kinematics.integrate(pose, v, omega, p.t_s)
    return pose


@pytest.mark.parametrize('theta_d', [0.0, 2.0, -3.0])
def test_goal_reached_from_grid_of_start_postures(theta_d):
    starts = list(itertools.product([-30.0, -4.0, 0.5, 7.0, 25.0], [-20.0, -1.0, 3.0, 40.0],
                                    np.linspace(-math.pi, math.pi, 6, endpoint=False)))
    pose = _drive(starts, theta_d)
    assert np.hypot(pose[:, 0], pose[:, 1]).max() <= P.eps
    assert np.abs(wrap(pose[:, 2] - theta_d)).max() < 1e-3


def _continuous_rhs(state, k1, k2, k3, theta_d):
    x, y, theta = state
    rho, gamma, _ = control.polar_coordinates(x, y, theta, theta_d)
    v, omega = control.posture_law(rho, gamma, theta, theta_d, k1, k2, k3, eps=1e-9)
    return np.array([v * np.cos(theta), v * np.sin(theta), omega])


@pytest.mark.parametrize('gains', [(0.5, 1.5, 0.5), (1.0, 3.0, 2.0), (0.2, 0.5, 1.0)])
def test_lyapunov_function_never_increases(gains):
    """RK4 on eq. 1 in continuous time (no saturation), 40 random starts at once."""
    k1, k2, k3 = gains
    rng = np.random.default_rng(7)
    dt, n = 1e-3, 40
    rho0 = rng.uniform(1.0, 6.0, n)
    gamma0, delta0 = rng.uniform(-2.5, 2.5, (2, n))
    theta_d = rng.uniform(-3, 3, n)
    theta = wrap(delta0 - gamma0 + theta_d)
    phi = wrap(delta0 + theta_d + math.pi)   # direction goal -> robot
    state = np.array([rho0 * np.cos(phi), rho0 * np.sin(phi), theta])
    values = []
    for _ in range(3000):
        rho, gamma, delta = control.polar_coordinates(*state, theta_d)
        values.append(np.where(rho > 0.05, control.lyapunov(rho, gamma, delta, k3), np.nan))
        a = _continuous_rhs(state, k1, k2, k3, theta_d)
        b = _continuous_rhs(state + 0.5 * dt * a, k1, k2, k3, theta_d)
        c = _continuous_rhs(state + 0.5 * dt * b, k1, k2, k3, theta_d)
        d = _continuous_rhs(state + dt * c, k1, k2, k3, theta_d)
        state = state + dt / 6.0 * (a + 2 * b + 2 * c + d)
    values = np.array(values)
    diffs = np.diff(values, axis=0)
    assert np.nanmax(diffs) <= 1e-9
    assert np.all(values[-1][np.isfinite(values[-1])] < values[0][np.isfinite(values[-1])])


def _vdot(state, k3_in_law):
    """dV/dt of the closed loop at (3, n) states [x, y, theta] (goal at the origin, theta_d 0),
    V with the gain k3 and the law's omega with k3_in_law (-k3: the paper's printed sign)."""
    x, y, theta = state
    rho, gamma, _ = control.polar_coordinates(x, y, theta)
    v, omega = control.posture_law(rho, gamma, theta, 0.0, P.k1, P.k2, k3_in_law, eps=1e-9)
    flow = np.array([v * np.cos(theta), v * np.sin(theta), omega])

    def value(s):
        return control.lyapunov(*control.polar_coordinates(*s), P.k3)
    h = 1e-7
    return (value(state + h * flow) - value(state - h * flow)) / (2 * h)


def test_printed_sign_would_not_be_stable():
    """The implementation's law decreases V everywhere on a grid of states; with the paper's
    printed (gamma - k3 delta), the same law with k3 negated, V increases somewhere."""
    rho, gamma, delta = np.array(list(itertools.product(
        np.geomspace(0.1, 6.0, 12), np.linspace(-2.9, 2.9, 15), np.linspace(-2.9, 2.9, 15)))).T
    theta = wrap(delta - gamma)                      # the state with these polar coordinates
    phi = wrap(delta + math.pi)                      # direction goal -> robot
    grid = np.array([rho * np.cos(phi), rho * np.sin(phi), theta])
    assert np.allclose(control.polar_coordinates(*grid)[2], delta)
    assert _vdot(grid, P.k3).max() <= 1e-6
    assert _vdot(grid, -P.k3).max() > 0.05


def test_switching_law_inside_eps_turns_the_short_way():
    v, omega = control.posture_law(rho=0.05, gamma=1.0, theta=3.0, theta_d=-3.0,
                                   k1=1, k2=1, k3=0.5, eps=0.1)
    assert v == 0.0
    # theta_d - theta = -6 rad, i.e. +0.283 rad the short way round.
    assert omega == pytest.approx(0.5 * (2 * math.pi - 6.0))


def test_gain_scales_both_velocities_outside_eps():
    v1, w1 = control.posture_law(4.0, 0.3, 0.2, 0.0, 0.5, 1.5, 0.5, 0.1)
    v2, w2 = control.posture_law(4.0, 0.3, 0.2, 0.0, 0.5, 1.5, 0.5, 0.1, gain=1.7)
    assert v2 == pytest.approx(1.7 * v1)
    assert w2 == pytest.approx(1.7 * w1)
