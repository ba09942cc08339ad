//! The one place that defines the scalar, vector and tensor types of the solver.
//!
//! The spatial dimension is the const generic `D` (1, 2 or 3) everywhere, never a Cargo feature.

/// The floating-point type of every physical quantity.
pub type Real = f64;

/// A point or vector in `D` dimensions.
pub type Vector<const D: usize> = nalgebra::SVector<Real, D>;

/// A `D` x `D` tensor (velocity gradient, stress).
pub type Matrix<const D: usize> = nalgebra::SMatrix<Real, D, D>;

/// `diag(m, I)`: the `D x D` matrix `m` as a 3 x 3 one with ones beyond `D`, which has the same
/// determinant and inverts (or pseudo-inverts) block by block. nalgebra has no determinant or
/// eigenvalues for a generic size; this is how the solver gets them.
#[inline]
pub fn padded<const D: usize>(m: &Matrix<D>) -> nalgebra::Matrix3<Real> {
    let mut p = nalgebra::Matrix3::<Real>::identity();
    p.fixed_view_mut::<D, D>(0, 0).copy_from(m);
    p
}

/// The top-left `D x D` block of a 3 x 3 matrix (the inverse of [`padded`]).
#[inline]
pub fn block<const D: usize>(m: &nalgebra::Matrix3<Real>) -> Matrix<D> {
    m.fixed_view::<D, D>(0, 0).into_owned()
}
