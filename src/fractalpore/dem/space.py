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
def _separation(x, i, j, box, periodic, k):
    """x[j, k] - x[i, k], to the nearest periodic image on a periodic axis."""
    d = x[j, k] - x[i, k]
    if periodic[k]:
        half = 0.5 * box[k]
        if d > half:
            d -= box[k]
        elif d < -half:
            d += box[k]
    return d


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
