//! A run split over several processes (MPI ranks), without any transport: what one process's
//! simulation needs of the others, the space-filling-curve partition and the row format the
//! processes exchange. The split run itself is [`crate::distributed`], over a transport: MPI's in
//! `sph-cli`'s `mpi` feature, or threads of one process.
//!
//! Each process steps a simulation of the particles it owns plus copies of the others'
//! particles near them (its ghosts), refreshed from their owners before every step. The halo is
//! thick: every particle within a few kernel supports of an owned one is there
//! ([`halo_width`]), as many supports as a step has pair loops in a chain (the rates and the
//! forces, and where the scene has them the drift loop before and the heating loop between). A ghost near the halo's outer edge misses some of its
//! neighbours, so what the step computes for it is wrong, but that error moves inwards one
//! support per pair loop and never reaches an owned particle before the refresh. One exchange a
//! step, of whole rows, then replaces what a thin halo needs one exchange per loop for (the
//! price is redundant work on the ghosts; docs/performance.md measures it).
//!
//! Three rules make a run on N processes equal to the undivided run bit for bit:
//! - each process numbers its particles in global-id order, so the neighbour rows, which are in
//!   id order ([`crate::particle_order`]), add the same terms in the same order;
//! - the decisions of the whole run (the stable step, the instability checks) reduce over the
//!   owned particles only, through [`Collective`] (a minimum is exact in any order);
//! - everything else a step does is per particle.
//!
//! The one sum over particles that reaches a decision, the energy guard's total, is added per
//! process and then over processes, so it can differ from the serial sum in its last bits; it
//! only ever decides whether a run is stopped.

use std::sync::Arc;

use crate::fields::{Field, FieldData, Kind};
use crate::restart::Restart;
use crate::settings::EnergyGuard;
use crate::types::Real;

/// The operations over all processes that a process's simulation needs. Every process calls
/// each of them at the same point of its step.
pub trait Collective: Send + Sync {
    /// The smallest of the processes' `x`.
    fn min(&self, x: Real) -> Real;
    /// The largest of the processes' `x`.
    fn max(&self, x: Real) -> Real;
    /// The sum of the processes' `x`.
    fn sum(&self, x: Real) -> Real;
    /// The smallest of the processes' `key`.
    fn min_key(&self, key: u64) -> u64;
    /// The text of the one process that has one (`None` on the others), on every process.
    fn share(&self, text: Option<String>) -> String;
}

/// What a process's simulation knows of the split (see the module documentation).
#[derive(Clone)]
pub struct Domain {
    /// Each local particle's global id, by local id (ascending).
    pub global_id: Vec<u64>,
    /// Whether this process owns the particle, by local id (the others are ghosts).
    pub owned: Vec<bool>,
    /// The number of active particles of the whole run.
    pub active: usize,
    /// The energy guard of the whole run (its local particles would give another).
    pub energy_guard: Option<EnergyGuard>,
    /// The reductions over processes.
    pub collective: Arc<dyn Collective>,
}

impl std::fmt::Debug for Domain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let owned = self.owned.iter().filter(|&&o| o).count();
        write!(f, "Domain {{ owned: {owned}, ghosts: {} }}", self.owned.len() - owned)
    }
}

/// The width of the halo: every particle within it of an owned one is a ghost. `support` is the
/// largest kernel support `K h` of the run; `loops` the pair loops a step chains, each reading
/// what the one before wrote ([`crate::scene::Solver::chained_loops`]); `skin` the distance
/// particles may move relative to each other before the split is made again.
pub fn halo_width(support: Real, loops: usize, skin: Real) -> Real {
    loops as Real * support + skin
}

/// Bits of the Morton key per coordinate (63 bits in 3D).
pub const KEY_BITS: u32 = 21;

/// The partition's resolution: bins of the Morton key (its leading bits).
pub const PARTITION_BITS: u32 = 18;

