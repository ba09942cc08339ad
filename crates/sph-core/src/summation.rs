//! Summation density, `rho_i = sum_j m_j W(|x_i - x_j|, h_ij)` (self term included).
//!
//! Used to start a run from densities consistent with the particle distribution. That matters
//! for the moving-frame continuity equation of form 1, `d rho_i/dt = sum_j m_j v_ij . gW`, which is
//! exactly the time derivative of this sum: started from a density jump that the sum does not
//! see (an 8:1 contact on an even lattice), it drives the light side's density negative within
//! a step; started from the sum, it follows the sum and stays positive.
//!
//! # References
//! - Monaghan J J, Smoothed particle hydrodynamics, *Rep. Prog. Phys.* 68 (2005) 1703-1759,
//!   section 2.5.

use crate::kernel::Kernel;
use crate::neighbours::NeighbourSearch;
use crate::parallel;
use crate::types::{Real, Vector};

/// Summation densities of particles `0..out.len()` against all `position`s.
pub fn summation_density<const D: usize, K: Kernel>(
    position: &[Vector<D>],
    mass: &[Real],
    smoothing_length: &[Real],
    out: &mut [Real],
) {
    let h_max = smoothing_length.iter().cloned().fold(0.0, Real::max);
    let mut search = NeighbourSearch::<D>::new(K::SUPPORT * h_max, 0.0);
    search.build(position, out.len());
    let list = search.list();
    parallel::for_each_mut(out, |i, rho| {
        let mut sum = mass[i] * K::value::<D>(0.0, smoothing_length[i]);
        for &j in list.of(i) {
            let j = j as usize;
            let h = 0.5 * (smoothing_length[i] + smoothing_length[j]);
            sum += mass[j] * K::value::<D>((position[i] - position[j]).norm(), h);
        }
        *rho = sum;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;

    #[test]
    fn recovers_a_uniform_density_in_the_interior_of_a_lattice() {
        let dx = 0.1;
        let x: Vec<Vector<2>> =
            (0..400).map(|k| Vector::<2>::new((k % 20) as Real * dx, (k / 20) as Real * dx)).collect();
        let m = vec![2.0 * dx * dx; 400];
        let h = vec![1.3 * dx; 400];
        let mut rho = vec![0.0; 400];
        summation_density::<2, CubicSpline>(&x, &m, &h, &mut rho);
        let centre = 10 * 20 + 10;
        assert!((rho[centre] - 2.0).abs() < 0.02, "{}", rho[centre]);
        assert!(rho[0] < 0.7 * rho[centre], "a corner sees about a quarter of the support: {}", rho[0]);
    }
}
