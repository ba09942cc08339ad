//! The closest pair of particles, the symptom of the tensile instability: on a lattice the
//! distance between neighbours stays near their local spacing; pairing (particles clumping in
//! tension) or particles passing through each other drives it towards 0. `history.csv` records
//! it at every output time (`closest_pair`), the command line warns once when it falls below
//! [`PAIRING_WARNING`], and `simulation.pairing_limit` makes the instability detector stop there.
//!
//! A pair's distance is measured against the smallest of its isotropic spacing
//! `((m_i / rho_i + m_j / rho_j) / 2)^(1/D)` and each particle's distance to its second-nearest
//! neighbour. A lattice compressed along one direction only (behind a plane shock: density 4
//! gives neighbours a quarter spacing apart along the normal, half the isotropic spacing) keeps
//! two neighbours at that distance, so it reads 1 and not 0.5; so does the last particle before a
//! density jump that the summation density smooths (whose `m / rho` is not its spacing). A pair
//! that has clumped, or two particles that pass through each other, are close against their
//! other neighbours too, and read as before. The measure is never below the isotropic one.
//!
//! Pairs of two bodies that meet through contact are left out: their gap is the contact
//! force's business, not the lattice's.

use crate::contact::ContactPairs;
use crate::neighbours::NeighbourList;
use crate::parallel;
use crate::particles::Particles;
use crate::types::Real;

/// The fraction of the local spacing below which the command line warns that the lattice is
/// pairing: the stability study's onset criterion (docs/stability.md, section 3), where every
/// stable run it measured stays above 0.7 and every paired one falls below 0.1.
pub const PAIRING_WARNING: Real = 0.5;

/// Two particles and their distance over their local spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPair {
    /// The distance over the local spacing.
    pub ratio: Real,
    /// The lower index.
    pub i: usize,
    /// The higher index.
    pub j: usize,
}

/// The closest pair of the list (rows `0..list.rows()`, pairs of bodies in `contact` left out);
/// `None` where the list has no pair. The same on any number of threads: ties go to the lowest
/// `(i, j)`.
pub fn closest_pair<const D: usize>(
    particles: &Particles<D>,
    list: &NeighbourList,
    contact: Option<&ContactPairs>,
) -> Option<ClosestPair> {
    closest_pair_among(particles, list, contact, &[])
}

