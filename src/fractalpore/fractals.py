"""Ideal fractals: the Menger sponge and the pore dimension law of Yu & Li (PAPER Eq. 33).

The study compares the box-counting dimension of packed pore spaces with that of an ideal
fractal, for which porosity, size range and dimension are tied by Eq. 33.  The Menger sponge
is the textbook case: at level L it has side 3^L voxels, keeps 20 of the 27 sub-cubes at each
step, so its volume fraction is (20/27)^L, its smallest and largest features are 1 and 3^L
voxels, and its dimension is ln 20 / ln 3 at every scale.
"""

from __future__ import annotations

import numpy as np

from ._validation import as_finite_array, check_int, check_real

__all__ = ["menger_sponge", "menger_dimension", "pore_dimension_ideal"]

#: Box-counting dimension of the Menger sponge, ln 20 / ln 3 = 2.7268...
menger_dimension = float(np.log(20.0) / np.log(3.0))


def menger_sponge(level: int) -> np.ndarray:
    """The Menger sponge of ``level`` iterations as a bool image, True on the sponge itself.

    Parameters
    ----------
    level : int
        Number of iterations, 0 to 6; the image has side 3^level (729 voxels at level 6).
        Level 0 is a single True voxel.

    Returns
    -------
    ndarray of bool, shape (3^level,) * 3
        True where the sponge is.  Voxel (i, j, k) is removed when, at some digit position
        of i, j and k in base 3, at least two of the three digits are 1.

    Notes
    -----
    To use it as a pore image of an ideal fractal pore space (as Yu & Li do), pass it as it
    is: its porosity (20/27)^level and size ratio 3^-level then give
    ``pore_dimension_ideal(phi, 1, 3**level) == menger_dimension``.

    Examples
    --------
    >>> from fractalpore import fractals
    >>> s = fractals.menger_sponge(2)
    >>> s.shape, int(s.sum())
    ((9, 9, 9), 400)
    """
    level = check_int("level", level, 0, 6)
    n = 3**level
    idx = np.arange(n)
    keep = np.ones((n, n, n), dtype=bool)
    for _ in range(level):
        middle = (idx % 3 == 1).astype(np.int8)
        # a sub-cube is removed when its position is central along at least two axes
        keep &= middle[:, None, None] + middle[None, :, None] + middle[None, None, :] < 2
        idx = idx // 3
    return keep


def pore_dimension_ideal(phi, r_min, r_max):
    """Pore fractal dimension of an ideal fractal medium, Yu & Li (PAPER Eq. 33).

    D = 3 - ln(phi) / ln(r_min / r_max).

    Parameters
    ----------
    phi : float or array_like
        Porosity, in (0, 1].
    r_min, r_max : float or array_like
        Smallest and largest pore size, same unit, 0 < r_min < r_max.

    Returns
    -------
    float or ndarray
        The dimension, in [0, 3] when phi >= r_min^3 / r_max^3 (a float for scalar input).

    Examples
    --------
    >>> from fractalpore import fractals
    >>> round(fractals.pore_dimension_ideal((20 / 27) ** 4, 1, 81), 12) == round(fractals.menger_dimension, 12)
    True
    """
    scalar = all(np.ndim(v) == 0 for v in (phi, r_min, r_max))
    if scalar:
        phi = check_real("phi", phi, 0.0, 1.0, low_inclusive=False)
        r_min = check_real("r_min", r_min, 0.0, low_inclusive=False)
        r_max = check_real("r_max", r_max, 0.0, low_inclusive=False)
    else:
        phi = as_finite_array("phi", phi)
        r_min = as_finite_array("r_min", r_min)
        r_max = as_finite_array("r_max", r_max)
        if not ((phi > 0) & (phi <= 1)).all():
            raise ValueError("`phi` must lie in (0, 1]")
        if not (r_min > 0).all():
            raise ValueError("`r_min` must be > 0")
    if not np.all(np.asarray(r_min) < np.asarray(r_max)):
        raise ValueError(f"`r_min` must be smaller than `r_max`, got r_min={r_min!r}, r_max={r_max!r}")
    d = 3.0 - np.log(phi) / np.log(np.divide(r_min, r_max))
    return float(d) if scalar else d
