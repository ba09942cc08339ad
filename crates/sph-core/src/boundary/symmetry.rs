//! Symmetry planes: axis-aligned mirrors, at most two per axis (a slab between them), with the
//! material on one side of each. A particle near a plane meets the mirror images of its
//! neighbours (its own included): position reflected, the normal velocity reversed, and every
//! tensor `T` as `M T M`, `M` the reflection, which reverses the shear components across the
//! plane (`T_xy` for a plane normal to x) and keeps the normal ones. That is the state of the
//! missing half of a symmetric problem, so the half alone computes what the whole would.
//!
//! As for periodic axes ([`super::periodic`]) the images are not particles: the neighbour list
//! holds an image as its particle's index with the mirrored axes in the top bits
//! ([`MIRROR_SHIFT`]), and the pair loop reflects `x_j`, `v_j` and, through [`reflect`], the
//! tensors a term reads of `j`. A plane is found for each pair from particle `i`'s position: the
//! plane nearest to `x_i` along each mirrored axis.
//!
//! # References
//! - Libersky L D, Petschek A G, Carney T C, Hipp J R, Allahdadi F A, High strain Lagrangian
//!   hydrodynamics, *J. Comput. Phys.* 109 (1993) 67-75: reflected ghost particles at symmetry
//!   planes.

use crate::types::{Matrix, Real, Vector};

/// The bit of a neighbour-list entry where its mirrored axes start (one bit per axis): an entry
/// is `j | mask << MIRROR_SHIFT`, so a list with planes holds fewer than `2^29` particles.
pub const MIRROR_SHIFT: u32 = 29;

/// The index bits of a neighbour-list entry.
pub const INDEX_MASK: u32 = (1 << MIRROR_SHIFT) - 1;

/// The symmetry planes of a scene: along axis `a`, `lower[a]` (material above it) and
/// `upper[a]` (material below it), each optional.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mirrors<const D: usize> {
    lower: [Option<Real>; D],
    upper: [Option<Real>; D],
}

impl<const D: usize> Mirrors<D> {
    /// The planes `lower` and `upper` along each axis, or `None` where there is none.
    pub fn new(lower: [Option<Real>; D], upper: [Option<Real>; D]) -> Option<Self> {
        (lower.iter().chain(&upper).any(Option::is_some)).then_some(Self { lower, upper })
    }

    /// The two planes along axis `a`, `(lower, upper)`, where it has both (the bodies between).
    pub fn slab(&self, a: usize) -> Option<(Real, Real)> {
        self.lower[a].zip(self.upper[a])
    }

    /// The plane along axis `a` nearest to `x` (`None` where the axis has none).
    #[inline(always)]
    pub fn nearest(&self, x: &Vector<D>, a: usize) -> Option<Real> {
        match (self.lower[a], self.upper[a]) {
            (Some(lo), Some(hi)) => Some(if x[a] - lo <= hi - x[a] { lo } else { hi }),
            (lo, hi) => lo.or(hi),
        }
    }

    /// `y` reflected across the planes nearest to `x` along the axes of `mask` (bit `a`: axis
    /// `a`).
    #[inline(always)]
    pub fn reflect_point(&self, mask: u32, x: &Vector<D>, mut y: Vector<D>) -> Vector<D> {
        for a in 0..D {
            if mask & (1 << a) != 0 {
                if let Some(p) = self.nearest(x, a) {
                    y[a] = 2.0 * p - y[a];
                }
            }
        }
        y
    }

    /// Calls `f(y, mask)` for each mirror image `y` of `x` across the planes within `radius` of
    /// it (every non-empty set of such axes, the plane of each the nearest): where the neighbour
    /// search looks for the neighbours whose images `x` meets.
    #[inline]
    pub fn for_each_image(&self, x: &Vector<D>, radius: Real, mut f: impl FnMut(Vector<D>, u32)) {
        let mut near = 0u32;
        for a in 0..D {
            if self.nearest(x, a).is_some_and(|p| (x[a] - p).abs() < radius) {
                near |= 1 << a;
            }
        }
        // Every non-empty subset of the near axes.
        let mut mask = near;
        while mask != 0 {
            f(self.reflect_point(mask, x, *x), mask);
            mask = (mask - 1) & near;
        }
    }

    /// Brings a particle that has crossed a plane back: its position reflected into the
    /// material's side and its normal velocity reversed (a reflection, as the mirror image it
    /// met would have done).
    #[inline(always)]
    pub fn fold(&self, x: &mut Vector<D>, v: &mut Vector<D>) {
        for a in 0..D {
            if let Some(lo) = self.lower[a] {
                if x[a] < lo {
                    x[a] = 2.0 * lo - x[a];
                    v[a] = -v[a];
                }
            }
            if let Some(hi) = self.upper[a] {
                if x[a] > hi {
                    x[a] = 2.0 * hi - x[a];
                    v[a] = -v[a];
                }
            }
        }
    }
}

/// `v` seen in the mirror of the axes of `mask`: those components reversed.
#[inline(always)]
pub fn reflect_vector<const D: usize>(mask: u32, mut v: Vector<D>) -> Vector<D> {
    for a in 0..D {
        if mask & (1 << a) != 0 {
            v[a] = -v[a];
        }
    }
    v
}

/// A tensor `T` seen in the mirror of the axes of `mask`: `M T M`, `M = diag(s)`, `s_a = -1`
/// on the mirrored axes: `T_ab` reversed where exactly one of `a`, `b` is mirrored.
#[inline(always)]
pub fn reflect<const D: usize>(mask: u32, t: Matrix<D>) -> Matrix<D> {
    if mask == 0 {
        return t;
    }
    let sign = |a: usize| if mask & (1 << a) != 0 { -1.0 } else { 1.0 };
    Matrix::<D>::from_fn(|a, b| sign(a) * sign(b) * t[(a, b)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_near_a_corner_and_the_reflection_of_tensors() {
        let m = Mirrors::<2>::new([Some(0.0), Some(0.0)], [None, None]).unwrap();
        let mut seen = Vec::new();
        m.for_each_image(&Vector::<2>::new(0.05, 0.02), 0.1, |y, mask| seen.push((y, mask)));
        assert_eq!(seen.len(), 3, "{seen:?}");
        assert!(seen.contains(&(Vector::<2>::new(-0.05, -0.02), 3)));
        assert!(seen.contains(&(Vector::<2>::new(-0.05, 0.02), 1)));
        let mut none = 0;
        m.for_each_image(&Vector::<2>::new(0.5, 0.5), 0.1, |_, _| none += 1);
        assert_eq!(none, 0);
        let t = Matrix::<2>::new(1.0, 2.0, 2.0, 3.0);
        assert_eq!(reflect(1, t), Matrix::<2>::new(1.0, -2.0, -2.0, 3.0));
        assert_eq!(reflect(3, t), t);
        let (mut x, mut v) = (Vector::<2>::new(-0.01, 0.3), Vector::<2>::new(-1.0, 2.0));
        m.fold(&mut x, &mut v);
        assert_eq!((x, v), (Vector::<2>::new(0.01, 0.3), Vector::<2>::new(1.0, 2.0)));
        // A slab: the nearest plane reflects.
        let slab = Mirrors::<1>::new([Some(0.0)], [Some(1.0)]).unwrap();
        assert_eq!(
            slab.reflect_point(1, &Vector::<1>::new(0.9), Vector::<1>::new(0.95)),
            Vector::<1>::new(1.05)
        );
    }
}
