"""Plotting helpers (matplotlib). Each takes ``ax=None`` and returns the axes; none of
them touches global state such as ``rcParams``."""

from gridbot.plots.raster import raster

__all__ = ["raster"]
