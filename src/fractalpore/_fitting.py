"""Pieces shared by every curve fit in the library (porosity law, Weibull, SWCC, empirical laws)."""

from __future__ import annotations

import numpy as np

__all__ = ["FitError", "r_squared"]


class FitError(RuntimeError):
    """A fit that did not converge or whose data cannot determine its parameters.

    Raised instead of returning NaN parameters; the message says what went wrong and what
    to try.
    """


def r_squared(y: np.ndarray, y_fit: np.ndarray) -> float:
    """Coefficient of determination 1 - SS_res / SS_tot on the untransformed data.

    For data with no spread (SS_tot at round-off of the data's magnitude: [0.4, 0.4, 0.4] has
    SS_tot = 1e-33, not 0) the value is 1.0 when the fit reproduces the data to round-off and
    0.0 otherwise, instead of a division by (nearly) zero.
    """
    y = np.asarray(y, dtype=np.float64)
    y_fit = np.asarray(y_fit, dtype=np.float64)
    ss_res = float(np.sum((y - y_fit) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    round_off = (1e-12 * max(float(np.max(np.abs(y))), 1.0)) ** 2 * y.size
    if ss_tot <= round_off:
        return 1.0 if ss_res <= round_off else 0.0
    return 1.0 - ss_res / ss_tot
