//! Artificial viscosity: the per-particle von Neumann-Richtmyer pressure of the paper and
//! Monaghan's pairwise `Pi_ij`, and the switch that gives each particle its own Monaghan `alpha`.

mod monaghan;
mod switch;
mod von_neumann_richtmyer;

pub use monaghan::Monaghan;
pub use switch::{MorrisMonaghan, SwitchedMonaghan};
pub use von_neumann_richtmyer::VonNeumannRichtmyer;

/// The artificial viscosity a scene uses, chosen once at set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viscosity {
    /// No artificial viscosity: an inviscid scene runs no viscosity code.
    None,
    /// Per-particle bulk viscosity added to the pressure.
    VonNeumannRichtmyer(VonNeumannRichtmyer),
    /// Pairwise viscosity in the momentum and energy equations.
    Monaghan(Monaghan),
}

impl Viscosity {
    /// The von Neumann-Richtmyer model, if it is the one (the schemes' pressure update adds it).
    pub fn von_neumann_richtmyer(&self) -> Option<VonNeumannRichtmyer> {
        match *self {
            Viscosity::VonNeumannRichtmyer(q) => Some(q),
            _ => None,
        }
    }

    /// Monaghan's model, if it is the one (the schemes add it as a pair term).
    pub fn monaghan(&self) -> Option<Monaghan> {
        match *self {
            Viscosity::Monaghan(m) => Some(m),
            _ => None,
        }
    }
}
