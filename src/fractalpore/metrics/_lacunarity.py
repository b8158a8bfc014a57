"""Gliding-box lacunarity of a pore image (Allain & Cloitre 1991; PAPER Eq. 35-36)."""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
from tqdm.auto import tqdm

from .._validation import as_bool_image
from ._scaling import as_sizes

__all__ = ["Lacunarity", "lacunarity"]

# The box mass M <= r^3 is held in int32, so r^3 < 2^31.
_MAX_SIZE = 1290


@dataclass(frozen=True)
class Lacunarity:
    """Gliding-box lacunarity at each box side.

    Attributes
    ----------
    sizes : ndarray of int64
        Box sides r, in voxels, ascending.
    values : ndarray of float64
        Lambda(r) = <M^2> / <M>^2 over all box positions, >= 1.
    mean_mass : ndarray of float64
        <M>, the mean number of pore voxels in a box of side r (equals porosity * r^3).
    """

    sizes: np.ndarray
    values: np.ndarray
    mean_mass: np.ndarray

    def to_dict(self) -> dict:
        return {"sizes": self.sizes.tolist(), "values": self.values.tolist(), "mean_mass": self.mean_mass.tolist()}


def lacunarity(im, sizes, progress: bool = True) -> Lacunarity:
    """Gliding-box lacunarity of the pore space of a 3D image (Eq. 35-36).

    A box of side r is slid over all (nx-r+1)(ny-r+1)(nz-r+1) positions, without wrapping;
    M is the number of pore voxels in the box, and Lambda(r) = <M^2> / <M>^2 = 1 +
    Var(M) / <M>^2 over all positions (the moments Z^(1), Z^(2) of Eq. 35 are these means).

    Parameters
    ----------
    im : ndarray of bool, shape (nx, ny, nz)
        Pore image, True = pore.  Must hold at least one pore voxel.
    sizes : int or sequence of int
        Box sides r in voxels, distinct, 1 <= r <= min(im.shape) (and r <= 1290).
    progress : bool
        Show a progress bar over the sizes (only on a terminal).

    Returns
    -------
    Lacunarity
        sizes, values, mean_mass.

    Notes
    -----
    The sums of M and M^2 are exact integers: M comes from a z-prefix count of the image
    (stored modulo 256, which is exact for box differences up to 255 voxels; modulo 65536
    above), summed over a sliding x window and a sliding y window, so each size costs O(voxels)
    whatever r is.  M^2 is summed in 64 bits per row of positions and the row sums are
    carried in two 32-bit halves, so nothing overflows at 512^3 or far beyond; a shape whose
    single row sum could pass 2^63 is refused.  Lambda is the correctly rounded quotient of
    the exact integers.

    For a Bernoulli field of density p, Lambda(r) = 1 + (1 - p) / (p r^3); for an image that
    is all pore, Lambda = 1.

    Examples
    --------
    >>> import numpy as np
    >>> from fractalpore import metrics
    >>> im = np.zeros((4, 4, 4), bool); im[:2] = True
    >>> lac = metrics.lacunarity(im, [1, 2, 4], progress=False)
    >>> lac.values.round(4).tolist()   # 1/p at r = 1; masses 8, 4 and 0 equally often at r = 2
    [2.0, 1.6667, 1.0]
    """
    im = as_bool_image(im)
    if not im.any():
        raise ValueError("`im` holds no pore voxel (all False): <M> = 0 and the lacunarity is undefined")
    sizes = as_sizes(sizes, min(im.shape))
    nx, ny, nz = im.shape
    for r in sizes.tolist():
        if r > _MAX_SIZE or (nz - r + 1) * r**6 >= 2**63:
            raise ValueError(
                f"box side {r} in `sizes` is too large for exact 64-bit sums at shape {im.shape}: "
                f"keep r <= {_MAX_SIZE} and (nz - r + 1) * r^6 < 2^63"
            )
    # z-prefix counts modulo 2^8 (or 2^16): box differences along z are exact while r < 2^8 (2^16)
    wide = sizes[-1] > 255
    prefix = np.empty((nx, ny, nz + 1), np.uint16 if wide else np.uint8)
    _prefix_z(np.ascontiguousarray(im).view(np.uint8), prefix)
    mask = np.int32(0xFFFF if wide else 0xFF)
    values = np.empty(sizes.size)
    mean_mass = np.empty(sizes.size)
    chunks = nb.get_num_threads()
    for j, r in enumerate(tqdm(sizes.tolist(), desc="lacunarity", disable=None if progress else True)):
        parts = _gliding_moments(prefix, r, mask, min(chunks, nx - r + 1))
        s1 = sum((int(h) << 32) + int(lo) for h, lo in parts[:, :2])
        s2 = sum((int(h) << 32) + int(lo) for h, lo in parts[:, 2:])
        positions = (nx - r + 1) * (ny - r + 1) * (nz - r + 1)
        values[j] = (s2 * positions) / (s1 * s1)  # int / int: correctly rounded
        mean_mass[j] = s1 / positions
    return Lacunarity(sizes, values, mean_mass)


