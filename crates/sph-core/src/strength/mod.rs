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
