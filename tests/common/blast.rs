//! A point blast measured against the Sedov-Taylor solution, as tests/validation_sedov.rs and
//! tests/comparison_pysph.rs both measure it: the density binned by radius in bins of half a
//! spacing, the shock radius at the peak of that profile, its peak, and its mean absolute error
//! against the similarity solution within 1.2 shock radii.

use sph_core::exact::sedov::Sedov;

/// What a blast measured at time `t`.
#[derive(Debug)]
#[allow(dead_code)] // a test reads some of the fields; the comparison prints them all
pub struct Measured {
    /// The measured shock radius over the similarity solution's, less 1.
    pub radius_error: f64,
    /// The peak of the binned density.
    pub peak: f64,
    /// The binned density's mean absolute error against the solution's within 1.2 shock radii.
    pub l1_density: f64,
}

/// Measures `particles` (each its radius and density) at time `t` against `exact`, with bins
/// of half the spacing `dx` out to 1.2 shock radii.
pub fn measure(exact: &Sedov, t: f64, dx: f64, particles: impl Iterator<Item = (f64, f64)>) -> Measured {
    let shock = exact.shock_radius(t);
    let width = 0.5 * dx;
    let bins = (1.2 * shock / width).ceil() as usize;
    let binned = crate::binning::binned(width, bins, particles);
    let (r_peak, peak) = binned.iter().fold((0.0, 0.0), |b, &(r, d)| if d > b.1 { (r, d) } else { b });
    let l1 = binned.iter().map(|&(r, d)| (d - exact.sample(r, t).density).abs()).sum::<f64>()
        / binned.len().max(1) as f64;
    Measured { radius_error: r_peak / shock - 1.0, peak, l1_density: l1 }
}
