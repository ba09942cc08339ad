//! The order the particles are stored in, and the stable id each one keeps.
//!
//! A pair loop reads its neighbours' fields; they are fast to read while the neighbours of a
//! particle lie near it in memory. The geometry builders lay bodies out row by row, which is such
//! an order, but a particle table can come in any order, and gas that mixes or a target that
//! fragments loses it as it runs: a shuffled order makes a step 2.4 (3D) to 3.4 (2D) times
//! slower (docs/performance.md, "Particle order and memory locality"). So at a neighbour
//! rebuild, when more than a fraction of the evolving particles are out of order, they are
//! sorted again, stably, by the cell they are in: cells of the smallest initial particle
//! spacing, in row order (x fastest, the last axis slowest), the order a lattice is built in.
//! (A Morton curve over the same cells was measured too: it breaks a lattice's runs of
//! consecutive neighbours along x into blocks and was up to 16% slower.) Boundary particles
//! keep their places after the evolving ones.
//!
//! Every particle keeps the id it had when the simulation was made (its index then). The
//! neighbour rows are ordered by id ([`crate::neighbours::PairSupport::ids`]), so each pair sum
//! adds its terms in the same order however the particles are stored: a re-sorted run is the
//! same bit for bit as one that is never re-sorted, on any number of threads. What a user sees
//! (snapshots, restart folders, [`crate::fields::State`], Python arrays, the particle an
//! instability names) is in id order, with the id as a field of its own.
//!
//! "Out of order" is measured by the descents of the cell keys along the storage order: the
//! particles whose key is smaller than the one stored before them. A sorted order has none; a
//! lattice built in row order has none either; a shuffled one has about half its particles.

use crate::parallel;
use crate::types::{Real, Vector};

/// The storage order of a simulation's particles and the ids they keep (see the module
/// documentation).
#[derive(Clone, Debug, Default)]
pub struct ParticleOrder {
    /// `ids[slot]`: the id of the particle stored at `slot`; empty while every particle is stored
    /// at its id.
    ids: Vec<u32>,
    /// `slots[id]`: where particle `id` is stored; empty likewise.
    slots: Vec<u32>,
    /// The side of the cells the particles are sorted by.
    cell: Real,
    /// The fraction of the evolving particles out of order above which a rebuild re-sorts.
    threshold: Real,
    /// Each evolving particle's cell key, in storage order (scratch).
    keys: Vec<u64>,
    /// How many times the particles were re-sorted.
    sorts: u64,
    /// How many times [`ParticleOrder::resort`] was asked.
    asked: u64,
}

/// [`ParticleOrder::resort`] measures the order at every this many rebuilds (the first
/// included). Between two rebuilds no particle moves more than half the skin (0.1 of a support,
/// about a quarter of a spacing), and it takes about a spacing of motion against its neighbours
/// for a particle to change place in the cell order, so the order cannot decay far in four
/// rebuilds; measuring at every one cost Sod's tube at 10^4 particles (a rebuild every other
/// step) 2 to 4% of its run time.
pub const MEASURE_EVERY: u64 = 4;

impl ParticleOrder {
    /// The order of `positions` as they are stored, to be re-sorted by cells of side `cell` when
    /// more than `threshold` of the evolving particles are out of order (1 or more: never).
    pub fn new(cell: Real, threshold: Real) -> Self {
        Self { cell, threshold, ..Self::default() }
    }

    /// `ids[slot]`, the id of each stored particle; empty while the storage order is the id
    /// order.
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// `slots[id]`, where each particle is stored; empty while the storage order is the id
    /// order.
    pub fn slots(&self) -> &[u32] {
        &self.slots
    }

    /// The id of the particle stored at `slot`.
    pub fn id(&self, slot: usize) -> usize {
        self.ids.get(slot).map_or(slot, |&id| id as usize)
    }

    /// Where particle `id` is stored.
    pub fn slot(&self, id: usize) -> usize {
        self.slots.get(id).map_or(id, |&s| s as usize)
    }

    /// How many times the particles were re-sorted.
    pub fn sorts(&self) -> u64 {
        self.sorts
    }

