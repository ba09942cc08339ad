//! The Wendland (1995) C4 kernel, support `2h`.
//!
//! With `q = r / h` the shape is Wendland's function `psi_{3,2}` rescaled to support 2,
//!
//! ```text
//! f(q) = (1 - q/2)^6 (35/12 q^2 + 3 q + 1)    for 0 <= q < 2
//!        0                                    for q >= 2
//! ```
//!
//! with derivative `f'(q) = -14/3 q (1 + 5/2 q) (1 - q/2)^5`, and
//! `W(r, h) = sigma_D / h^D f(r / h)` with `sigma_1 = 27/32`, `sigma_2 = 9/(4 pi)` and
//! `sigma_3 = 495/(256 pi)`.
//!
//! Choice of shape in 1D: as for [`WendlandC2`](super::WendlandC2), the trait's `shape(q)` does
//! not depend on the dimension, so `psi_{3,2}` (positive definite in 1, 2 and 3 dimensions) is
//! used in every dimension instead of the lower-degree 1D function `psi_{2,2}`, with the 1D
//! normalisation `27/32` that makes it integrate to one.
//!
//! It shares the Wendland kernels' immunity to the pairing instability and is smoother than
//! the C2 kernel (four continuous derivatives), which pays off at the larger neighbour counts
//! (about 200 in 3D) where its smoothing error becomes smaller than C2's. Choose it for
//! high-resolution runs with many neighbours per particle.
//!
//! # References
//!
//! - H. Wendland (1995), "Piecewise polynomial, positive definite and compactly supported radial
//!   functions of minimal degree", *Advances in Computational Mathematics* 4(1), 389-396.
//! - W. Dehnen and H. Aly (2012), "Improving convergence in smoothed particle hydrodynamics
//!   simulations without pairing instability", *Monthly Notices of the Royal Astronomical
//!   Society* 425(2), 1068-1082.

use std::f64::consts::PI;

use super::Kernel;
use crate::types::Real;

/// The Wendland C4 kernel `(1 - q/2)^6 (35/12 q^2 + 3 q + 1)` (Wendland 1995), support `2h`, in
/// every dimension.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC4;

impl Kernel for WendlandC4 {
    const NAME: &'static str = "wendland-c4";
    const SUPPORT: Real = 2.0;

    #[inline(always)]
    fn shape(q: Real) -> Real {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            t2 * t2 * t2 * (1.0 + q * (3.0 + q * (35.0 / 12.0)))
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn shape_derivative(q: Real) -> Real {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            -(14.0 / 3.0) * q * (1.0 + 2.5 * q) * t2 * t2 * t
        } else {
            0.0
        }
    }

    fn normalisation(dim: usize) -> Real {
        match dim {
            1 => 27.0 / 32.0,
            2 => 9.0 / (4.0 * PI),
            3 => 495.0 / (256.0 * PI),
            _ => panic!("WendlandC4::normalisation: dimension must be 1, 2 or 3, got {dim}"),
        }
    }
}
