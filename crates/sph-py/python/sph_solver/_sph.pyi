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
    "sedov",
    "noh",
    "gresho",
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
    closest_pair: float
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
    def add_body(
        self,
        name: str,
        material: str,
        position: npt.ArrayLike,
        *,
        velocity: npt.ArrayLike | None = None,
        density: float | npt.ArrayLike | None = None,
        pressure: float | npt.ArrayLike | None = None,
        internal_energy: float | npt.ArrayLike | None = None,
        mass: npt.ArrayLike | None = None,
        volume: npt.ArrayLike | None = None,
        smoothing_length: npt.ArrayLike | None = None,
        spacing: float | None = None,
        boundary: bool = False,
    ) -> None:
        """Adds a body of particles given as arrays, with the checks of a case file's bodies.

        ``position`` is N x D (or N in 1D). ``density`` (required), ``pressure`` and
        ``internal_energy`` are a number for the body or an array of N; ``velocity`` is D numbers
        or N x D; ``mass``, ``volume`` and ``smoothing_length`` are arrays of N. Where not given,
        the energy follows from the pressure through the equation of state, the mass is
        ``volume * density`` (else ``density * spacing**D``) and the smoothing length is
        ``simulation.smoothing_length_factor * spacing``. Raises ``CaseError`` naming the key
        (``bodies[k].position``, ...). ``to_toml()`` writes the body's shape as ``arrays``, without
        the data.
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
    State properties return copies as numpy arrays; ``velocity`` can be assigned, and before
    the first step ``density``, ``internal_energy``, ``pressure`` and ``deviatoric_stress`` too
    (the scene is set up again with them; ``CaseError`` for a wrong shape or sign).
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
        """Densities, N; before the first step, assign an array of N (> 0) to set them."""
    @density.setter
    def density(self, value: npt.ArrayLike) -> None: ...
    @property
    def pressure(self) -> _Floats:
        """Pressures (without artificial viscosity), N; before the first step, assign an array
        of N to set each particle's internal energy from its equation of state."""
    @pressure.setter
    def pressure(self, value: npt.ArrayLike) -> None: ...
    @property
    def mass(self) -> _Floats:
        """Masses, N."""
    @property
    def internal_energy(self) -> _Floats:
        """Specific internal energies, N; before the first step, assign an array of N (>= 0)."""
    @internal_energy.setter
    def internal_energy(self, value: npt.ArrayLike) -> None: ...
    @property
    def smoothing_length(self) -> _Floats:
        """Smoothing lengths, N."""
    @property
    def body(self) -> _Ints:
        """Body index of each particle, N."""
    @property
    def id(self) -> _Ints:
        """Each particle's stable id, N: ``id[k] == k``, as every array is in the order the
        particles were made in, however the solver stores them."""
    @property
    def stress(self) -> _Floats | None:
        """Cauchy stress, N x D x D, in scenes with strength; None in gas scenes."""
    @property
    def deviatoric_stress(self) -> _Floats | None:
        """The 3 x 3 deviatoric stress, N x 3 x 3, in scenes with strength; None in gas scenes.
        Before the first step, assign a symmetric traceless N x 3 x 3 array to pre-stress."""
    @deviatoric_stress.setter
    def deviatoric_stress(self, value: npt.ArrayLike) -> None: ...
    @property
    def plastic_strain(self) -> _Floats | None:
        """Equivalent plastic strain, N, in scenes with a plastic model; None otherwise."""
    @property
    def temperature(self) -> _Floats | None:
        """Temperature, N, in scenes with a thermal model (Johnson-Cook); None otherwise."""
    @property
    def damage(self) -> _Floats | None:
        """Damage, 0 (intact) to 1 (failed), N, in scenes with a damage model; None otherwise."""
    @property
    def active_flaws(self) -> _Floats | None:
        """Flaws each particle has activated, N, in scenes with tensile fracture; None otherwise."""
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

def formulations(fluids: bool = False) -> list[str]:
    """The names of the SPH formulations; with ``fluids=True`` only those that run fluids
    (all but ``total-lagrangian``, which is for solids)."""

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

class _Radial(TypedDict):
    density: float | _Floats
    velocity: float | _Floats
    pressure: float | _Floats
    internal_energy: float | _Floats
    shock_radius: float

class _Vortex(TypedDict):
    velocity: float | _Floats
    pressure: float | _Floats

def sedov(
    r: float | npt.ArrayLike,
    t: float,
    gamma: float = 5.0 / 3.0,
    dimension: int = 2,
    energy: float = 1.0,
    density: float = 1.0,
) -> _Radial:
    """The Sedov-Taylor blast at radii ``r`` and time ``t > 0`` (a line source in 2D).

    A dict with ``density``, ``velocity`` (radial), ``pressure``, ``internal_energy`` of the shape
    of ``r`` and the float ``shock_radius``.
    """

def noh(
    r: float | npt.ArrayLike,
    t: float,
    gamma: float = 5.0 / 3.0,
    dimension: int = 2,
    density: float = 1.0,
    speed: float = 1.0,
) -> _Radial:
    """Noh's implosion at radii ``r`` and time ``t > 0``: fields as ``sedov``'s (velocity < 0 inwards)."""

def gresho(
    r: float | npt.ArrayLike,
    density: float = 1.0,
    central_pressure: float = 5.0,
) -> _Vortex:
    """The Gresho-Chan vortex at radii ``r``: the azimuthal ``velocity`` and the ``pressure``."""