    /// The fraction of the evolving particles `0..active` that are out of order (see the module
    /// documentation), computing every key.
    pub fn disorder<const D: usize>(&mut self, positions: &[Vector<D>], active: usize) -> Real {
        if active < 2 || !(self.cell > 0.0) {
            return 0.0;
        }
        self.compute_keys(&positions[..active]);
        let keys = &self.keys;
        let descents = parallel::count(active - 1, |i| keys[i + 1] < keys[i]);
        descents as Real / active as Real
    }

    /// The permutation that re-sorts the particles (`new slot k` holds the particle stored at
    /// `order[k]`) when more than the threshold of `0..active` are out of order, or `None`.
    /// Boundary particles (`active..len`) keep their places.
    /// The order is measured at the first call and then at every [`MEASURE_EVERY`]-th.
    pub fn resort<const D: usize>(&mut self, positions: &[Vector<D>], active: usize) -> Option<Vec<usize>> {
        self.asked += 1;
        if self.threshold >= 1.0
            || !(self.asked - 1).is_multiple_of(MEASURE_EVERY)
            || self.disorder(positions, active) <= self.threshold
        {
            return None;
        }
        let keys = &self.keys;
        let mut order: Vec<usize> = (0..active).collect();
        // Stable: equal keys keep their storage order, so the result depends on nothing else.
        parallel::stable_sort_by_key(&mut order, |&i| keys[i]);
        order.extend(active..positions.len());
        Some(order)
    }

    /// Records that the particles were permuted by `order` (as [`ParticleOrder::resort`] gives
    /// it): the particle now at slot `k` keeps the id of the one that was at `order[k]`.
    pub fn permuted(&mut self, order: &[usize]) {
        let ids: Vec<u32> = order.iter().map(|&k| self.id(k) as u32).collect();
        let mut slots = vec![0u32; ids.len()];
        for (slot, &id) in ids.iter().enumerate() {
            slots[id as usize] = slot as u32;
        }
        (self.ids, self.slots) = (ids, slots);
        self.sorts += 1;
    }

    /// The storage slots in id order (`0..n` while the two orders are the same).
    pub fn slots_in_id_order(&self, n: usize) -> impl Iterator<Item = usize> + '_ {
        (0..n).map(move |id| self.slot(id))
    }

    /// The cell key of every position, row order (x fastest) over cells of `self.cell` from the
    /// lower corner of the points, centred on lattice sites laid from that corner. Where the
    /// points span more cells than a key holds (a particle flung far away), the cells are
    /// coarsened until they fit.
    fn compute_keys<const D: usize>(&mut self, positions: &[Vector<D>]) {
        // One serial pass, as the neighbour grid finds its bounds: cheaper than 2 D parallel
        // reductions for all but the largest scenes, and a small part of a rebuild for those.
        let (mut lo, mut hi) = (positions[0], positions[0]);
        for x in positions {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        // The cell counts stay floats until they are known to fit a key: a far-flung particle
        // makes them huge, and a saturated cast would wrap round.
        let mut cell = self.cell;
        let dims: [u64; D] = loop {
            let per_axis: [Real; D] =
                std::array::from_fn(|a| ((hi[a] - lo[a]) / cell).max(0.0).floor() + 2.0);
            let total: Real = per_axis.iter().product();
            if total < (1u64 << 62) as Real {
                break per_axis.map(|d| d as u64);
            }
            if !cell.is_finite() {
                break [1; D];
            }
            cell *= 2.0;
        };
        let inverse = 1.0 / cell;
        self.keys.resize(positions.len(), 0);
        parallel::for_each_mut(&mut self.keys, |i, key| {
            let x = &positions[i];
            let mut k = 0u64;
            for a in (0..D).rev() {
                // A saturating cast: a non-finite coordinate lands in the first or last cell.
                let c = (((x[a] - lo[a]) * inverse + 0.5) as u64).min(dims[a] - 1);
                k = k.wrapping_mul(dims[a]).wrapping_add(c);
            }
            *key = k;
        });
    }
}