/// The Morton key of a position within the box `lo..hi`: the coordinates quantized to
/// [`KEY_BITS`] bits and interleaved, the first coordinate the most significant bit of each group.
pub fn morton_key(x: &[Real], lo: &[Real], hi: &[Real]) -> u64 {
    let cells = (1u64 << KEY_BITS) as Real;
    let q: Vec<u64> = (0..x.len())
        .map(|d| {
            let extent = (hi[d] - lo[d]).max(Real::MIN_POSITIVE);
            let t = ((x[d] - lo[d]) / extent * cells).floor();
            t.clamp(0.0, cells - 1.0) as u64
        })
        .collect();
    let mut key = 0u64;
    for bit in (0..KEY_BITS).rev() {
        for &qd in &q {
            key = (key << 1) | ((qd >> bit) & 1);
        }
    }
    key
}

/// The partition bin of a Morton key in `dimension` dimensions.
pub fn bin_of(key: u64, dimension: usize) -> usize {
    let bits = KEY_BITS * dimension as u32;
    (key >> bits.saturating_sub(PARTITION_BITS)) as usize
}

/// The number of bins in `dimension` dimensions.
pub fn bins(dimension: usize) -> usize {
    1 << PARTITION_BITS.min(KEY_BITS * dimension as u32)
}

/// The owner of each bin: contiguous runs of bins along the curve, each of about the same
/// weight (a bin goes to the process its weight's midpoint falls in).
pub fn split_bins(weights: &[u64], processes: usize) -> Vec<u32> {
    let total: u64 = weights.iter().sum();
    let mut before = 0u64;
    weights
        .iter()
        .map(|&w| {
            let mid = before as f64 + 0.5 * w as f64;
            before += w;
            let rank = (mid / total.max(1) as f64 * processes as f64).floor() as usize;
            rank.min(processes - 1) as u32
        })
        .collect()
}

/// Whether `x` is within `width` of the box `lo..hi` (inside it included).
pub fn near_box(x: &[Real], lo: &[Real], hi: &[Real], width: Real) -> bool {
    near_box_in(x, lo, hi, width, &[])
}

/// [`near_box`] in a space periodic along the axes `d` where `period[d]` is finite (all open
/// where `period` is empty): within `width` of any image of the box, `x + k period` for whole
/// `k`. The gaps along the axes add in squares, so the nearest image is the nearest one along
/// each axis, and with `x` and the box inside one period that is the box shifted by at most one
/// period either way.
pub fn near_box_in(x: &[Real], lo: &[Real], hi: &[Real], width: Real, period: &[Real]) -> bool {
    let d2: Real = (0..x.len())
        .map(|d| {
            let gap = |x: Real| (lo[d] - x).max(x - hi[d]).max(0.0);
            let gap = match period.get(d) {
                Some(&l) if l.is_finite() => gap(x[d]).min(gap(x[d] - l)).min(gap(x[d] + l)),
                _ => gap(x[d]),
            };
            gap * gap
        })
        .sum();
    d2 <= width * width
}

/// The widths of the fields of a restart state in `dimension` dimensions, in its order.
fn widths(state: &Restart) -> impl Iterator<Item = (Field, usize)> + '_ {
    state.fields.iter().map(|(f, _)| (*f, f.spec().layout.width(state.dimension)))
}

impl Restart {
    /// The rows `rows` (indices into this state, its active ones first) as a state of their own,
    /// with this one's clock.
    pub fn select(&self, rows: &[usize]) -> Restart {
        let pick = |data: &FieldData, width: usize| match data {
            FieldData::Real(v) => FieldData::Real(
                rows.iter().flat_map(|&r| v[r * width..(r + 1) * width].iter().copied()).collect(),
            ),
            FieldData::Integer(v) => FieldData::Integer(
                rows.iter().flat_map(|&r| v[r * width..(r + 1) * width].iter().copied()).collect(),
            ),
        };
        let fields = (self.fields.iter().zip(widths(self)))
            .map(|((f, data), (_, width))| (*f, pick(data, width)))
            .collect();
        Restart {
            particles: rows.len(),
            active: rows.iter().filter(|&&r| r < self.active).count(),
            fields,
            ..self.clone_clock()
        }
    }

