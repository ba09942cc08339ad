//! Cell-linked-list neighbour search with a Verlet skin.
//!
//! Particles are binned into a uniform grid of cells at least one search radius wide; the
//! candidates of particle `i` are the particles of the `3^D` cells around its own. The result is a
//! compressed-sparse-row list holding, for every active particle, all particles (active or
//! boundary) within `radius = support + skin`. The list stays valid while no particle has moved
//! more than `skin / 2` since it was built, so it is rebuilt only then. Building is O(N) and, after
//! the first build, allocation-free unless the particle count or the number of pairs grows.
//!
//! The simulation builds the list per pair ([`NeighbourSearch::build_per_pair`]): `j` is in
//! `i`'s row while closer than `K h_ij + skin`, each pair's own kernel support plus the skin,
//! rather than the support of the largest `h` in the scene. Where `h` varies (an equal-mass shock
//! tube, h eight times larger in the light gas) the dense side then lists a fraction of the
//! pairs; the pair loops skip the pairs beyond `K h_ij` anyway, so the sums are the same bit for
//! bit. The skin is one length for all, a fraction of the largest initial support. The list is
//! rebuilt when `2 max_i (d_i + K (h_i - h_i^build) / 2)` exceeds it, `d_i` a particle's
//! displacement since the build. (A skin proportional to each particle's own support was tried
//! and measured: it lists fewer pairs where `h` is small, but the fast gas behind a shock has the
//! smallest `h`, so its share ran out every step; docs/performance.md has the numbers.)
//!
//! Along a periodic axis ([`crate::boundary::periodic`]) a particle within the search radius of
//! a face also looks around its image across the face (the grid's edge cells, which hold the
//! particles near the other face), and a displacement is measured to the nearest image, so that
//! a particle wrapped back into the box has not moved a period.
//!
//! # References
//! - Hockney R W, Eastwood J W, *Computer Simulation Using Particles*, McGraw-Hill (1981):
//!   the cell (linked-list) method.
//! - Verlet L, Computer "experiments" on classical fluids, *Phys. Rev.* 159 (1967) 98: the skin.

use crate::boundary::symmetry::{INDEX_MASK, MIRROR_SHIFT};
use crate::boundary::{Mirrors, Periodic};
use crate::parallel;
use crate::types::{Real, Vector};

/// A neighbour list in compressed-sparse-row form.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    indices: Vec<u32>,
}

impl NeighbourList {
    /// The neighbours of particle `i` (never `i` itself), in increasing index order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of particles that have a row.
    pub fn rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Total number of (directed) pairs stored.
    pub fn pairs(&self) -> usize {
        self.indices.len()
    }
}

/// The grid, its sorted particle order and the list it produced, kept between builds so that
/// rebuilding reuses every buffer.
#[derive(Clone, Debug, Default)]
pub struct NeighbourSearch<const D: usize> {
    list: NeighbourList,
    cell_of: Vec<usize>,
    cell_start: Vec<usize>,
    sorted: Vec<u32>,
    counts: Vec<usize>,
    rows: parallel::RowBuffers<u32>,
    reference: Vec<Vector<D>>,
    /// The smoothing lengths at the last build, when the list was built per pair.
    h_reference: Vec<Real>,
    radius: Real,
    skin: Real,
    builds: u64,
    /// The periodic axes, if any.
    periodic: Option<Periodic<D>>,
    /// The symmetry planes, if any.
    symmetry: Option<Mirrors<D>>,
}

/// The pair radius of a list built for kernels of support `support_factor h_ij`, `h_ij` the
/// mean of the pair's smoothing lengths: a pair is listed while closer than
/// `support_factor h_ij + skin`.
#[derive(Clone, Copy, Debug)]
pub struct PairSupport<'a> {
    /// Each particle's smoothing length.
    pub h: &'a [Real],
    /// The kernel's support in units of `h` (`Kernel::SUPPORT`).
    pub support_factor: Real,
    /// Each particle's stable id ([`crate::particle_order`]), by which every row is ordered, so
    /// that a pair sum adds its terms in the same order however the particles are stored; empty
    /// while the storage order is the id order (rows then in index order, the same thing).
    pub ids: &'a [u32],
}

