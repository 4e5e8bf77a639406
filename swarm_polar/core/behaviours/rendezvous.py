# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Self-organised rendezvous (paper Algorithm 3, eq. 10-11).

Every robot regulates to the rendezvous beacon (landmark 0) with the posture law scaled by

    K_i = 1 + (rho_ri - rho_rj) / max(rho_ri, rho_rj)          (eq. 10), 0 < K_i < 2

where rho_r is a robot's distance to the rendezvous point and j is the nearest robot in range;
if (rho_ri + rho_rj) / 2 < d_lim, j is the farthest robot in range instead. Robot i computes
rho_rj from its own readings (beacon and neighbour positions in its frame): no payload is
needed. K multiplies v and omega outside the switching radius (eq. 11). A robot that senses no
other robot uses K = 1; one that does not sense the beacon holds its position.
"""

import numpy as np

from swarm_polar.core.observation import Decision

PAYLOAD = ()
MEMORY = ()
LANDMARKS = ('rendezvous_point',)


def gain(rho_i, rho_j):
    """Variable gain K of eq. 10; 1 where both distances are zero."""
    top = np.maximum(rho_i, rho_j)
    safe = np.where(top > 0.0, top, 1.0)
    return np.where(top > 0.0, 1.0 + (rho_i - rho_j) / safe, 1.0)


def decide(obs, memory, params):
    """Goal = rendezvous point; gain from the nearest (or farthest) robot in range."""
    rho_i = obs.landmark_range[..., 0]
    beta = obs.landmark_bearing[..., 0]
    bx, by = rho_i * np.cos(beta), rho_i * np.sin(beta)
    near, far, seen = obs.neighbours.nearest_farthest()
    nx, ny = obs.neighbours.point_at(near)
    rho_near = np.hypot(bx - nx, by - ny)
    use_far = (rho_i + rho_near) / 2.0 < params.d_lim
    fx, fy = obs.neighbours.point_at(far)
    rho_far = np.hypot(bx - fx, by - fy)
    rho_j = np.where(use_far, rho_far, rho_near)
    k = np.where(seen, gain(rho_i, rho_j), 1.0)
    shape = np.shape(rho_i)
    return Decision(
        goal_x=bx, goal_y=by, theta_d=np.full(shape, params.theta_d), gain=k,
        hold=~obs.landmark_valid[..., 0], payload=np.zeros(shape + (0,)), memory=memory)
