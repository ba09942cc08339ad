"""Exact solutions to validate against: the exact Riemann solver of the project (Toro 2009,
chapter 4), the same code the Rust validation tests use.

``sod(x, t)`` samples Sod's shock tube (or any ideal-gas Riemann problem given ``left``,
``right``, ``gamma`` and ``x0``); ``star()`` gives its star region.
"""

from ._sph import sod, star

__all__ = ["sod", "star"]
