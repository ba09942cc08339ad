//! The M4 cubic B-spline kernel of Monaghan and Lattanzio (1985), support `2h`.
//!
//! With `q = r / h` the shape is
//!
//! ```text
//! f(q) = 1 - 3/2 q^2 + 3/4 q^3    for 0 <= q < 1
//!        1/4 (2 - q)^3            for 1 <= q < 2
//!        0                        for q >= 2
//! ```
//!
//! and `W(r, h) = sigma_D / h^D f(r / h)` with `sigma_1 = 2/3`, `sigma_2 = 10/(7 pi)` and
//! `sigma_3 = 1/pi`.
//!
//! It is the classical SPH kernel: cheap (a cubic polynomial on two pieces), twice continuously
//! differentiable, with the smallest support of the kernels offered here, so neighbour lists are
//! short. Its weaknesses are the pairing (clumping) instability when particles carry more
//! than about 60 neighbours in 3D, and a second derivative that is only piecewise linear; choose
//! it for speed and comparison with the literature, and a Wendland kernel when the neighbour
//! count is large.
//!
//! # References
//!
//! - J. J. Monaghan and J. C. Lattanzio (1985), "A refined particle method for astrophysical
//!   problems", *Astronomy and Astrophysics* 149, 135-143.
//! - J. J. Monaghan (1992), "Smoothed particle hydrodynamics", *Annual Review of Astronomy and
//!   Astrophysics* 30, 543-574.

use std::f64::consts::PI;

use super::Kernel;
use crate::types::Real;

/// The M4 cubic B-spline kernel (Monaghan & Lattanzio 1985), support `2h`.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    const NAME: &'static str = "cubic-spline";
    const SUPPORT: Real = 2.0;

    #[inline(always)]
    fn shape(q: Real) -> Real {
        if q < 1.0 {
            1.0 + q * q * (-1.5 + 0.75 * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            0.25 * t * t * t
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn shape_derivative(q: Real) -> Real {
        if q < 1.0 {
            q * (-3.0 + 2.25 * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -0.75 * t * t
        } else {
            0.0
        }
    }

    fn normalisation(dim: usize) -> Real {
        match dim {
            1 => 2.0 / 3.0,
            2 => 10.0 / (7.0 * PI),
            3 => 1.0 / PI,
            _ => panic!("CubicSpline::normalisation: dimension must be 1, 2 or 3, got {dim}"),
        }
    }
}
