//! Noh's implosion measured against `sph_core::exact::noh` from the density binned by radius
//! (bins of half a spacing), for `tests/validation_noh.rs` and the PySPH comparison: the shock
//! radius (where the binned density last exceeds the mean of the plateau's density and the
//! density just ahead of the shock), the plateau's mean density away from the centre (0.25 R to
//! 0.75 R, and its outer part, 0.5 R to 0.9 R), the innermost bin (the wall heating) and the L1
//! error of the density ahead of the shock (1.5 R to 2.5 R).
#![allow(dead_code)]

use sph_core::exact::noh::Noh;

/// What the binned density of one implosion measured.
#[derive(Debug)]
pub struct Profile {
    /// The shock radius over the exact one, less 1.
    pub radius_error: f64,
    /// The mean plateau density over the exact one.
    pub plateau: f64,
    /// The mean density of the plateau's outer part (0.5 R to 0.9 R) over the exact one.
    pub outer: f64,
    /// The innermost bin's density over the exact plateau (the wall heating's deficit).
    pub centre: f64,
    /// The mean relative error of the density ahead of the shock.
    pub ahead_l1: f64,
}

/// Measures the particles `(radius, density)` at time `t` of a run of spacing `dx` against
/// `exact`; `NOH_PROFILE` set prints the binned profile.
pub fn measure(exact: &Noh, t: f64, dx: f64, particles: impl Iterator<Item = (f64, f64)>) -> Profile {
    let shock = exact.shock_radius(t);
    let width = 0.5 * dx;
    let bins = (3.0 * shock / width).ceil() as usize;
    let binned = crate::binning::binned(width, bins, particles);
    if std::env::var_os("NOH_PROFILE").is_some() {
        for (r, d) in &binned {
            println!("{r:.4} {d:.4}");
        }
    }
    let plateau_exact = exact.plateau_density();
    let threshold = 0.5 * (plateau_exact + exact.at(shock * (1.0 + 1e-9), t).density);
    let radius = binned.iter().filter(|(_, d)| *d > threshold).map(|(r, _)| *r).fold(0.0, f64::max);
    let mean = |lo: f64, hi: f64, f: &dyn Fn(f64, f64) -> f64| {
        let v: Vec<f64> = binned.iter().filter(|(r, _)| *r > lo && *r < hi).map(|&(r, d)| f(r, d)).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    Profile {
        radius_error: radius / shock - 1.0,
        plateau: mean(0.25 * shock, 0.75 * shock, &|_, d| d) / plateau_exact,
        outer: mean(0.5 * shock, 0.9 * shock, &|_, d| d) / plateau_exact,
        centre: binned[0].1 / plateau_exact,
        ahead_l1: mean(1.5 * shock, 2.5 * shock, &|r, d| (d / exact.at(r, t).density - 1.0).abs()),
    }
}
