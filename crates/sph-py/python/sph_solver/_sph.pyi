"""Type stubs of the native module ``sph_solver._sph`` (re-exported by ``sph_solver`` and
``sph_solver.exact``)."""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, Final, TypedDict, Union, final

import numpy as np
import numpy.typing as npt

__version__: Final[str]
__all__ = [
    "__version__",
    "SphError",
    "CaseError",
    "InstabilityError",
    "Case",
    "Simulation",
    "formulations",
    "kernels",
    "read_snapshot",
    "sod",
    "star",
]

_Path = Union[str, PathLike[str]]
_Floats = npt.NDArray[np.float64]
_Ints = npt.NDArray[np.int32]
_State3 = tuple[float, float, float]

class SphError(Exception):
    """Base class of every error raised by the sph_solver module."""

class CaseError(SphError):
    """A case that cannot be run; the message is the one the ``sph`` command prints."""

    key: str | None
    """The dotted key at fault, where known."""
    line: int | None
    """The line in the case file, where TOML gives it."""

class InstabilityError(SphError):
    """The run became unphysical; the message is the one the ``sph`` command prints."""

    step: int
    time: float
    particle: int
    """Index of the first bad particle."""
    reason: str

class _Diagnostics(TypedDict):
    """Conserved quantities of the evolving particles (``Simulation.diagnostics()``)."""

    mass: float
    momentum: _Floats
    kinetic_energy: float
    internal_energy: float
    total_energy: float
    time: float
    step: int