impl<const D: usize> NeighbourSearch<D> {
    /// A search for pairs closer than `support` (the largest kernel radius `k h`), with a skin of
    /// `skin` beyond it (the skin is fixed; the support may change at each update).
    pub fn new(support: Real, skin: Real) -> Self {
        assert!(support > 0.0 && skin >= 0.0, "neighbour search radius must be positive");
        Self { radius: support + skin, skin, ..Self::default() }
    }

    /// The search in a space periodic along `periodic`'s axes (the positions given to it must
    /// be wrapped into the box, and each period longer than twice the radius).
    pub fn with_periodic(mut self, periodic: Option<Periodic<D>>) -> Self {
        self.periodic = periodic;
        self
    }

    /// The search with the mirror images across symmetry planes: a particle near a plane also
    /// lists the images of its neighbours (its own included) within the radius, as entries
    /// `j | mask << MIRROR_SHIFT` ([`crate::boundary::symmetry`]).
    pub fn with_symmetry(mut self, symmetry: Option<Mirrors<D>>) -> Self {
        self.symmetry = symmetry;
        self
    }

    /// The displacement of `x` from `reference`, to the nearest image where periodic.
    #[inline(always)]
    fn displacement2(&self, x: &Vector<D>, reference: &Vector<D>) -> Real {
        match &self.periodic {
            None => (x - reference).norm_squared(),
            Some(b) => b.image(x - reference).norm_squared(),
        }
    }