    /// Rows taken from several states: `picks` lists (state, row), active rows first.
    pub fn assemble(parts: &[Restart], picks: &[(usize, usize)]) -> Restart {
        let first = &parts[0];
        let fields = (first.fields.iter().enumerate().zip(widths(first)))
            .map(|((k, (f, data)), (_, width))| {
                let data = match data {
                    FieldData::Real(_) => FieldData::Real(
                        picks
                            .iter()
                            .flat_map(|&(p, r)| match &parts[p].fields[k].1 {
                                FieldData::Real(v) => v[r * width..(r + 1) * width].to_vec(),
                                FieldData::Integer(_) => unreachable!("the processes' fields agree"),
                            })
                            .collect(),
                    ),
                    FieldData::Integer(_) => FieldData::Integer(
                        picks
                            .iter()
                            .flat_map(|&(p, r)| match &parts[p].fields[k].1 {
                                FieldData::Integer(v) => v[r * width..(r + 1) * width].to_vec(),
                                FieldData::Real(_) => unreachable!("the processes' fields agree"),
                            })
                            .collect(),
                    ),
                };
                (*f, data)
            })
            .collect();
        Restart {
            particles: picks.len(),
            active: picks.iter().filter(|&&(p, r)| r < parts[p].active).count(),
            fields,
            ..first.clone_clock()
        }
    }

    /// The values of every field, field after field, integers as reals (exact for `i32`).
    pub fn to_flat(&self) -> Vec<Real> {
        let mut out = Vec::with_capacity(self.fields.iter().map(|(_, d)| d.len()).sum());
        for (_, data) in &self.fields {
            match data {
                FieldData::Real(v) => out.extend_from_slice(v),
                FieldData::Integer(v) => out.extend(v.iter().map(|&i| i as Real)),
            }
        }
        out
    }

    /// The number of reals [`Restart::to_flat`] gives per particle.
    pub fn row_width(&self) -> usize {
        widths(self).map(|(_, w)| w).sum()
    }

    /// The state of `rows` particles (`active` of them active) whose values `flat` holds as
    /// [`Restart::to_flat`] wrote them, with the fields and clock of `like`.
    pub fn from_flat(like: &Restart, rows: usize, active: usize, flat: &[Real]) -> Restart {
        let mut at = 0;
        let fields = widths(like)
            .map(|(f, width)| {
                let values = &flat[at..at + rows * width];
                at += rows * width;
                let data = match f.spec().kind {
                    Kind::Real => FieldData::Real(values.to_vec()),
                    Kind::Integer => FieldData::Integer(values.iter().map(|&v| v as i32).collect()),
                };
                (f, data)
            })
            .collect();
        Restart { particles: rows, active, fields, ..like.clone_clock() }
    }

    /// The clock and dimension of this state, with no particles.
    fn clone_clock(&self) -> Restart {
        Restart {
            dimension: self.dimension,
            particles: 0,
            active: 0,
            time: self.time,
            steps: self.steps,
            step_sizes: self.step_sizes,
            fields: Vec::new(),
        }
    }
}

/// The reductions of a run that is not split: each is its own argument.
#[derive(Clone, Copy, Debug, Default)]
pub struct Alone;

