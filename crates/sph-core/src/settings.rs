//! A run's settings: the numerical choices the integrator and the schemes read (the Courant
//! number, the viscosity, the energy equation, the options' pair terms), their defaults, and the
//! energy guard. A leaf of the crate: the schemes and the integrator import it, and it imports
//! only the models its settings name, so the case parser, the schemes and the integrator can all
//! read it without importing each other.

use crate::artificial_stress::ArtificialStress;
use crate::conductivity::Conductivity;
use crate::hourglass::{Hourglass, HourglassStiffness};
use crate::terms::Xsph;
use crate::types::Real;
use crate::viscosity::{MorrisMonaghan, Viscosity, VonNeumannRichtmyer};

/// Which discrete energy equation a run integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnergyForm {
    /// `de_i/dt = (1/rho_i) (sigma_i - q_i I) : D_i` with the formulation's own `D_i`,
    /// integrated with the time-centred pressure.
    #[default]
    Formulation,
    /// The symmetric conventional form
    /// `de_i/dt = -1/2 sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2) : (v_ij (x) gW)`.
    Symmetric,
    /// The energy equation dual to the formulation's momentum equation (fluids):
    /// `de_i/dt = P_i sum_j m_j a_ij v_ij . gW` with the momentum equation's own weight `a_ij`
    /// of `P_i` ([`crate::terms::CompatibleWork`]), integrated with the time-centred pressure.
    /// The pairs' work is then exactly the kinetic energy they lose (as with
    /// [`EnergyForm::Symmetric`]), and each particle is paid its own `p dV`.
    Compatible,
}

/// Integration settings of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Courant number `C` of the stable step.
    pub courant: Real,
    /// The energy equation.
    pub energy: EnergyForm,
    /// A fluid's density is the summation density at each step's new positions instead of the
    /// continuity equation's, and the energy equation's `div v` is that density's change.
    pub summation_density: bool,
    /// Artificial viscosity.
    pub viscosity: Viscosity,
    /// Verlet skin of the neighbour list as a fraction of the largest initial kernel radius. It
    /// decides only how often the list is rebuilt, never what the sums add (pairs in the skin
    /// contribute nothing); a thicker skin trades list builds for longer rows (the measured
    /// choice of the default is in docs/performance.md).
    pub skin_fraction: Real,
    /// `Some(eta)`: adapt each active particle's smoothing length to its density,
    /// `h = eta (m / rho)^(1/D)`, capped at [`Settings::smoothing_length_growth`] times its
    /// initial value; `None`: keep the initial `h` (the paper's assumption).
    pub adaptive_smoothing: Option<Real>,
    /// The cap on an adaptive `h` over its initial value (default
    /// [`DEFAULT_SMOOTHING_LENGTH_GROWTH`]). Where the gas empties (a blast's centre),
    /// a capped `h` reaches too few neighbours and the particles there pair.
    pub smoothing_length_growth: Real,
    /// Monaghan's artificial stress against the tensile instability (solid scenes); `None`: off.
    pub artificial_stress: Option<ArtificialStress>,
    /// `Some(f)`: stop the run as unstable once the total energy has grown by more than `f`
    /// times its initial scale (see [`EnergyGuard`]); `None`: off.
    pub energy_growth_limit: Option<Real>,
    /// Correct the kernel gradient after Bonet and Lok (1999), in the velocity gradient and the
    /// momentum equation alike (solid scenes; see [`crate::gradient_correction`]).
    pub gradient_correction: bool,
    /// The hourglass viscosity of [`crate::hourglass`] (solid scenes); `None`: off.
    pub hourglass: Option<Hourglass>,
    /// The hourglass stiffness of [`crate::hourglass`] (solid scenes); `None`: off.
    pub hourglass_stiffness: Option<HourglassStiffness>,
    /// Artificial conductivity ([`crate::conductivity`], fluid scenes); `None`: off.
    pub conductivity: Option<Conductivity>,
    /// The XSPH drift velocity correction ([`crate::terms::xsph`]); `None`: off.
    pub xsph: Option<Xsph>,
    /// The viscosity switch of Morris and Monaghan, with Monaghan's viscosity; `None`: a fixed
    /// `alpha`.
    pub viscosity_switch: Option<MorrisMonaghan>,
    /// The Green strain at which the total-Lagrangian scheme makes the current configuration its
    /// reference ([`crate::scheme::total_lagrangian`]; unused by the others).
    pub rereference_strain: Real,
    /// `Some(f)`: stop the run as unstable once two particles are closer than `f` times their
    /// local spacing ([`crate::pairing`]); `None`: off.
    pub pairing_limit: Option<Real>,
    /// At a neighbour rebuild, re-sort the evolving particles by cell when more than this fraction
    /// of them are out of order ([`crate::particle_order`]); 1 or more: never. Only the run time
    /// depends on it: the sums are the same bit for bit in any storage order.
    pub reorder_threshold: Real,
    /// An axisymmetric (RZ) run: 2D, x the radius `r >= 0` and y the axis, each particle a
    /// ring of mass `2 pi r rho A` ([`crate::terms::axisymmetric`]); the axis is a mirror.
    pub axisymmetric: bool,
}