    /// The current list.
    #[inline(always)]
    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// How many times the list has been built.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The search radius (support plus skin).
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Rebuilds the list unless it still holds every pair closer than `support` (the current
    /// largest kernel radius): a pair missing from the list was at least `radius` apart at the
    /// last build, so it is still at least `support` apart while
    /// `support + 2 max displacement <= radius`. With a constant support this is the classic
    /// half-skin rule. A rebuild sets `radius = support + skin`. Returns whether it rebuilt.
    pub fn update(&mut self, positions: &[Vector<D>], active: usize, support: Real) -> bool {
        self.h_reference.clear();
        let stale = self.reference.len() != positions.len() || self.list.rows() != active || {
            let reference = &self.reference;
            let moved =
                parallel::max_of(positions.len(), |i| self.displacement2(&positions[i], &reference[i]));
            support + 2.0 * moved.sqrt() > self.radius
        };
        if stale {
            self.radius = support + self.skin;
            self.build(positions, active);
        }
        stale
    }

    /// As [`NeighbourSearch::update`], for a list of each pair's own support (see
    /// [`NeighbourSearch::build_per_pair`]). A pair missing from the list was at least
    /// `K h_ij + skin` apart at the last build (`h` then); it is closer now by at most
    /// `d_i + d_j` (the displacements since), and its support has grown by `K (dh_i + dh_j) / 2`,
    /// so it is still beyond its support while `a_i + a_j <= skin`, `a_i = d_i + K dh_i / 2`.
    /// The test here is `2 max_i a_i <= skin`, per particle: a fast particle whose `h` shrinks
    /// (gas behind a shock) and a slow one whose `h` grows (a rarefaction) no longer add up as if
    /// they were the same particle, as `2 max d + K max dh` had them. The grid's cells are sized
    /// for the largest pair radius, `K max h + skin`. Returns whether it rebuilt.
    pub fn update_per_pair(
        &mut self,
        positions: &[Vector<D>],
        active: usize,
        support: PairSupport<'_>,
    ) -> bool {
        let stale = self.is_stale_per_pair(positions, active, support);
        if stale {
            self.build_per_pair(positions, active, support);
        }
        stale
    }

    /// Whether [`NeighbourSearch::update_per_pair`] would rebuild the list (the test alone, so
    /// that the caller can reorder the particles before the build).
    pub fn is_stale_per_pair(
        &self,
        positions: &[Vector<D>],
        active: usize,
        support: PairSupport<'_>,
    ) -> bool {
        self.reference.len() != positions.len()
            || self.h_reference.len() != positions.len()
            || self.list.rows() != active
            || {
                let (reference, h0, h, k) =
                    (&self.reference, &self.h_reference, support.h, support.support_factor);
                let reach = parallel::max_of(positions.len(), |i| {
                    self.displacement2(&positions[i], &reference[i]).sqrt() + 0.5 * k * (h[i] - h0[i])
                });
                2.0 * reach > self.skin
            }
    }

    /// Builds the list of the pairs closer than their own radius `K h_ij + skin`, `h_ij` the mean
    /// of the two smoothing lengths: the pairs a kernel of support `K h_ij` can reach, and no
    /// pair a uniform radius `K max h + skin` would add only because some other particle's `h`
    /// is larger. With a uniform `h` it is the list of [`NeighbourSearch::build`].
    pub fn build_per_pair(&mut self, positions: &[Vector<D>], active: usize, support: PairSupport<'_>) {
        let largest = support.h.iter().cloned().fold(0.0, Real::max);
        self.radius = support.support_factor * largest + self.skin;
        self.h_reference.clear();
        self.h_reference.extend_from_slice(support.h);
        self.fill(positions, active, Some(support));
    }

    /// Builds the list for particles `0..active` against all `positions`.
    pub fn build(&mut self, positions: &[Vector<D>], active: usize) {
        self.h_reference.clear();
        self.fill(positions, active, None);
    }

    /// Builds the list within `radius` (with `per_pair`, within each pair's own radius).
    fn fill(&mut self, positions: &[Vector<D>], active: usize, per_pair: Option<PairSupport<'_>>) {
        let n = positions.len();
        assert!(active <= n && n < u32::MAX as usize, "neighbour search: bad particle counts");
        self.builds += 1;
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        if n == 0 {
            self.list.offsets.clear();
            self.list.offsets.push(0);
            self.list.indices.clear();
            return;
        }

        let grid = Grid::<D>::covering(positions, self.radius);

        // Counting sort of the particles by cell.
        self.cell_of.resize(n, 0);
        parallel::for_each_mut(&mut self.cell_of, |i, c| *c = grid.cell_index(&positions[i]));
        self.cell_start.clear();
        self.cell_start.resize(grid.cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c + 1] += 1;
        }
        for c in 0..grid.cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.resize(n, 0);
        // Stable placement (particle order within a cell) keeps the lists deterministic.
        self.counts.clear();
        self.counts.extend_from_slice(&self.cell_start[..grid.cells]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.sorted[self.counts[c]] = i as u32;
            self.counts[c] += 1;
        }

        // One pass over the candidates, each row written by one iteration.
        let r2 = self.radius * self.radius;
        let skin = self.skin;
        let (cell_start, sorted) = (&self.cell_start, &self.sorted);
        let ids = per_pair.map_or(&[][..], |s| s.ids);
        let (periodic, symmetry, radius) = (self.periodic, self.symmetry, self.radius);
        assert!(symmetry.is_none() || n <= INDEX_MASK as usize, "too many particles for mirror entries");
        parallel::collect_rows(
            active,
            &mut self.rows,
            &mut self.list.offsets,
            &mut self.list.indices,
            |i, out| {
                let start = out.len();
                // The candidates around `xi` (or around one of its images across a face or a
                // plane: `mask` the mirrored axes, whose entries may be `i`'s own image).
                let mut around = |xi: &Vector<D>, mask: u32| {
                    grid.for_each_cell_around(xi, |cell| {
                        for &j in &sorted[cell_start[cell]..cell_start[cell + 1]] {
                            let d2 = (xi - positions[j as usize]).norm_squared();
                            let within = match per_pair {
                                None => d2 < r2,
                                Some(s) => {
                                    let reach = s.support_factor * 0.5 * (s.h[i] + s.h[j as usize]) + skin;
                                    d2 < reach * reach
                                }
                            };
                            if (j as usize != i || mask != 0) && within {
                                out.push(j | mask << MIRROR_SHIFT);
                            }
                        }
                    })
                };
                let mut images = |xi: &Vector<D>, mask: u32| match &periodic {
                    None => around(xi, mask),
                    // With each period longer than twice the radius, a neighbour is within the
                    // radius of one image of `x_i` at most: no pair is listed twice.
                    Some(b) => b.for_each_image(xi, radius, |y| around(&y, mask)),
                };
                images(&positions[i], 0);
                // Reflecting `x_i` is reflecting each neighbour (an isometry): the neighbours
                // near the mirror image of `x_i` are the images near `x_i`.
                if let Some(m) = &symmetry {
                    m.for_each_image(&positions[i], radius, |y, mask| images(&y, mask));
                }
                // Rows in id order (index order while the two are the same): the pair sums then
                // add the same terms in the same order whenever the list was built and however
                // the particles are stored, so a restarted or re-sorted run repeats the
                // uninterrupted one bit for bit (pairs in the skin contribute nothing).
                match (ids, &symmetry) {
                    ([], None) => out[start..].sort_unstable(),
                    (ids, None) => out[start..].sort_unstable_by_key(|&j| ids[j as usize]),
                    // Images after their particle, by id then by mirrored axes.
                    ([], Some(_)) => {
                        out[start..].sort_unstable_by_key(|&e| (e & INDEX_MASK, e >> MIRROR_SHIFT))
                    }
                    (ids, Some(_)) => out[start..]
                        .sort_unstable_by_key(|&e| (ids[(e & INDEX_MASK) as usize], e >> MIRROR_SHIFT)),
                }
            },
        );
    }
}

