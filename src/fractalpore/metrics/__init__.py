"""Metrics of 3D pore images (bool arrays, True = pore, axes x, y, z).

Each function takes the image first and returns a number or a frozen result dataclass.
"""

from ._porosity import porosity, porosity_profile

__all__ = ["porosity", "porosity_profile"]
