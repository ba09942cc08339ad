//! The Wendland (1995) C2 kernel, support `2h`.
//!
//! With `q = r / h` the shape is Wendland's function `psi_{3,1}` rescaled to support 2,
//!
//! ```text
//! f(q) = (1 - q/2)^4 (2 q + 1)    for 0 <= q < 2
//!        0                        for q >= 2
//! ```
//!
//! and `W(r, h) = sigma_D / h^D f(r / h)` with `sigma_1 = 3/4`, `sigma_2 = 7/(4 pi)` and
//! `sigma_3 = 21/(16 pi)`.
//!
//! Choice of shape in 1D: Wendland's construction gives the lower-degree function
//! `psi_{2,1} = (1 - q/2)^3 (3/2 q + 1)` as the minimal positive-definite C2 function in 1D. The
//! [`Kernel`] trait has a dimension-independent `shape(q)` and only the normalisation depends on
//! the dimension, so this kernel uses `psi_{3,1}` in every dimension (it is positive definite in
//! 1, 2 and 3 dimensions) with the 1D normalisation `3/4` that makes it integrate to one. This
//! follows the common practice of Dehnen and Aly (2012).
//!
//! Wendland kernels have a positive Fourier transform, so unlike the B-splines they are free
//! of the pairing instability at any neighbour count; this lets one raise the neighbour
//! number to reduce the zeroth-order error without particle clumping. The price is a larger
//! density bias than the B-splines at low neighbour counts. Choose it as the robust kernel for
//! large neighbour counts (roughly 50 to 200 neighbours in 3D).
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

/// The Wendland C2 kernel `(1 - q/2)^4 (2 q + 1)` (Wendland 1995), support `2h`, in every
/// dimension.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    const NAME: &'static str = "wendland-c2";
    const SUPPORT: Real = 2.0;

    #[inline(always)]
    fn shape(q: Real) -> Real {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            t2 * t2 * (2.0 * q + 1.0)
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn shape_derivative(q: Real) -> Real {
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            -5.0 * q * t * t * t
        } else {
            0.0
        }
    }

    fn normalisation(dim: usize) -> Real {
        match dim {
            1 => 3.0 / 4.0,
            2 => 7.0 / (4.0 * PI),
            3 => 21.0 / (16.0 * PI),
            _ => panic!("WendlandC2::normalisation: dimension must be 1, 2 or 3, got {dim}"),
        }
    }
}
