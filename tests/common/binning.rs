//! The density of particles binned by their radius, for the radial problems' measurements
//! (`implosion.rs`, `blast.rs`, which reach it as `crate::binning`: a test that includes them
//! includes this too).

/// The mean density of `particles` (each its radius and density) in bins of `width` out to
/// `bins` of them: `(the bin's middle radius, its mean)` for every bin that holds a particle.
pub fn binned(width: f64, bins: usize, particles: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    for (r, rho) in particles {
        let k = (r / width) as usize;
        if k < bins {
            sum[k] += rho;
            count[k] += 1;
        }
    }
    (0..bins)
        .filter(|&k| count[k] > 0)
        .map(|k| ((k as f64 + 0.5) * width, sum[k] / count[k] as f64))
        .collect()
}
