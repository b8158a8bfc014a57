"""The box: where periodicity is decided, once, for every DEM kernel (jax-md's ``space`` idea).

A box is [0, L_x] x [0, L_y] x [0, L_z]; on a periodic axis positions are kept in [0, L) and
separations are taken to the nearest image.  Every kernel that needs a separation or a wrap
calls these two functions, so no force law or search knows about boundary conditions.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = []


@njit(cache=True)
def _separation(x, i, j, box, periodic):
    """x[j] - x[i] as (dx, dy, dz), to the nearest periodic image on periodic axes.

    Written with compares rather than ``d - L round(d / L)``: the division made the pair
    kernel 2x slower (benchmarks/results/dem.md), and |d| < L holds for listed pairs.
    """
    dx = x[j, 0] - x[i, 0]
    dy = x[j, 1] - x[i, 1]
    dz = x[j, 2] - x[i, 2]
    if periodic[0]:
        if dx > 0.5 * box[0]:
            dx -= box[0]
        elif dx < -0.5 * box[0]:
            dx += box[0]
    if periodic[1]:
        if dy > 0.5 * box[1]:
            dy -= box[1]
        elif dy < -0.5 * box[1]:
            dy += box[1]
    if periodic[2]:
        if dz > 0.5 * box[2]:
            dz -= box[2]
        elif dz < -0.5 * box[2]:
            dz += box[2]
    return dx, dy, dz


@njit(cache=True)
def _wrap(value, length):
    """``value`` mapped into [0, length), with the rounding case value mod L == L sent to 0.

    Returns the wrapped value and how many box lengths were removed (the image shift).
    """
    shift = np.floor(value / length)
    w = value - shift * length
    if w >= length:
        w -= length
        shift += 1.0
    if w < 0.0:
        w = 0.0
    return w, int(shift)
