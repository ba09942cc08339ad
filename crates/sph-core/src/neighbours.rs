//! Cell-linked-list neighbour search with a Verlet skin.
//!
//! Particles are binned into a uniform grid of cells at least one search radius wide; the
//! candidates of particle `i` are the particles of the `3^D` cells around its own. The result is a
//! compressed-sparse-row list holding, for every active particle, all particles (active or
//! boundary) within `radius = support + skin`. The list stays valid while no particle has moved
//! more than `skin / 2` since it was built, so it is rebuilt only then. Building is O(N) and, after
//! the first build, allocation-free unless the particle count or the number of pairs grows.
//!
//! # References
//! - Hockney R W, Eastwood J W, *Computer Simulation Using Particles*, McGraw-Hill (1981):
//!   the cell (linked-list) method.
//! - Verlet L, Computer "experiments" on classical fluids, *Phys. Rev.* 159 (1967) 98: the skin.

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
    reference: Vec<Vector<D>>,
    radius: Real,
    skin: Real,
    builds: u64,
}

impl<const D: usize> NeighbourSearch<D> {
    /// A search for pairs closer than `support` (the largest kernel radius `k h`), with a skin of
    /// `skin` beyond it (the skin is fixed; the support may change at each update).
    pub fn new(support: Real, skin: Real) -> Self {
        assert!(support > 0.0 && skin >= 0.0, "neighbour search radius must be positive");
        Self { radius: support + skin, skin, ..Self::default() }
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
        let stale = self.reference.len() != positions.len() || self.list.rows() != active || {
            let reference = &self.reference;
            let moved = parallel::max_of(positions.len(), |i| (positions[i] - reference[i]).norm_squared());
            support + 2.0 * moved.sqrt() > self.radius
        };
        if stale {
            self.radius = support + self.skin;
            self.build(positions, active);
        }
        stale
    }

    /// Builds the list for particles `0..active` against all `positions`.
    pub fn build(&mut self, positions: &[Vector<D>], active: usize) {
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

        // Two passes over the candidates: count, then fill, each row written by one iteration.
        let r2 = self.radius * self.radius;
        let (cell_start, sorted) = (&self.cell_start, &self.sorted);
        let visit = |i: usize, found: &mut dyn FnMut(u32)| {
            let xi = &positions[i];
            grid.for_each_cell_around(xi, |cell| {
                for &j in &sorted[cell_start[cell]..cell_start[cell + 1]] {
                    if j as usize != i && (xi - positions[j as usize]).norm_squared() < r2 {
                        found(j);
                    }
                }
            });
        };
        self.counts.resize(active, 0);
        parallel::for_each_mut(&mut self.counts[..active], |i, count| {
            let mut c = 0;
            visit(i, &mut |_| c += 1);
            *count = c;
        });
        self.list.offsets.clear();
        self.list.offsets.reserve(active + 1);
        self.list.offsets.push(0);
        let mut total = 0;
        for &c in &self.counts[..active] {
            total += c;
            self.list.offsets.push(total);
        }
        self.list.indices.resize(total, 0);
        parallel::fill_rows(&mut self.list.indices, &self.list.offsets, |i, row| {
            let mut k = 0;
            visit(i, &mut |j| {
                row[k] = j;
                k += 1;
            });
            // Rows in index order: the pair sums then add the same terms in the same order
            // whenever the list was built, so a restarted run repeats the uninterrupted one bit
            // for bit (pairs in the skin contribute nothing).
            row.sort_unstable();
        });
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
}
