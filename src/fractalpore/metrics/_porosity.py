"""Porosity of a pore image."""

from __future__ import annotations

import numpy as np

from .._validation import as_bool_image, check_int

__all__ = ["porosity", "porosity_profile"]


def porosity(im) -> float:
    """Fraction of pore voxels (True) in a 3D image.

    The count is accumulated in 64-bit integers, so images with more than 2^31 voxels are
    counted exactly.

    Examples
    --------
    >>> import numpy as np
    >>> from fractalpore import metrics
    >>> im = np.zeros((4, 4, 4), bool); im[:2] = True
    >>> metrics.porosity(im)
    0.5
    """
    im = as_bool_image(im)
    return float(np.count_nonzero(im)) / im.size


def porosity_profile(im, axis: int = 2) -> np.ndarray:
    """Porosity of each slice normal to ``axis`` (default z): shape (im.shape[axis],).

    Use it to see the wall layering near the floor and the free surface of a settled bed.
    """
    im = as_bool_image(im)
    axis = check_int("axis", axis, 0, 2)
    other = tuple(k for k in range(3) if k != axis)
    return np.count_nonzero(im, axis=other) / (im.size / im.shape[axis])