/// A uniform grid of cubic cells covering a set of points.
#[derive(Clone, Copy, Debug)]
struct Grid<const D: usize> {
    origin: Vector<D>,
    inverse_size: Real,
    dims: [usize; D],
    cells: usize,
}

impl<const D: usize> Grid<D> {
    /// The grid of cells of side `size` (at least) covering `points`, with the cell count capped
    /// so that sparse scenes cannot ask for an enormous grid.
    fn covering(points: &[Vector<D>], size: Real) -> Self {
        let mut lo = points[0];
        let mut hi = points[0];
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let max_cells = (4 * points.len()).max(64) as Real;
        let mut size = size;
        let mut dims = [1usize; D];
        // The cell counts stay floats until they are known to be small: with a tiny `size` (a
        // case with `smoothing_length_factor = 1e-300`) they exceed `usize`, the cast saturated
        // and the `+ 1` wrapped round to a grid of no cells (found by tests/fuzz_cases.rs).
        loop {
            let mut per_axis = [1.0; D];
            for d in 0..D {
                per_axis[d] = ((hi[d] - lo[d]) / size).floor() + 1.0;
            }
            let cells: Real = per_axis.iter().product();
            if cells.is_nan() {
                // A non-finite point or size: one cell holds everything.
                size = Real::INFINITY;
                dims = [1; D];
                break;
            }
            if cells <= max_cells {
                for d in 0..D {
                    dims[d] = per_axis[d] as usize;
                }
                break;
            }
            size *= (cells / max_cells).powf(1.0 / D as Real).max(1.01);
        }
        Self { origin: lo, inverse_size: 1.0 / size, dims, cells: dims.iter().product() }
    }

    #[inline(always)]
    fn coordinates(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for d in 0..D {
            let k = ((x[d] - self.origin[d]) * self.inverse_size).floor();
            c[d] = (k.max(0.0) as usize).min(self.dims[d] - 1);
        }
        c
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut index = 0;
        for d in (0..D).rev() {
            index = index * self.dims[d] + c[d];
        }
        index
    }

    #[inline(always)]
    fn cell_index(&self, x: &Vector<D>) -> usize {
        self.linear(&self.coordinates(x))
    }