@final
class Case:
    """A simulation case: what the TOML case files of the ``sph`` command describe.

    Validated when made and after each ``set``, with the CLI's checks and messages.
    """

    @staticmethod
    def from_toml(path: _Path, overrides: Sequence[str] = ()) -> Case:
        """Reads a case file; ``overrides`` are ``key=value`` strings applied as ``--set``."""
    @staticmethod
    def from_str(text: str, overrides: Sequence[str] = ()) -> Case:
        """Parses a case from TOML text; ``overrides`` as in ``from_toml``."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Case:
        """Builds a case from a dict with the layout of a case file."""
    def set(self, key: str, value: str | bool | int | float | Sequence[Any] | None = None) -> None:
        """Sets one value with the keys, parsing and validation of the CLI's ``--set``.

        ``case.set("simulation.formulation", "moving-frame-form2")``, or ``case.set("key=value")``.
        A str value is read as the text after ``=`` of ``--set``. Raises ``CaseError``.
        """
    def to_toml(self) -> str:
        """The case as TOML text (what the CLI writes as ``run.toml``)."""
    def to_dict(self) -> dict[str, Any]:
        """The case as a dict with the layout of a case file (defaults filled in)."""
    def copy(self) -> Case:
        """A copy of this case."""
    @property
    def output_times(self) -> list[float]:
        """The output times, increasing, ending with ``simulation.end_time``."""
    def __eq__(self, other: object, /) -> bool: ...
    def __copy__(self) -> Case: ...
    def __deepcopy__(self, memo: Any) -> Case: ...

@final
class Simulation:
    """A running simulation of a case (a copy of it).

    ``step()`` and ``run()`` release the GIL and stop with ``KeyboardInterrupt`` on Ctrl-C.
    State properties return copies as numpy arrays; ``velocity`` can be assigned.
    """

    def __new__(cls, case: Case) -> Simulation:
        """Sets up the particles of ``case`` (raises ``CaseError`` if it cannot be run)."""
    def step(self) -> None:
        """Takes one step of the stable size ``dt``; raises ``InstabilityError``."""
    def run(
        self,
        until: float | None = None,
        callback: Callable[[Simulation], bool | None] | None = None,
        every: float | None = None,
    ) -> bool:
        """Advances through the output times up to ``until`` (default: the end time), as the CLI.

        ``callback(sim)`` is called at each output time (the case's, or the multiples of
        ``every``); returning False stops the run. Returns True if ``until`` was reached.
        """
    @property
    def time(self) -> float:
        """Simulated time."""
    @property
    def step_count(self) -> int:
        """Steps taken so far."""
    @property
    def dt(self) -> float:
        """The stable time step of the next ``step()``."""
    @property
    def dimension(self) -> int:
        """Spatial dimension D."""
    @property
    def formulation(self) -> str:
        """Name of the SPH formulation."""
    @property
    def kernel(self) -> str:
        """Name of the smoothing kernel."""
    @property
    def active_count(self) -> int:
        """Number of evolving particles (they come first; boundary particles follow)."""
    @property
    def case(self) -> Case:
        """A copy of the case the simulation was built from."""
    def __len__(self) -> int:
        """Number of particles N, boundary particles included."""
    @property
    def position(self) -> _Floats:
        """Positions, N x D."""
    @property
    def velocity(self) -> _Floats:
        """Velocities at the current time, N x D; assign an N x D array-like to set them."""
    @velocity.setter
    def velocity(self, value: npt.ArrayLike) -> None: ...
    @property
    def density(self) -> _Floats:
        """Densities, N."""
    @property
    def pressure(self) -> _Floats:
        """Pressures (without artificial viscosity), N."""
    @property
    def mass(self) -> _Floats:
        """Masses, N."""
    @property
    def internal_energy(self) -> _Floats:
        """Specific internal energies, N."""
    @property
    def smoothing_length(self) -> _Floats:
        """Smoothing lengths, N."""
    @property
    def body(self) -> _Ints:
        """Body index of each particle, N."""
    @property
    def stress(self) -> _Floats | None:
        """Cauchy stress, N x D x D, in scenes with strength; None in gas scenes."""
    @property
    def plastic_strain(self) -> _Floats | None:
        """Equivalent plastic strain, N, in scenes with strength; None in gas scenes."""
    @property
    def viscosity_alpha(self) -> _Floats | None:
        """Each particle's Monaghan alpha under the viscosity switch, N; None where it is off."""
    @property
    def von_mises(self) -> _Floats | None:
        """Von Mises equivalent stress, N, in scenes with strength; None in gas scenes."""
    def state(self) -> dict[str, Any]:
        """Every state array and the header values, with the keys of ``read_snapshot``."""
    def diagnostics(self) -> _Diagnostics:
        """Mass, momentum, kinetic/internal/total energy of the evolving particles."""
    def write_snapshot(self, path: _Path, compress: bool | None = None) -> None:
        """Writes an HDF5 snapshot in the layout of the CLI's ``snapshot_NNNN.h5``."""

def formulations() -> list[str]:
    """The names of the SPH formulations."""

def kernels() -> list[str]:
    """The names of the smoothing kernels."""

def read_snapshot(path: _Path) -> dict[str, Any]:
    """Reads a snapshot: one array per ``/particles`` dataset, and the root attributes."""

class _Sampled(TypedDict):
    density: float | _Floats
    velocity: float | _Floats
    pressure: float | _Floats
    internal_energy: float | _Floats

class _Star(TypedDict):
    pressure: float
    velocity: float
    density_left: float
    density_right: float

def sod(
    x: float | npt.ArrayLike,
    t: float,
    left: _State3 = (1.0, 0.0, 1.0),
    right: _State3 = (0.125, 0.0, 0.1),
    gamma: float = 1.4,
    x0: float = 0.5,
) -> _Sampled:
    """The exact solution at ``x`` (float or array) and time ``t``; Sod's tube by default.

    A dict with ``density``, ``velocity``, ``pressure``, ``internal_energy`` of the shape of ``x``.
    """

def star(
    left: _State3 = (1.0, 0.0, 1.0),
    right: _State3 = (0.125, 0.0, 0.1),
    gamma: float = 1.4,
) -> _Star:
    """The star region (``pressure``, ``velocity``, ``density_left``, ``density_right``)."""
