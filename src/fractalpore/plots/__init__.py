"""Matplotlib figures used by the examples and reports; never imported by the core."""

__all__: list[str] = []
