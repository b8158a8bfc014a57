"""Matplotlib figures used by the examples and reports; never imported by the core."""

from ._images import image_slice

__all__: list[str] = ["image_slice"]
