//! Material strength: the deviatoric stress `S` of a solid, updated from the velocity gradient
//! `L` of the particle's own formulation. Materials know nothing about neighbours: they map
//! `(S, eps_p, L, dt)` to the new `(S, eps_p)`.
//!
//! Stress and rate tensors are 3 x 3 in every dimension: a 2D run is in plane strain and a 1D
//! run in uniaxial strain, so the out-of-plane components (`S_zz`, which yields in plane strain)
//! are carried exactly; [`embed`] pads a `D x D` velocity gradient with zeros.

use crate::types::Matrix;

mod hypoelastic;
mod j2_plasticity;

pub use hypoelastic::{jaumann_rate, Hypoelastic};
pub use j2_plasticity::J2Plasticity;

/// A 3 x 3 tensor.
pub type Tensor = Matrix<3>;

/// The `D x D` tensor `a` as a 3 x 3 one, zero beyond `D` (plane or uniaxial strain).
#[inline]
pub fn embed<const D: usize>(a: &Matrix<D>) -> Tensor {
    let mut t = Tensor::zeros();
    for r in 0..D {
        for c in 0..D {
            t[(r, c)] = a[(r, c)];
        }
    }
    t
}

/// The deviatoric part `a - tr(a)/3 I`.
#[inline]
pub fn deviator(a: &Tensor) -> Tensor {
    a - Tensor::identity() * (a.trace() / 3.0)
}

/// The von Mises equivalent of a deviatoric stress, `sqrt(3/2 S:S)`.
#[inline]
pub fn von_mises(s: &Tensor) -> crate::types::Real {
    (1.5 * s.component_mul(s).sum()).sqrt()
}

/// The strength model of a material, chosen once per material at set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Strength {
    /// A fluid: no deviatoric stress.
    None,
    /// Hypoelastic solid.
    Elastic(Hypoelastic),
    /// Elastic-plastic solid (J2, linear hardening).
    Plastic(J2Plasticity),
}

impl Strength {
    /// The shear modulus (zero for a fluid).
    pub fn shear_modulus(&self) -> crate::types::Real {
        match self {
            Strength::None => 0.0,
            Strength::Elastic(m) => m.shear_modulus,
            Strength::Plastic(m) => m.shear_modulus,
        }
    }

    /// The deviatoric stress and plastic strain after `dt` at velocity gradient `l`.
    #[inline]
    pub fn update(
        &self,
        s: &Tensor,
        plastic_strain: crate::types::Real,
        l: &Tensor,
        dt: crate::types::Real,
    ) -> (Tensor, crate::types::Real) {
        match self {
            Strength::None => (Tensor::zeros(), plastic_strain),
            Strength::Elastic(m) => (m.update(s, l, dt), plastic_strain),
            Strength::Plastic(m) => m.update(s, plastic_strain, l, dt),
        }
    }
}
