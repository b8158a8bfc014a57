"""fractalpore: grain-size fractal packings and their pore structure.

Pack grains whose sizes follow N(>= d) = (d_max/d)^D with a soft-sphere DEM, turn the packing
into a 3D pore image, and measure porosity, box-counting dimension, lacunarity, succolarity,
the pore size distribution by continuous opening, Weibull fits and the soil-water
characteristic curve (Liu & Jeng 2019, Materials 12(13) 2053, and beyond).

Conventions: a pore image is a bool ndarray of shape (nx, ny, nz), True = pore; lengths are in
the user's unit (SI in the DEM); every random step takes ``seed``.
"""

from ._version import __version__
from . import analysis, dem, fit, fractals, io, metrics, study, swcc, theory
from ._fitting import FitError
from .grains import FractalGradation, Groups
from .pack import deposit, pack
from .packing import Packing
from .voxel import voxelize

__all__ = [
    "__version__",
    "FitError",
    "FractalGradation",
    "Groups",
    "Packing",
    "pack",
    "deposit",
    "voxelize",
    "analysis",
    "dem",
    "fit",
    "fractals",
    "io",
    "metrics",
    "study",
    "swcc",
    "theory",
]
