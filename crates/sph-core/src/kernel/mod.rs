//! Smoothing kernels `W(r, h)` with compact support `k h`.
//!
//! A kernel is written once as a dimensionless shape `f(q)`, `q = r / h`, and its derivative;
//! the provided methods add the `D`-dimensional normalisation `sigma_D / h^D` and the gradient
//! `grad_i W_ij = dW/dr (x_i - x_j) / r` of docs/theory.md, section 1.

use crate::types::{Real, Vector};

mod cubic_spline;
mod quintic_spline;
mod wendland_c2;
mod wendland_c4;

pub use cubic_spline::CubicSpline;
pub use quintic_spline::QuinticSpline;
pub use wendland_c2::WendlandC2;
pub use wendland_c4::WendlandC4;

/// A radially symmetric smoothing kernel, normalised in 1, 2 and 3 dimensions.
pub trait Kernel: Copy + Default + Send + Sync + std::fmt::Debug + 'static {
    /// The name used in case files (`simulation.kernel`).
    const NAME: &'static str;
    /// Support radius in units of `h`: `W = 0` for `r >= SUPPORT * h`.
    const SUPPORT: Real;

    /// Dimensionless shape `f(q)`; zero for `q >= SUPPORT`.
    fn shape(q: Real) -> Real;
    /// Derivative `df/dq`; zero at `q = 0` and for `q >= SUPPORT`.
    fn shape_derivative(q: Real) -> Real;
    /// Normalisation `sigma_D` such that `sigma_D / h^D f(r/h)` integrates to one in `dim`
    /// dimensions.
    fn normalisation(dim: usize) -> Real;

    /// `W(r, h)` in `D` dimensions.
    #[inline(always)]
    fn value<const D: usize>(r: Real, h: Real) -> Real {
        Self::normalisation(D) / h.powi(D as i32) * Self::shape(r / h)
    }

    /// `dW/dr (r, h)` in `D` dimensions.
    #[inline(always)]
    fn derivative<const D: usize>(r: Real, h: Real) -> Real {
        Self::normalisation(D) / h.powi(D as i32 + 1) * Self::shape_derivative(r / h)
    }

    /// `grad_i W_ij` for the separation `x_ij = x_i - x_j` with `r = |x_ij|`; zero at `r = 0`.
    #[inline(always)]
    fn gradient<const D: usize>(x_ij: &Vector<D>, r: Real, h: Real) -> Vector<D> {
        if r > 0.0 {
            x_ij * (Self::derivative::<D>(r, h) / r)
        } else {
            Vector::<D>::zeros()
        }
    }
}
