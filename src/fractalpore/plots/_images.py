"""Slices of pore images."""

from __future__ import annotations

import numpy as np

__all__ = ["image_slice"]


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
