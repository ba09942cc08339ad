//! A box that is periodic along some axes: the nearest image of a separation, the wrap of a
//! position into the box, and the images of a point near its faces that the neighbour search
//! looks around.
//!
//! Why the nearest image (minimum-image convention) and not ghost particles: a ghost must carry
//! every field a pair term reads from its neighbour (velocity, density, pressure, the stress
//! `sigma C`, the velocity gradient, the artificial stress, the switch's alpha) and be refreshed
//! before each of the step's pair loops, inside every scheme; the nearest image only changes
//! `x_ij`, in the one place every pair loop computes it ([`crate::pair::for_each_pair`]), and in
//! the neighbour search. Its cost is a predictable branch per pair where no axis is periodic and
//! a few subtractions where one is; its one limit is that each pair has one image, so a periodic
//! length must exceed twice the search radius (support plus skin), which the case checks.
//!
//! # References
//! - Allen M P, Tildesley D J, *Computer Simulation of Liquids*, Oxford (1987), section 1.5.2:
//!   periodic boundary conditions and the minimum-image convention.

use crate::types::{Real, Vector};

/// A box periodic along some axes: along a periodic axis `a`, `x` and `x + length[a]` are the
/// same point; along the others nothing changes (their length is infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodic<const D: usize> {
    /// The lower face along each periodic axis (zero along the others).
    lo: Vector<D>,
    /// The period along each axis (infinite along the axes that are not periodic).
    length: Vector<D>,
    /// Half the period.
    half: Vector<D>,
}

impl<const D: usize> Periodic<D> {
    /// The box periodic along each axis `a` with `axes[a] = Some((min, max))`, `min < max`, or
    /// `None` where no axis is periodic.
    pub fn new(axes: [Option<(Real, Real)>; D]) -> Option<Self> {
        if axes.iter().all(Option::is_none) {
            return None;
        }
        let lo = Vector::<D>::from_fn(|a, _| axes[a].map_or(0.0, |(min, _)| min));
        let length = Vector::<D>::from_fn(|a, _| axes[a].map_or(Real::INFINITY, |(min, max)| max - min));
        assert!(length.iter().all(|&l| l > 0.0), "a periodic axis needs min < max");
        Some(Self { lo, length, half: length * 0.5 })
    }

    /// Whether axis `a` is periodic.
    pub fn is_periodic(&self, a: usize) -> bool {
        self.length[a].is_finite()
    }

    /// The faces along axis `a`, `(min, max)`, if it is periodic.
    pub fn faces(&self, a: usize) -> Option<(Real, Real)> {
        self.is_periodic(a).then(|| (self.lo[a], self.lo[a] + self.length[a]))
    }

    /// The shortest period (infinite where no axis is periodic, which [`Periodic::new`] excludes).
    pub fn shortest_length(&self) -> Real {
        self.length.iter().cloned().fold(Real::INFINITY, Real::min)
    }

    /// The nearest image of a separation `d = x_i - x_j`: along each periodic axis the one of
    /// `d + k L` in `[-L/2, L/2]`. A separation of less than one period either way, all that two
    /// wrapped positions can have (less half a skin), needs one shift at most.
    #[inline(always)]
    pub fn image(&self, mut d: Vector<D>) -> Vector<D> {
        for a in 0..D {
            if d[a] > self.half[a] {
                d[a] -= self.length[a];
            } else if d[a] < -self.half[a] {
                d[a] += self.length[a];
            }
        }
        d
    }

    /// Moves `x` into the box, `[min, max)` along each periodic axis, by one period (a particle
    /// crosses at most one face per step). Where the shifted value rounds onto `max` it is put on
    /// `min`, the same point.
    #[inline(always)]
    pub fn wrap(&self, x: &mut Vector<D>) {
        for a in 0..D {
            let (lo, length) = (self.lo[a], self.length[a]);
            if !length.is_finite() {
                continue;
            }
            let hi = lo + length;
            if x[a] < lo {
                x[a] += length;
                if x[a] >= hi {
                    x[a] = lo;
                }
            } else if x[a] >= hi {
                x[a] -= length;
                if x[a] < lo {
                    x[a] = lo;
                }
            }
        }
    }