impl Collective for Alone {
    fn min(&self, x: Real) -> Real {
        x
    }
    fn max(&self, x: Real) -> Real {
        x
    }
    fn sum(&self, x: Real) -> Real {
        x
    }
    fn min_key(&self, key: u64) -> u64 {
        key
    }
    fn share(&self, text: Option<String>) -> String {
        text.unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_morton_key_orders_the_quadrants_along_the_curve() {
        let (lo, hi) = ([0.0, 0.0], [1.0, 1.0]);
        let key = |x: Real, y: Real| morton_key(&[x, y], &lo, &hi);
        // The Z order at the coarsest level, x the most significant: (0,0) < (0,1) < (1,0) < (1,1).
        let (a, b, c, d) = (key(0.2, 0.2), key(0.2, 0.7), key(0.7, 0.2), key(0.7, 0.7));
        assert!(a < b && b < c && c < d, "{a} {b} {c} {d}");
        assert_eq!(bin_of(key(0.999, 0.999), 2), bins(2) - 1);
        assert_eq!(bin_of(key(0.0, 0.0), 2), 0);
        // In 1D the key is the coordinate.
        assert!(morton_key(&[0.3], &[0.0], &[1.0]) < morton_key(&[0.30001], &[0.0], &[1.0]));
    }

    #[test]
    fn the_split_balances_the_weights_in_contiguous_runs() {
        let weights = vec![1u64; 1000];
        let owner = split_bins(&weights, 3);
        assert!(owner.windows(2).all(|w| w[0] <= w[1]), "contiguous along the curve");
        let counts: Vec<usize> = (0..3).map(|r| owner.iter().filter(|&&o| o == r).count()).collect();
        assert_eq!(counts, vec![333, 334, 333]);
        // A heavy half gets more processes.
        let mut weights = vec![1u64; 1000];
        weights[..500].iter_mut().for_each(|w| *w = 3);
        let owner = split_bins(&weights, 4);
        assert_eq!(owner[499], 2, "three quarters of the weight lie in the first half");
    }

    fn sod() -> Box<dyn crate::scene::Solver> {
        let case =
            crate::case::Case::from_toml_str(include_str!("../../../cases/sod.toml"), &[]).expect("sod");
        crate::scene::build(&case).expect("builds")
    }

    #[test]
    fn rows_survive_selection_the_flat_format_and_assembly() {
        let mut solver = sod();
        for _ in 0..20 {
            solver.step().expect("stable");
        }
        let whole = solver.restart();
        let n = whole.particles;
        // Two interleaved halves, flattened and back, put together again in id order.
        let (even, odd): (Vec<usize>, Vec<usize>) = (0..n).partition(|i| i % 2 == 0);
        let parts: Vec<Restart> = [&even, &odd]
            .iter()
            .map(|rows| {
                let part = whole.select(rows);
                Restart::from_flat(&whole, part.particles, part.active, &part.to_flat())
            })
            .collect();
        let picks: Vec<(usize, usize)> = (0..n).map(|i| (i % 2, i / 2)).collect();
        let again = Restart::assemble(&parts, &picks);
        assert_eq!((again.particles, again.active), (whole.particles, whole.active));
        assert_eq!(again.fields, whole.fields);
        assert_eq!(whole.row_width() * n, whole.to_flat().len());
    }

    #[test]
    fn a_run_that_overwrites_its_rows_and_joins_a_domain_of_one_is_unchanged() {
        let (mut plain, mut joined) = (sod(), sod());
        let n = plain.len();
        joined.join(Domain {
            global_id: (0..n as u64).collect(),
            owned: vec![true; n],
            active: joined.active(),
            energy_guard: joined.energy_guard(),
            collective: Arc::new(Alone),
        });
        let ids: Vec<usize> = (0..n).step_by(3).collect();
        for _ in 0..40 {
            plain.step().expect("stable");
            // Every third particle written over with its own rows: a refresh that changes nothing.
            let rows = joined.rows(&ids);
            joined.overwrite(&ids, &rows).expect("its own rows fit");
            joined.step().expect("stable");
        }
        assert_eq!(plain.restart().fields, joined.restart().fields);
        assert_eq!(plain.next_dt(), joined.next_dt());
    }

    #[test]
    fn the_distance_to_a_box_counts_only_what_is_outside() {
        let (lo, hi) = ([0.0, 0.0], [1.0, 1.0]);
        assert!(near_box(&[0.5, 0.5], &lo, &hi, 0.0));
        assert!(near_box(&[1.3, 0.5], &lo, &hi, 0.3 + 1e-12));
        assert!(!near_box(&[1.3, 1.3], &lo, &hi, 0.4), "the corner is 0.42 away");
        // Periodic along x with period 2: x = 1.9 is 0.1 from the box's image at [-2, -1] + 2.
        assert!(!near_box(&[1.9, 0.5], &[0.0, 0.0], &[0.5, 1.0], 0.2));
        assert!(near_box_in(&[1.9, 0.5], &[0.0, 0.0], &[0.5, 1.0], 0.2, &[2.0, Real::INFINITY]));
        assert!(!near_box_in(&[1.9, 1.5], &[0.0, 0.0], &[0.5, 1.0], 0.2, &[2.0, Real::INFINITY]));
    }
}