/// [`closest_pair`] over the rows `i` where `rows[i]` is true (every row where `rows` is empty):
/// a process of a split run looks at the rows of its own particles.
pub fn closest_pair_among<const D: usize>(
    particles: &Particles<D>,
    list: &NeighbourList,
    contact: Option<&ContactPairs>,
    rows_counted: &[bool],
) -> Option<ClosestPair> {
    let (x, m, th, body) = (&particles.position, &particles.mass, &particles.thermo, &particles.body);
    let exponent = 1.0 / D as Real;
    let coupled = |i: usize, k: usize| !contact.is_some_and(|c| c.separates(body[i], body[k]));
    // Each row's distance to its second-nearest neighbour (infinite where it has fewer than two).
    let mut second = vec![Real::INFINITY; list.rows()];
    parallel::for_each_mut(&mut second, |i, d2| {
        let (mut first, mut next) = (Real::INFINITY, Real::INFINITY);
        for &j in list.of(i) {
            if j >> crate::boundary::symmetry::MIRROR_SHIFT != 0 {
                continue;
            }
            let k = j as usize;
            if coupled(i, k) {
                let d = match &particles.periodic {
                    None => (x[i] - x[k]).norm(),
                    Some(b) => b.image(x[i] - x[k]).norm(),
                };
                if d < first {
                    (first, next) = (d, first);
                } else if d < next {
                    next = d;
                }
            }
        }
        *d2 = next;
    });
    // The pairs are compared by `ratio^D` (the isotropic spacing's `D`-th power is a mean
    // volume, so no pair needs a power function: it was a twentieth of a whole step's work per
    // call), and the closest pair's ratio taken as the `D`-th root at the end.
    let power = |d: Real| d.powi(D as i32);
    let second_of = |k: usize| second.get(k).copied().unwrap_or(Real::INFINITY);
    let mut rows = vec![(Real::INFINITY, 0u32); list.rows()];
    parallel::for_each_mut(&mut rows, |i, best| {
        if !rows_counted.is_empty() && !rows_counted[i] {
            return;
        }
        let v_i = m[i] / th[i].density;
        for &entry in list.of(i) {
            // A mirror image across a symmetry plane is not a particle to pair with.
            if entry >> crate::boundary::symmetry::MIRROR_SHIFT != 0 {
                continue;
            }
            let (j, k) = (entry, entry as usize);
            if !coupled(i, k) {
                continue;
            }
            let volume = (0.5 * (v_i + m[k] / th[k].density)).abs();
            let d = match &particles.periodic {
                None => (x[i] - x[k]).norm(),
                Some(b) => b.image(x[i] - x[k]).norm(),
            };
            let key = (power(d) / volume).max(power(d / second[i])).max(power(d / second_of(k)));
            if key < best.0 || (key == best.0 && j < best.1) {
                *best = (key, j);
            }
        }
    });
    let (i, &(key, j)) =
        rows.iter().enumerate().filter(|(_, r)| r.0.is_finite()).min_by(|a, b| a.1 .0.total_cmp(&b.1 .0))?;
    let (i, j) = (i.min(j as usize), i.max(j as usize));
    let ratio = if D == 1 { key } else { key.powf(exponent) };
    Some(ClosestPair { ratio, i, j })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::NeighbourSearch;
    use crate::particles::Thermo;
    use crate::types::Vector;

    /// A unit lattice with one particle moved to a quarter spacing from its neighbour: that pair
    /// is the closest, at 0.25 of the spacing (unit mass, unit density: unit local spacing).
    #[test]
    fn finds_the_pair_a_quarter_spacing_apart() {
        let mut p = Particles::<1>::default();
        for k in 0..10 {
            p.position.push(Vector::<1>::new(k as Real));
            p.velocity.push(Vector::<1>::zeros());
            p.acceleration.push(Vector::<1>::zeros());
            p.mass.push(1.0);
            p.smoothing_length.push(1.3);
            p.thermo.push(Thermo { density: 1.0, ..Thermo::default() });
            p.body.push(0);
            p.material.push(0);
        }
        p.active = 10;
        p.position[6] = Vector::<1>::new(5.25);
        let mut search = NeighbourSearch::new(2.6, 0.0);
        search.build(&p.position, 10);
        let c = closest_pair(&p, search.list(), None).unwrap();
        assert_eq!((c.i, c.j), (5, 6));
        assert!((c.ratio - 0.25).abs() < 1e-12, "{}", c.ratio);
    }

    /// A lattice compressed to a quarter of its spacing along x only (a plane shock's density 4)
    /// has not paired: it reads 1, where against the isotropic spacing it would read 0.5.
    #[test]
    fn a_lattice_compressed_along_one_direction_has_not_paired() {
        let mut p = Particles::<2>::default();
        for k in 0..100 {
            let (a, b) = ((k % 10) as Real, (k / 10) as Real);
            p.position.push(Vector::<2>::new(0.25 * a, b));
            p.velocity.push(Vector::<2>::zeros());
            p.acceleration.push(Vector::<2>::zeros());
            p.mass.push(1.0);
            p.smoothing_length.push(1.3);
            p.thermo.push(Thermo { density: 4.0, ..Thermo::default() });
            p.body.push(0);
            p.material.push(0);
        }
        p.active = 100;
        let mut search = NeighbourSearch::new(2.6, 0.0);
        search.build(&p.position, 100);
        let c = closest_pair(&p, search.list(), None).unwrap();
        assert!((c.ratio - 1.0).abs() < 1e-12, "{}", c.ratio);
    }
}
