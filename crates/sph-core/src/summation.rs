//! Summation density, `rho_i = sum_j m_j W(|x_i - x_j|, h_ij)` (self term included).
//!
//! Used to start a run from densities consistent with the particle distribution, and (with
//! `simulation.density = "summation"`) as a fluid's density at every step. That matters
//! for the moving-frame continuity equation of form 1, `d rho_i/dt = sum_j m_j v_ij . gW`, which is
//! exactly the time derivative of this sum: started from a density jump that the sum does not
//! see (an 8:1 contact on an even lattice), it drives the light side's density negative within
//! a step; started from the sum, it follows the sum and stays positive.
//!
//! # References
//! - Monaghan J J, Smoothed particle hydrodynamics, *Rep. Prog. Phys.* 68 (2005) 1703-1759,
//!   section 2.5.

use crate::boundary::symmetry::{INDEX_MASK, MIRROR_SHIFT};
use crate::boundary::{Mirrors, Periodic};
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourList, NeighbourSearch};
use crate::pair::{self, Continuum, Input};
use crate::parallel;
use crate::types::{Real, Vector};

/// Summation densities of particles `0..out.len()` against all `position`s.
pub fn summation_density<const D: usize, K: Kernel>(
    position: &[Vector<D>],
    mass: &[Real],
    smoothing_length: &[Real],
    out: &mut [Real],
) {
    summation_density_in::<D, K>(position, mass, smoothing_length, None, None, out)
}

/// [`summation_density`] in a space periodic along `periodic`'s axes (the nearest images of the
/// neighbours count), or open where it is `None`, and with the mirror images across the
/// `symmetry` planes.
pub fn summation_density_in<const D: usize, K: Kernel>(
    position: &[Vector<D>],
    mass: &[Real],
    smoothing_length: &[Real],
    periodic: Option<Periodic<D>>,
    symmetry: Option<Mirrors<D>>,
    out: &mut [Real],
) {
    let h_max = smoothing_length.iter().cloned().fold(0.0, Real::max);
    let mut search =
        NeighbourSearch::<D>::new(K::SUPPORT * h_max, 0.0).with_periodic(periodic).with_symmetry(symmetry);
    search.build(position, out.len());
    let list = search.list();
    parallel::for_each_mut(out, |i, rho| {
        let mut sum = mass[i] * K::value::<D>(0.0, smoothing_length[i]);
        for &entry in list.of(i) {
            let (j, mirror) = ((entry & INDEX_MASK) as usize, entry >> MIRROR_SHIFT);
            let h = 0.5 * (smoothing_length[i] + smoothing_length[j]);
            let xj = match &symmetry {
                Some(m) if mirror != 0 => m.reflect_point(mirror, &position[i], position[j]),
                _ => position[j],
            };
            let d = match &periodic {
                None => position[i] - xj,
                Some(b) => b.image(position[i] - xj),
            };
            sum += mass[j] * K::value::<D>(d.norm(), h);
        }
        *rho = sum;
    });
}

/// Summation densities of particles `0..out.len()` over their rows of `list`, at the positions
/// of `input` as they are (a step's new positions `x^{n+1}`), with the smoothing lengths of
/// `input`: the same sum as [`summation_density`], the self term first and then the row in its
/// (id) order, so that it does not depend on how the particles are stored.
pub fn summation_density_of<const D: usize, K: Kernel>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    out: &mut [Real],
) {
    if input.has_images() {
        summation_over::<D, K, true>(input, list, out)
    } else {
        summation_over::<D, K, false>(input, list, out)
    }
}

fn summation_over<const D: usize, K: Kernel, const IMAGES: bool>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    out: &mut [Real],
) {
    parallel::for_each_mut(out, |i, rho| {
        let mut sum = input.m[i] * K::value::<D>(0.0, input.h[i]);
        pair::for_each_pair::<D, K, Continuum, false, IMAGES>(input, &Continuum, i, list.of(i), true, |p| {
            sum += input.m[p.j] * p.w;
        });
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

    /// The per-step sum over a neighbour list is the initial sum, particle for particle, on a
    /// disordered 2D lattice with smoothing lengths that vary from particle to particle.
    #[test]
    fn the_sum_over_a_neighbour_list_is_the_initial_sum() {
        use crate::particles::Particles;
        let dx = 0.1;
        let mut p = Particles::<2>::default();
        for k in 0..400 {
            let jitter = 0.2 * dx * (((k * 7919) % 13) as Real / 13.0 - 0.5);
            let x = Vector::<2>::new((k % 20) as Real * dx + jitter, (k / 20) as Real * dx - jitter);
            let h = 1.3 * dx * (1.0 + 0.1 * ((k % 3) as Real));
            p.push(x, Vector::<2>::zeros(), 2.0 * dx * dx * (1.0 + (k % 2) as Real), 1.0, 1.0, h, 0, 0);
        }
        p.active = p.len();
        let mut reference = vec![0.0; 400];
        summation_density::<2, CubicSpline>(&p.position, &p.mass, &p.smoothing_length, &mut reference);
        let h_max = p.smoothing_length.iter().cloned().fold(0.0, Real::max);
        let mut search = NeighbourSearch::<2>::new(CubicSpline::SUPPORT * h_max, 0.05);
        search.build(&p.position, 400);
        let mut summed = vec![0.0; 400];
        summation_density_of::<2, CubicSpline>(&Input::of(&p, 0.0), search.list(), &mut summed);
        for (i, (a, b)) in summed.iter().zip(&reference).enumerate() {
            assert!((a - b).abs() <= 1e-12 * b, "particle {i}: {a} against {b}");
        }
        assert!(summed.iter().any(|&r| (r - summed[210]).abs() > 1e-3), "the test scene is not uniform");
    }
}