/// The default cap on an adaptive smoothing length, relative to its initial value
/// ([`Settings::smoothing_length_growth`]). Without a cap a particle that escapes into vacuum
/// grows an unbounded `h`, and since the neighbour grid is sized by the largest `h`, every
/// particle would then search the whole domain (an O(N^2) step).
pub const DEFAULT_SMOOTHING_LENGTH_GROWTH: Real = 3.0;

/// The default of [`Settings::reorder_threshold`] (its measurement is in docs/performance.md).
pub const DEFAULT_REORDER_THRESHOLD: Real = 0.1;

/// The default of [`Settings::rereference_strain`]. (Its measurement is in docs/stability.md.)
pub const DEFAULT_REREFERENCE_STRAIN: Real = 1.0;

/// The default of [`Settings::energy_growth_limit`]: well above the few percent a conservative
/// run drifts, well below what a step past the stability limit gains within a microsecond (the
/// measurements are in docs/stability.md, section 6).
pub const DEFAULT_ENERGY_GROWTH_LIMIT: Real = 0.25;

/// The energy half of the instability detector. A run whose total energy `E` (kinetic plus
/// internal, of the active particles) rises above `E_0 + f S`, with `S` the initial kinetic plus
/// absolute internal energy, is unstable, even while every particle still looks physical: this is
/// how a step too long for the scene shows before anything turns NaN. It applies only where
/// nothing outside the active particles does work: the boundary particles are at rest (rigid
/// walls and contact are conservative). Growth is checked; losses are dissipation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyGuard {
    /// The total energy at the start of the run (or of its resumption).
    pub initial: Real,
    /// The scale `S` the growth is measured in.
    pub scale: Real,
    /// The fraction `f`.
    pub limit: Real,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            courant: 0.6,
            energy: EnergyForm::Formulation,
            summation_density: false,
            viscosity: Viscosity::VonNeumannRichtmyer(VonNeumannRichtmyer::default()),
            skin_fraction: 0.2,
            adaptive_smoothing: None,
            smoothing_length_growth: DEFAULT_SMOOTHING_LENGTH_GROWTH,
            artificial_stress: None,
            energy_growth_limit: Some(DEFAULT_ENERGY_GROWTH_LIMIT),
            gradient_correction: false,
            hourglass: None,
            hourglass_stiffness: None,
            conductivity: None,
            xsph: None,
            viscosity_switch: None,
            rereference_strain: DEFAULT_REREFERENCE_STRAIN,
            pairing_limit: None,
            reorder_threshold: DEFAULT_REORDER_THRESHOLD,
            axisymmetric: false,
        }
    }
}
