"""Box sizes and log-log fits shared by box counting, lacunarity and succolarity."""

from __future__ import annotations

import numbers

import numpy as np

from .._fitting import FitError, r_squared
from .._validation import check_int, check_real

__all__ = ["scaling_range"]


def power_of_two_sizes(shape, name: str = "im") -> np.ndarray:
    """Box sides 1, 2, 4, ... up to half the smallest side of ``shape`` (the DESIGN default)."""
    top = min(shape) // 2
    if top < 2:
        raise ValueError(
            f"`{name}` of shape {tuple(shape)} is too small for the default box sizes: the smallest "
            "side must be >= 4 voxels (sizes 1, 2, ... up to half of it); pass `sizes` explicitly"
        )
    return 2 ** np.arange(int(np.log2(top)) + 1, dtype=np.int64)


def as_sizes(sizes, high: int, name: str = "sizes", min_count: int = 1) -> np.ndarray:
    """Box sides as a sorted int64 array of distinct integers in [1, high]."""
    if isinstance(sizes, numbers.Integral) and not isinstance(sizes, bool):
        sizes = [sizes]
    arr = np.asarray(sizes)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"`{name}` must be a non-empty 1-D sequence of box sides, got shape {arr.shape}")
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"`{name}` must hold integers (box sides in voxels), got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.floating) and not (np.isfinite(arr).all() and (arr == np.round(arr)).all()):
        raise TypeError(f"`{name}` must hold whole numbers (box sides in voxels), got {arr.tolist()}")
    arr = arr.astype(np.int64)
    if arr.min() < 1 or arr.max() > high:
        raise ValueError(f"`{name}` must lie in [1, {high}] voxels for this image, got {arr.tolist()}")
    out = np.unique(arr)
    if out.size != arr.size:
        raise ValueError(f"`{name}` must not repeat a size, got {arr.tolist()}")
    if out.size < min_count:
        raise ValueError(f"`{name}` must hold at least {min_count} distinct sizes, got {arr.tolist()}")
    return out


def loglog_line(x, y) -> tuple[float, float, float]:
    """Least-squares line ln y = slope ln x + intercept: (slope, intercept, r2 on ln y)."""
    lx = np.log(np.asarray(x, dtype=np.float64))
    ly = np.log(np.asarray(y, dtype=np.float64))
    slope, intercept = np.polyfit(lx, ly, 1)
    return float(slope), float(intercept), r_squared(ly, slope * lx + intercept)


def scaling_range(sizes, values, *, min_points: int = 3, tolerance: float = 0.02) -> tuple[int, int]:
    """The widest run of box sizes over which ``values`` follow one power law (Eq. 32).

    The study takes the box-counting dimension as "the slope of the linear part within the
    cutoff lengths in the log-log plot"; this helper finds that part from the data.  Among all
    runs of at least ``min_points`` consecutive sizes it returns the one with the most points
    whose least-squares line in (ln size, ln value) passes within ``tolerance`` of every point
    (a residual of 0.02 is a 2 % deviation of the value); ties go to the smaller largest
    residual.  Below the smallest feature and above the largest the local slope bends, and
    those sizes fall out.

    Parameters
    ----------
    sizes : 1-D array of int
        Box sides in voxels, distinct (any order).
    values : 1-D array of float
        Positive values at those sizes (box counts, lacunarity, ...).
    min_points : int
        Fewest sizes a run may have, >= 2 (default 3: two points are always on a line).
    tolerance : float
        Largest residual in ln(value) allowed anywhere in the run, > 0.

    Returns
    -------
    (int, int)
        The smallest and largest size of the run, in voxels; pass it as ``fit_range``.

    Raises
    ------
    FitError
        When no run of ``min_points`` sizes is straight within ``tolerance``.

    Examples
    --------
    >>> import numpy as np
    >>> from fractalpore import metrics
    >>> s = np.array([1, 2, 4, 8, 16, 32])
    >>> n = 1e6 / s**3.0
    >>> n[-1] = 100.0                       # a power law up to 16, then the curve bends
    >>> metrics.scaling_range(s, n)
    (1, 16)
    """
    sizes = np.asarray(sizes)
    values = np.asarray(values, dtype=np.float64)
    if sizes.ndim != 1 or values.shape != sizes.shape:
        raise ValueError(f"`sizes` and `values` must be 1-D of the same length, got {sizes.shape} and {values.shape}")
    min_points = check_int("min_points", min_points, 2)
    tolerance = check_real("tolerance", tolerance, 0.0, low_inclusive=False)
    if not (np.isfinite(values).all() and (values > 0).all()):
        raise ValueError("`values` must be finite and > 0 (they are taken in logarithms)")
    if sizes.size < min_points:
        raise ValueError(f"`sizes` has {sizes.size} entries, fewer than `min_points` = {min_points}")
    order = np.argsort(sizes)
    s = sizes[order]
    if np.any(np.diff(s) <= 0) or s[0] <= 0:
        raise ValueError(f"`sizes` must be distinct positive box sides, got {sizes.tolist()}")
    lx = np.log(s.astype(np.float64))
    ly = np.log(values[order])
    best = None
    n = s.size
    for width in range(n, min_points - 1, -1):
        for i in range(n - width + 1):
            x, y = lx[i : i + width], ly[i : i + width]
            slope, intercept = np.polyfit(x, y, 1)
            worst = float(np.max(np.abs(y - (slope * x + intercept))))
            if worst <= tolerance and (best is None or worst < best[0]):
                best = (worst, i, i + width - 1)
        if best is not None:
            return int(s[best[1]]), int(s[best[2]])
    raise FitError(
        f"no run of {min_points} or more consecutive sizes follows a power law within a residual of "
        f"{tolerance:g} in ln(value); raise `tolerance`, lower `min_points`, or give `fit_range` yourself"
    )
