"""sph_solver: smoothed particle hydrodynamics for shock and impact physics, from Python.

The solver is the Rust library of the `sph` command, compiled into ``sph_solver._sph``; this package
re-exports it. Typical use::

    import sph_solver as sph
    case = sph.Case.from_toml("cases/sod.toml")
    case.set("simulation.formulation", "moving-frame-form1")
    sim = sph.Simulation(case)
    sim.run()
    x, rho = sim.position[:, 0], sim.density
    exact = sph.exact.sod(x, sim.time)

Errors are subclasses of :class:`SphError`: :class:`CaseError` for a case that cannot be run,
:class:`InstabilityError` for a run that became unphysical.
"""

from ._sph import (
    Case,
    CaseError,
    InstabilityError,
    Simulation,
    SphError,
    __version__,
    formulations,
    kernels,
    read_snapshot,
)
from . import exact

__all__ = [
    "Case",
    "CaseError",
    "InstabilityError",
    "Simulation",
    "SphError",
    "__version__",
    "exact",
    "formulations",
    "kernels",
    "read_snapshot",
]