    /// Calls `f` on the linear index of every cell within one cell of the one holding `x`.
    #[inline(always)]
    fn for_each_cell_around(&self, x: &Vector<D>, mut f: impl FnMut(usize)) {
        let centre = self.coordinates(x);
        let mut lo = [0usize; D];
        let mut hi = [0usize; D];
        for d in 0..D {
            lo[d] = centre[d].saturating_sub(1);
            hi[d] = (centre[d] + 1).min(self.dims[d] - 1);
        }
        let mut c = lo;
        loop {
            f(self.linear(&c));
            let mut d = 0;
            loop {
                if d == D {
                    return;
                }
                if c[d] < hi[d] {
                    c[d] += 1;
                    break;
                }
                c[d] = lo[d];
                d += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> Real {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as Real / (1u64 << 53) as Real
    }

    fn brute_force<const D: usize>(x: &[Vector<D>], active: usize, r: Real) -> Vec<Vec<u32>> {
        (0..active)
            .map(|i| (0..x.len()).filter(|&j| j != i && (x[i] - x[j]).norm() < r).map(|j| j as u32).collect())
            .collect()
    }

    /// A search radius far below the spacing (or a point that is not finite) gives a valid grid,
    /// not a panic; the lists are still exact.
    #[test]
    fn a_tiny_radius_or_a_non_finite_point_still_gives_a_grid() {
        for radius in [1e-300, 1e-20, Real::MIN_POSITIVE] {
            check_against_brute_force::<1>(50, 2.0, radius, 7);
            check_against_brute_force::<3>(50, 2.0, radius, 8);
        }
        for bad in [Real::NAN, Real::INFINITY] {
            let mut x: Vec<Vector<2>> = (0..10).map(|i| Vector::<2>::new(i as Real * 0.1, 0.0)).collect();
            x[3] = Vector::<2>::new(bad, 0.0);
            let mut search = NeighbourSearch::<2>::new(0.15, 0.0);
            search.build(&x, x.len());
            assert_eq!(search.list().of(0), &[1], "{bad}");
        }
    }

    fn check_against_brute_force<const D: usize>(n: usize, extent: Real, radius: Real, seed: u64) {
        let mut s = seed;
        let x: Vec<Vector<D>> =
            (0..n).map(|_| Vector::<D>::from_fn(|_, _| extent * (lcg(&mut s) - 0.3))).collect();
        let active = n - n / 5;
        let mut search = NeighbourSearch::<D>::new(radius, 0.0);
        search.build(&x, active);
        let expected = brute_force(&x, active, radius);
        for (i, want) in expected.iter().enumerate() {
            let mut got = search.list().of(i).to_vec();
            got.sort_unstable();
            assert_eq!(&got, want, "particle {i} in {D}D");
        }
    }

    #[test]
    fn matches_brute_force_on_random_sets_in_1d_2d_3d() {
        check_against_brute_force::<1>(400, 3.0, 0.05, 1);
        check_against_brute_force::<2>(900, 2.0, 0.13, 2);
        check_against_brute_force::<3>(1200, 1.5, 0.21, 3);
    }

    /// In a box periodic along some axes the list holds exactly the pairs whose nearest image is
    /// within the radius, each once, in 1D, 2D and 3D, with points on and near the faces; and a
    /// particle wrapped across a face has not moved.
    #[test]
    fn a_periodic_list_holds_the_nearest_images_within_the_radius() {
        fn check<const D: usize>(axes: [Option<(Real, Real)>; D], n: usize, radius: Real, seed: u64) {
            let b = Periodic::<D>::new(axes).unwrap();
            let mut s = seed;
            let x: Vec<Vector<D>> = (0..n)
                .map(|_| {
                    Vector::<D>::from_fn(|a, _| match axes[a] {
                        Some((lo, hi)) => lo + (hi - lo) * lcg(&mut s),
                        None => 2.0 * lcg(&mut s),
                    })
                })
                .collect();
            let active = n - n / 7;
            let mut search = NeighbourSearch::<D>::new(radius, 0.0).with_periodic(Some(b));
            search.build(&x, active);
            let mut across = 0;
            for i in 0..active {
                let want: Vec<u32> = (0..n)
                    .filter(|&j| j != i && b.image(x[i] - x[j]).norm() < radius)
                    .map(|j| j as u32)
                    .collect();
                across += want.iter().filter(|&&j| (x[i] - x[j as usize]).norm() >= radius).count();
                assert_eq!(search.list().of(i), want.as_slice(), "particle {i} in {D}D");
            }
            assert!(across > 0, "some pairs meet across a face in {D}D");
        }
        check::<1>([Some((-0.5, 1.5))], 300, 0.05, 1);
        check::<2>([Some((0.0, 1.0)), Some((0.0, 0.5))], 900, 0.07, 2);
        check::<2>([None, Some((0.0, 1.0))], 900, 0.07, 3);
        check::<3>([Some((0.0, 1.0)), None, Some((1.0, 1.6))], 1500, 0.2, 4);
        let b = Periodic::<1>::new([Some((0.0, 1.0))]);
        let mut x: Vec<Vector<1>> = (0..10).map(|i| Vector::<1>::new(0.095 + 0.1 * i as Real)).collect();
        let mut search = NeighbourSearch::<1>::new(0.15, 0.02).with_periodic(b);
        assert!(search.update(&x, 10, 0.15));
        x[9][0] += 0.008;
        b.unwrap().wrap(&mut x[9]);
        assert!(x[9][0] < 0.01);
        assert!(!search.update(&x, 10, 0.15), "a wrapped particle moved 0.008, not a period");
        x[9][0] += 0.003;
        assert!(search.update(&x, 10, 0.15), "0.011 is more than half the skin");
    }

    #[test]
    fn rows_are_in_index_order_or_in_the_order_of_the_ids_given() {
        let mut s = 5;
        let n = 300;
        let x: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::from_fn(|_, _| lcg(&mut s))).collect();
        let h = vec![0.05; n];
        // Ids that reverse the storage order: rows then run from the largest index down.
        let reversed: Vec<u32> = (0..n as u32).rev().collect();
        let mut by_index = NeighbourSearch::<2>::new(0.1, 0.02);
        by_index.build_per_pair(&x, n, PairSupport { h: &h, support_factor: 2.0, ids: &[] });
        let mut by_id = NeighbourSearch::<2>::new(0.1, 0.02);
        by_id.build_per_pair(&x, n, PairSupport { h: &h, support_factor: 2.0, ids: &reversed });
        for i in 0..n {
            let (a, b) = (by_index.list().of(i), by_id.list().of(i));
            assert!(a.windows(2).all(|w| w[0] < w[1]), "row {i} not in index order");
            let mut reversed_row = b.to_vec();
            reversed_row.reverse();
            assert_eq!(a, &reversed_row[..], "row {i} not in id order");
        }
    }

    #[test]
    fn matches_brute_force_when_the_grid_is_capped() {
        // Two far-apart clusters: the cell count would be huge without the cap.
        let mut x: Vec<Vector<2>> = (0..50).map(|i| Vector::<2>::new(i as Real * 0.01, 0.0)).collect();
        x.extend((0..50).map(|i| Vector::<2>::new(1.0e6 + i as Real * 0.01, 1.0e6)));
        let mut search = NeighbourSearch::<2>::new(0.025, 0.0);
        search.build(&x, 100);
        let expected = brute_force(&x, 100, 0.025);
        for (i, want) in expected.iter().enumerate() {
            let mut got = search.list().of(i).to_vec();
            got.sort_unstable();
            assert_eq!(&got, want);
        }
    }

    #[test]
    fn rebuilds_only_after_half_the_skin() {
        let mut x: Vec<Vector<1>> = (0..10).map(|i| Vector::<1>::new(i as Real)).collect();
        let mut search = NeighbourSearch::<1>::new(1.5, 0.2);
        assert!(search.update(&x, 10, 1.5));
        x[3][0] += 0.09;
        assert!(!search.update(&x, 10, 1.5));
        x[3][0] += 0.02;
        assert!(search.update(&x, 10, 1.5));
        assert_eq!(search.builds(), 2);
        // A support growing past the radius (1.5 + 0.2) forces a rebuild even without motion.
        assert!(!search.update(&x, 10, 1.65));
        assert!(search.update(&x, 10, 1.75));
        assert!(!search.update(&x, 10, 1.75));
    }

    /// A list of each pair's own support holds exactly the pairs within `K h_ij + skin` (fewer
    /// than the uniform radius of the largest `h` would), and it is rebuilt when a particle's
    /// `h` grows by more than what the skin leaves after the motion.
    #[test]
    fn a_per_pair_list_holds_each_pairs_own_support_and_follows_growing_h() {
        let mut seed = 11;
        let n = 600;
        let x: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::from_fn(|_, _| 2.0 * lcg(&mut seed))).collect();
        // h from 0.02 to 0.16 across the box: an eightfold contrast, as in an equal-mass tube.
        let mut h: Vec<Real> = x.iter().map(|p| 0.02 + 0.07 * p[0]).collect();
        let (k, skin, active) = (2.0, 0.01, n - 50);
        let mut search = NeighbourSearch::<2>::new(k * 0.16, skin);
        search.build_per_pair(&x, active, PairSupport { h: &h, support_factor: k, ids: &[] });
        let mut listed = 0;
        for i in 0..active {
            let want: Vec<u32> = (0..n)
                .filter(|&j| j != i && (x[i] - x[j]).norm() < k * 0.5 * (h[i] + h[j]) + skin)
                .map(|j| j as u32)
                .collect();
            assert_eq!(search.list().of(i), want.as_slice(), "particle {i}");
            listed += want.len();
        }
        let uniform: usize = brute_force(&x, active, search.radius()).iter().map(Vec::len).sum();
        assert!(2 * listed < uniform, "{listed} pairs against {uniform} at the uniform radius");
        fn support(h: &[Real]) -> PairSupport<'_> {
            PairSupport { h, support_factor: 2.0, ids: &[] }
        }
        assert!(!search.update_per_pair(&x, active, support(&h)));
        // The smallest particle's h grows by less than the skin over K: the list still holds.
        let small = (0..n).min_by(|&a, &b| h[a].total_cmp(&h[b])).unwrap();
        h[small] += 0.4 * skin / k;
        assert!(!search.update_per_pair(&x, active, support(&h)));
        // By more: a rebuild, though the largest h (which sets the uniform radius) is unchanged.
        h[small] += 0.7 * skin / k;
        assert!(search.update_per_pair(&x, active, support(&h)));
    }

