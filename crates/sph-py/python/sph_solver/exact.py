"""Exact solutions to validate against, the same code the Rust validation tests use: the exact
Riemann solver of the project (Toro 2009, chapter 4), the Sedov-Taylor blast (Kamm and Timmes
2007), Noh's implosion (Noh 1987) and the Gresho-Chan vortex (Gresho and Chan 1990).

``sod(x, t)`` samples Sod's shock tube (or any ideal-gas Riemann problem given ``left``,
``right``, ``gamma`` and ``x0``); ``star()`` gives its star region. ``sedov(r, t)`` and
``noh(r, t)`` sample a blast and an implosion at radii ``r`` (in 1, 2 or 3 dimensions, with the
shock radius beside the fields); ``gresho(r)`` gives the vortex's azimuthal velocity and pressure.
"""

from ._sph import gresho, noh, sedov, sod, star

__all__ = ["sod", "star", "sedov", "noh", "gresho"]
