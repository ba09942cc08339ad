//! The quintic B-spline kernel of Morris (1996), support `3h`.
//!
//! With `q = r / h` the shape is
//!
//! ```text
//! f(q) = (3 - q)^5 - 6 (2 - q)^5 + 15 (1 - q)^5    for 0 <= q < 1
//!        (3 - q)^5 - 6 (2 - q)^5                   for 1 <= q < 2
//!        (3 - q)^5                                 for 2 <= q < 3
//!        0                                         for q >= 3
//! ```
//!
//! and `W(r, h) = sigma_D / h^D f(r / h)` with `sigma_1 = 1/120`, `sigma_2 = 7/(478 pi)` and
//! `sigma_3 = 1/(120 pi)`. (The value `3/(359 pi)` found in some texts for 3D does not normalise
//! this shape; `1/(120 pi)` does, as the `kernel_identities` tests check by quadrature.)
//!
//! It is four times continuously differentiable and approximates a Gaussian closely, so it gives
//! smoother, more accurate estimates than the cubic spline at the price of a wider support
//! (`3h`, hence about 3.4 times more neighbours in 3D at equal `h`). Like every B-spline it
//! suffers from the pairing instability at large neighbour counts. Choose it when accuracy
//! of gradients matters more than cost, e.g. for viscous or low-Mach flows.
//!
//! # References
//!
//! - J. P. Morris (1996), "A study of the stability properties of smooth particle
//!   hydrodynamics", *Publications of the Astronomical Society of Australia* 13(1), 97-102.
//! - J. P. Morris, P. J. Fox and Y. Zhu (1997), "Modeling low Reynolds number incompressible
//!   flows using SPH", *Journal of Computational Physics* 136(1), 214-226.

use std::f64::consts::PI;

use super::Kernel;
use crate::types::Real;

/// The quintic B-spline kernel (Morris 1996), support `3h`.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuinticSpline;

impl Kernel for QuinticSpline {
    const NAME: &'static str = "quintic-spline";
    const SUPPORT: Real = 3.0;

    #[inline(always)]
    fn shape(q: Real) -> Real {
        if q >= 3.0 {
            return 0.0;
        }
        let t3 = 3.0 - q;
        let mut f = t3.powi(5);
        if q < 2.0 {
            let t2 = 2.0 - q;
            f -= 6.0 * t2.powi(5);
            if q < 1.0 {
                let t1 = 1.0 - q;
                f += 15.0 * t1.powi(5);
            }
        }
        f
    }

    #[inline(always)]
    fn shape_derivative(q: Real) -> Real {
        if q >= 3.0 {
            return 0.0;
        }
        let t3 = 3.0 - q;
        let mut df = -5.0 * t3.powi(4);
        if q < 2.0 {
            let t2 = 2.0 - q;
            df += 30.0 * t2.powi(4);
            if q < 1.0 {
                let t1 = 1.0 - q;
                df -= 75.0 * t1.powi(4);
            }
        }
        df
    }

    fn normalisation(dim: usize) -> Real {
        match dim {
            1 => 1.0 / 120.0,
            2 => 7.0 / (478.0 * PI),
            3 => 1.0 / (120.0 * PI),
            _ => panic!("QuinticSpline::normalisation: dimension must be 1, 2 or 3, got {dim}"),
        }
    }
}