    /// The per-particle rebuild test never keeps a list that misses a pair within its current
    /// support: particles drift and their `h` grows or shrinks at random, and whenever the test
    /// keeps the list, every pair closer than `K h_ij` now is in it. And it keeps the list where
    /// the old test, `2 max d + K max dh`, rebuilt: one particle moving fast while its `h` shrinks
    /// and another standing still while its `h` grows.
    #[test]
    fn the_per_particle_rebuild_test_keeps_only_lists_that_hold_every_pair() {
        let (k, skin, n) = (2.0, 0.02, 1500);
        let mut seed = 5;
        let x0: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::from_fn(|_, _| lcg(&mut seed))).collect();
        let h0: Vec<Real> = x0.iter().map(|p| 0.02 + 0.03 * p[1]).collect();
        let (mut kept, mut rebuilt) = (0, 0);
        for trial in 0..200 {
            let mut search = NeighbourSearch::<2>::new(k * 0.05, skin);
            search.build_per_pair(&x0, n, PairSupport { h: &h0, support_factor: k, ids: &[] });
            // Motion and growth in turn dominate, each up to about the skin's worth.
            let (moves, grows) = (0.15 * skin * (trial % 4) as Real, 0.6 * skin / k * (trial % 3) as Real);
            let x: Vec<Vector<2>> = x0
                .iter()
                .map(|p| p + Vector::<2>::from_fn(|_, _| moves * (2.0 * lcg(&mut seed) - 1.0)))
                .collect();
            let h: Vec<Real> = h0.iter().map(|&h| h + grows * (2.0 * lcg(&mut seed) - 0.5)).collect();
            if search.update_per_pair(&x, n, PairSupport { h: &h, support_factor: k, ids: &[] }) {
                rebuilt += 1;
                continue;
            }
            kept += 1;
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i && (x[i] - x[j]).norm() < k * 0.5 * (h[i] + h[j])) {
                    assert!(
                        search.list().of(i).contains(&(j as u32)),
                        "trial {trial}: pair ({i}, {j}) missing"
                    );
                }
            }
        }
        assert!(kept > 20 && rebuilt > 20, "both outcomes tested: {kept} kept, {rebuilt} rebuilt");
        // Particle 0 moves 0.45 skin while its h shrinks by 0.45 skin / K; particle 1 stands while
        // its h grows by 0.45 skin / K. Per particle: 2 max(0.45 - 0.225, 0.225) = 0.45 skin,
        // kept; the old test, 2 x 0.45 + 0.45 = 1.35 skin, would have rebuilt.
        let mut search = NeighbourSearch::<2>::new(k * 0.05, skin);
        search.build_per_pair(&x0, n, PairSupport { h: &h0, support_factor: k, ids: &[] });
        let (mut x, mut h) = (x0.clone(), h0.clone());
        x[0][0] += 0.45 * skin;
        h[0] -= 0.45 * skin / k;
        h[1] += 0.45 * skin / k;
        assert!(!search.update_per_pair(&x, n, PairSupport { h: &h, support_factor: k, ids: &[] }));
    }
}
