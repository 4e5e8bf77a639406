# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The numba kernels behind swarm_polar.sim.kernels (imported only when they are first needed).

Plain IEEE arithmetic in the order numpy uses (no fast-math, so no fused multiply-add).
"""

import numba
import numpy as np

JIT = {'cache': True, 'nogil': True}


@numba.njit(**JIT)
def dense_sensing(xy, radius, alive, range_, valid, near, far, seen):
    b, n = xy.shape[0], xy.shape[1]
    for k in range(b):
        for i in range(n):
            xi = xy[k, i, 0]
            yi = xy[k, i, 1]
            for j in range(n):
                ddx = xy[k, j, 0] - xi
                ddy = xy[k, j, 1] - yi
                d = np.sqrt(ddx * ddx + ddy * ddy)
                range_[k, i, j] = d
                valid[k, i, j] = (j != i) & (d <= radius) & alive[k, j]
    nearest_farthest(range_, valid, near, far, seen)


@numba.njit(parallel=True, **JIT)
def select(xy, radius, alive, near, far, seen):
    b, n = xy.shape[0], xy.shape[1]
    for row in numba.prange(b * n):
        k = row // n
        i = row - k * n
        xi = xy[k, i, 0]
        yi = xy[k, i, 1]
        best = np.inf
        worst = -np.inf
        near_j = 0
        far_j = 0
        for j in range(n):
            ddx = xy[k, j, 0] - xi
            ddy = xy[k, j, 1] - yi
            d = np.sqrt(ddx * ddx + ddy * ddy)
            ok = (j != i) & (d <= radius) & alive[k, j]
            d_near = d if ok else np.inf
            d_far = d if ok else -1.0
            if d_near < best:
                best = d_near
                near_j = j
            if d_far > worst:
                worst = d_far
                far_j = j
        near[k, i] = near_j
        far[k, i] = far_j
        seen[k, i] = worst >= 0.0


@numba.njit(parallel=True, **JIT)
def first_with(xy, radius, alive, column, value, index, found):
    b, n = xy.shape[0], xy.shape[1]
    for row in numba.prange(b * n):
        k = row // n
        i = row - k * n
        xi = xy[k, i, 0]
        yi = xy[k, i, 1]
        index[k, i] = 0
        found[k, i] = False
        for j in range(n):
            if column[k, j] == value[k, i] and j != i and alive[k, j]:
                ddx = xy[k, j, 0] - xi
                ddy = xy[k, j, 1] - yi
                if np.sqrt(ddx * ddx + ddy * ddy) <= radius:
                    index[k, i] = j
                    found[k, i] = True
                    break


@numba.njit(**JIT)
def nearest_farthest(range_, valid, near, far, seen):
    b, n, m = range_.shape
    for k in range(b):
        for i in range(n):
            best = np.inf
            worst = -np.inf
            near[k, i] = 0
            far[k, i] = 0
            any_valid = False
            for j in range(m):
                if valid[k, i, j]:
                    d = range_[k, i, j]
                    if not any_valid or d < best:
                        best = d
                        near[k, i] = j
                    if not any_valid or d > worst:
                        worst = d
                        far[k, i] = j
                    any_valid = True
            seen[k, i] = any_valid
