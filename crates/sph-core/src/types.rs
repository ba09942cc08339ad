//! The one place that defines the scalar, vector and tensor types of the solver.
//!
//! The spatial dimension is the const generic `D` (1, 2 or 3) everywhere, never a Cargo feature.

/// The floating-point type of every physical quantity.
pub type Real = f64;

/// A point or vector in `D` dimensions.
pub type Vector<const D: usize> = nalgebra::SVector<Real, D>;

/// A `D` x `D` tensor (velocity gradient, stress).
pub type Matrix<const D: usize> = nalgebra::SMatrix<Real, D, D>;
