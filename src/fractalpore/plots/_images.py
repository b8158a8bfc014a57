"""Figures of the report: pore image slices and the capillary SWCC implied by the pore sizes."""

from __future__ import annotations

import numpy as np

__all__ = ["image_slice", "capillary_swcc_plot"]


def image_slice(im, axis: int = 2, index: int | None = None, ax=None):
    """Show one slice of a pore image (white = pore, black = solid).

    Parameters
    ----------
    im : ndarray of bool, shape (nx, ny, nz)
    axis : int
        Axis normal to the slice (default 2: a horizontal z slice).
    index : int, optional
        Slice index (default the middle).
    ax : matplotlib Axes, optional
    """
    import matplotlib.pyplot as plt

    im = np.asarray(im)
    index = im.shape[axis] // 2 if index is None else index
    plane = np.take(im, index, axis=axis)
    ax = ax or plt.gca()
    ax.imshow(plane.T, origin="lower", cmap="gray", interpolation="nearest")
    names = [n for k, n in enumerate("xyz") if k != axis]
    ax.set_xlabel(f"{names[0]} (voxels)")
    ax.set_ylabel(f"{names[1]} (voxels)")
    ax.set_title(f"{'xyz'[axis]} = {index}")
    return ax


def capillary_swcc_plot(curve, ax=None):
    """Effective saturation against suction (kPa, log axis) of a Young-Laplace drying curve.

    Parameters
    ----------
    curve : fractalpore.swcc.CapillarySWCC
    ax : matplotlib Axes, optional
    """
    import matplotlib.pyplot as plt

    ax = ax or plt.gca()
    ax.step(curve.psi_pa / 1e3, curve.saturation, where="post")
    ax.set_xscale("log")
    ax.set_xlabel("suction $\\psi$ (kPa)")
    ax.set_ylabel("effective saturation $S_e$")
    ax.set_ylim(0, 1.02)
    return ax