@nb.njit(cache=True, parallel=True)
def _prefix_z(im, out):
    """out[x, y, k] = number of True in im[x, y, :k], modulo the range of out's dtype."""
    nx, ny, nz = im.shape
    for x in nb.prange(nx):
        for y in range(ny):
            s = 0
            out[x, y, 0] = 0
            for k in range(nz):
                s += im[x, y, k]
                out[x, y, k + 1] = s  # the store wraps modulo 2^8 or 2^16


@nb.njit(cache=True, parallel=True)
def _gliding_moments(prefix, r, mask, chunks):
    """Sums of M and M^2 over all box positions, per chunk of x positions, as (hi, lo) 32-bit halves.

    Returns an int64 array (chunks, 4): hi and lo of sum M, hi and lo of sum M^2; the sum is
    hi * 2^32 + lo.  Each chunk keeps ``a[y, k]`` = pore voxels of the column x in [px, px+r),
    z in [k, k+r) at row y, slides it one x slice at a time (add the entering slice, drop the
    leaving one), and slides a window of r rows of ``a`` along y to get M for a whole z row
    of positions.  This is 2 passes over the image per size instead of the 8-corner lookups of
    a summed-volume table, and it needs no int64 table (1 GiB at 512^3): r = 2..64 at 512^3
    run in about 5 s on 2 cores against 13 s for a numpy summed-volume table
    (benchmarks/results/fractal_metrics.md).
    """
    nx, ny, nz1 = prefix.shape
    nz = nz1 - 1
    qx, qy, qz = nx - r + 1, ny - r + 1, nz - r + 1
    out = np.zeros((chunks, 4), np.int64)
    for c in nb.prange(chunks):
        x0 = c * qx // chunks
        x1 = (c + 1) * qx // chunks
        a = np.zeros((ny, qz), np.int32)
        for x in range(x0, x0 + r):
            for y in range(ny):
                arow = a[y]
                p = prefix[x, y]
                for k in range(qz):
                    arow[k] += (np.int32(p[k + r]) - np.int32(p[k])) & mask
        m = np.empty(qz, np.int32)
        hi1 = 0
        lo1 = 0
        hi2 = 0
        lo2 = 0
        for px in range(x0, x1):
            if px > x0:
                for y in range(ny):
                    arow = a[y]
                    pin = prefix[px + r - 1, y]
                    pout = prefix[px - 1, y]
                    for k in range(qz):
                        # int32 casts keep numba's int64 promotion out of the vector lanes
                        arow[k] = np.int32(
                            arow[k]
                            + ((np.int32(pin[k + r]) - np.int32(pin[k])) & mask)
                            - ((np.int32(pout[k + r]) - np.int32(pout[k])) & mask)
                        )
            m[:] = 0
            for y in range(r - 1):
                arow = a[y]
                for k in range(qz):
                    m[k] += arow[k]
            for py in range(qy):
                ain = a[py + r - 1]
                s1 = 0
                s2 = 0
                if py == 0:
                    for k in range(qz):
                        v = np.int32(m[k] + ain[k])
                        m[k] = v
                        s1 += np.int64(v)
                        s2 += np.int64(v) * np.int64(v)
                else:
                    aout = a[py - 1]
                    for k in range(qz):
                        v = np.int32(m[k] + ain[k] - aout[k])
                        m[k] = v
                        s1 += np.int64(v)
                        s2 += np.int64(v) * np.int64(v)
                hi1 += s1 >> 32
                lo1 += s1 & 0xFFFFFFFF
                hi2 += s2 >> 32
                lo2 += s2 & 0xFFFFFFFF
        out[c, 0] = hi1
        out[c, 1] = lo1
        out[c, 2] = hi2
        out[c, 3] = lo2
    return out