    /// Calls `f` with `x` and with each of its images `x + k L` (`k` in `{-1, 0, 1}` per periodic
    /// axis, not all zero) that lies within `radius` of the box: the points around which the
    /// neighbour search looks for `x`'s neighbours across the faces. With `radius < L/2` a
    /// neighbour is within `radius` of one of these points at most.
    #[inline]
    pub fn for_each_image(&self, x: &Vector<D>, radius: Real, mut f: impl FnMut(Vector<D>)) {
        // The shifts along each axis: 0, and one period either way where x is near a face.
        let mut shifts = [[0.0; 2]; D];
        let mut count = [1usize; D];
        for a in 0..D {
            if let Some((lo, hi)) = self.faces(a) {
                if x[a] - lo < radius {
                    shifts[a][count[a] - 1] = self.length[a];
                    count[a] += 1;
                }
                if hi - x[a] < radius && count[a] < 3 {
                    shifts[a][count[a] - 1] = -self.length[a];
                    count[a] += 1;
                }
            }
        }
        // Every combination, the unshifted point first.
        let mut choice = [0usize; D];
        loop {
            let mut y = *x;
            for a in 0..D {
                if choice[a] > 0 {
                    y[a] += shifts[a][choice[a] - 1];
                }
            }
            f(y);
            let mut a = 0;
            loop {
                if a == D {
                    return;
                }
                choice[a] += 1;
                if choice[a] < count[a] {
                    break;
                }
                choice[a] = 0;
                a += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_image_is_within_half_a_period_and_open_axes_are_untouched() {
        let b = Periodic::<2>::new([Some((0.0, 1.0)), None]).unwrap();
        let d = b.image(Vector::<2>::new(0.9, 7.0));
        assert!((d[0] + 0.1).abs() < 1e-15 && d[1] == 7.0, "{d:?}");
        let d = b.image(Vector::<2>::new(-0.7, -7.0));
        assert!((d[0] - 0.3).abs() < 1e-15 && d[1] == -7.0, "{d:?}");
        assert_eq!(b.image(Vector::<2>::new(0.2, 0.0)), Vector::<2>::new(0.2, 0.0));
        assert!(Periodic::<3>::new([None, None, None]).is_none());
    }

    #[test]
    fn wrapping_puts_points_in_the_half_open_box() {
        let b = Periodic::<1>::new([Some((-1.0, 2.0))]).unwrap();
        for (x, want) in [(2.5, -0.5), (-1.25, 1.75), (0.0, 0.0), (2.0, -1.0), (-1e-17, -1e-17)] {
            let mut p = Vector::<1>::new(x);
            b.wrap(&mut p);
            assert!((p[0] - want).abs() < 1e-15, "{x} -> {}", p[0]);
            assert!(p[0] >= -1.0 && p[0] < 2.0);
        }
        // Just below the lower face, the shift rounds onto the upper face: the lower face it is.
        let b = Periodic::<1>::new([Some((0.0, 1.0))]).unwrap();
        let mut p = Vector::<1>::new(-1e-17);
        b.wrap(&mut p);
        assert_eq!(p[0], 0.0);
    }

    #[test]
    fn a_point_near_a_corner_has_an_image_across_each_face_and_the_corner() {
        let b = Periodic::<3>::new([Some((0.0, 1.0)), Some((0.0, 2.0)), None]).unwrap();
        let mut seen = Vec::new();
        b.for_each_image(&Vector::<3>::new(0.05, 1.97, 5.0), 0.1, |y| seen.push(y));
        assert_eq!(seen.len(), 4, "{seen:?}");
        assert_eq!(seen[0], Vector::<3>::new(0.05, 1.97, 5.0));
        assert!(seen.contains(&Vector::<3>::new(1.05, 1.97, 5.0)));
        assert!(seen.iter().any(|y| (y - Vector::<3>::new(1.05, -0.03, 5.0)).norm() < 1e-12));
        let mut inner = 0;
        b.for_each_image(&Vector::<3>::new(0.5, 1.0, 0.0), 0.1, |_| inner += 1);
        assert_eq!(inner, 1);
    }
}