/// `values`, `values.len() / slots.len()` of them a particle in storage order, in id order
/// (`slots[id]` where particle `id` is stored, [`ParticleOrder::slots`]); as they are where
/// `slots` is empty.
pub fn in_id_order<T: Copy>(values: Vec<T>, slots: &[u32]) -> Vec<T> {
    if slots.is_empty() {
        return values;
    }
    let width = values.len() / slots.len();
    let mut out = Vec::with_capacity(values.len());
    for &slot in slots {
        let s = slot as usize * width;
        out.extend_from_slice(&values[s..s + width]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    fn lattice(nx: usize, ny: usize, dx: Real) -> Vec<Vector<2>> {
        (0..ny).flat_map(|j| (0..nx).map(move |i| Vector::<2>::new(i as Real * dx, j as Real * dx))).collect()
    }

    #[test]
    fn a_lattice_in_row_order_is_in_order_and_a_shuffled_one_is_not() {
        let x = lattice(40, 30, 0.1);
        let mut order = ParticleOrder::new(0.1, 0.1);
        assert_eq!(order.disorder(&x, x.len()), 0.0);
        assert!(order.resort(&x, x.len()).is_none());
        let mut rng = SplitMix64::new(3, 0);
        let mut shuffled = x.clone();
        for k in (1..shuffled.len()).rev() {
            shuffled.swap(k, rng.below(k + 1));
        }
        // A random order has a descent at about every other particle.
        let d = order.disorder(&shuffled, shuffled.len());
        assert!((0.4..0.6).contains(&d), "disorder {d}");
        let mut order = ParticleOrder::new(0.1, 0.1);
        let resort = order.resort(&shuffled, shuffled.len()).expect("a shuffled lattice is re-sorted");
        let sorted: Vec<Vector<2>> = resort.iter().map(|&k| shuffled[k]).collect();
        assert_eq!(sorted, x, "sorting by cell rows restores the row order of the lattice");
    }

    #[test]
    fn ids_follow_the_particles_through_successive_sorts_and_boundary_particles_stay() {
        let mut order = ParticleOrder::new(1.0, 0.0);
        // Five evolving particles stored right to left on a line, then one boundary particle.
        let x: Vec<Vector<1>> =
            [4.0, 3.0, 2.0, 1.0, 0.0, -5.0].iter().map(|&v| Vector::<1>::new(v)).collect();
        let first = order.resort(&x, 5).unwrap();
        assert_eq!(first, vec![4, 3, 2, 1, 0, 5]);
        order.permuted(&first);
        assert_eq!(order.ids(), &[4, 3, 2, 1, 0, 5]);
        let x: Vec<Vector<1>> = first.iter().map(|&k| x[k]).collect();
        // Move two of them past each other and sort again.
        let mut x = x;
        x[0][0] = 3.5;
        // The order is measured again only at the MEASURE_EVERY-th rebuild.
        for _ in 1..MEASURE_EVERY {
            assert!(order.resort(&x, 5).is_none());
        }
        let second = order.resort(&x, 5).unwrap();
        order.permuted(&second);
        let x: Vec<Vector<1>> = second.iter().map(|&k| x[k]).collect();
        for (slot, p) in x.iter().enumerate() {
            let id = order.id(slot);
            assert_eq!(order.slot(id), slot);
            let initial = [4.0, 3.0, 2.0, 1.0, 3.5, -5.0][id];
            assert_eq!(p[0], initial, "slot {slot} holds id {id}");
        }
        // Two values a particle, in storage order, read out in id order.
        let values: Vec<u32> = (0..6).flat_map(|slot| [order.id(slot) as u32, 7]).collect();
        assert_eq!(in_id_order(values, order.slots()), vec![0, 7, 1, 7, 2, 7, 3, 7, 4, 7, 5, 7]);
    }

    #[test]
    fn a_particle_flung_far_away_still_gets_a_key() {
        let mut x = lattice(10, 10, 1e-3);
        x[7] = Vector::<2>::new(1e300, -1e300);
        x[8] = Vector::<2>::new(Real::NAN, 0.0);
        let mut order = ParticleOrder::new(1e-3, 0.0);
        assert!(order.disorder(&x, x.len()) > 0.0);
        assert!(order.resort(&x, x.len()).is_some());
    }
}
