//! What the examples share.

#![allow(dead_code)] // Each example uses a different part of this module.

use sph_core::formulation::Discretisation;
use sph_core::kernel::Kernel;
use sph_core::Simulation;

/// The median of `v` (sorted in place; the upper one of an even count).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The pairs of the current neighbour list within their kernel support `K h_ij`, and all the
/// listed ones (the skin's share is the difference): `(within, listed)`.
pub fn pair_counts<const D: usize, K: Kernel, F: Discretisation>(
    sim: &Simulation<D, K, F>,
) -> (usize, usize) {
    let (p, list) = (sim.particles(), sim.neighbours().list());
    let (mut within, mut listed) = (0, 0);
    for i in 0..p.active {
        for &j in list.of(i) {
            let j = j as usize;
            let reach = K::SUPPORT * 0.5 * (p.smoothing_length[i] + p.smoothing_length[j]);
            listed += 1;
            within += usize::from((p.position[i] - p.position[j]).norm_squared() < reach * reach);
        }
    }
    (within, listed)
}
