//! Perturbed lattices and long runs (issue #7).
//!
//! - The `jitter` and `seed` body keys: deterministic, bounded, seeded per body.
//! - The gas box at rest with each particle displaced by up to 10% or 30% of dx: the pressure
//!   forces of the disordered lattice set the gas moving at a few per cent of the sound speed;
//!   over 2 time units (about 2.4 sound crossings) the motion decays slowly and the lattice
//!   relaxes (its summation-density spread falls by half). Form 2 stops at 30%, within 10 steps.
//! - Sod with 10% and 30% jitter: conventional and form 1 run, less accurately; form 2 stops
//!   earlier than on the even lattice.
//! - Long runs: the 1D elastic bar breathing for 30 periods conserves energy to a drift of a few
//!   1e-4 of the kinetic energy per period (the clamped plate: tests/stability_tension.rs).

use sph_core::scene;
use sph_studies::stability::*;

#[test]
fn jitter_is_bounded_deterministic_and_seeded() {
    let build = |jitter: f64, seed: u64| {
        let o = vec![format!("bodies.0.jitter={jitter}"), format!("bodies.0.seed={seed}")];
        scene::build(&case("stability_box", &o)).expect("builds").state()
    };
    let even = scene::build(&case("stability_box", &[])).expect("builds").state();
    let a = build(0.3, 7);
    assert_eq!(a, build(0.3, 7), "the same seed gives the same particles");
    assert_ne!(a.position(), build(0.3, 8).position(), "another seed, other particles");
    assert_eq!(build(0.0, 7), even, "no jitter, the even lattice");
    let dx = 0.025;
    let mut largest: f64 = 0.0;
    for i in 0..a.position().len() / 2 {
        for k in 0..2 {
            let d = (a.position()[2 * i + k] - even.position()[2 * i + k]).abs();
            if a.body()[i] == 0 {
                largest = largest.max(d);
            } else {
                assert_eq!(d, 0.0, "only the jittered body moves");
            }
        }
    }
    assert!(largest <= 0.3 * dx && largest > 0.29 * dx, "largest displacement {largest}");
    // Uniform in [-0.3 dx, 0.3 dx]: mean near 0, rms near 0.3 dx / sqrt(3).
    let gas: Vec<f64> = (0..a.active)
        .flat_map(|i| (0..2).map(move |k| (i, k)))
        .map(|(i, k)| (a.position()[2 * i + k] - even.position()[2 * i + k]) / dx)
        .collect();
    let mean = gas.iter().sum::<f64>() / gas.len() as f64;
    let rms = (gas.iter().map(|v| v * v).sum::<f64>() / gas.len() as f64).sqrt();
    assert!(mean.abs() < 0.01 && (rms / (0.3 / 3f64.sqrt()) - 1.0).abs() < 0.05, "mean {mean}, rms {rms}");
}

#[test]
fn a_jittered_gas_at_rest_relaxes_slowly() {
    for f in FORMULATIONS {
        for jitter in [0.1, 0.3] {
            let r = perturbed_box(f, jitter, 2.0, 10);
            println!(
                "{f}, jitter {jitter}: {}, disorder {:.3} -> {:.3} ({:.2}), peak rms speed {:.3} c, at the end {:.2} of it",
                r.outcome.status(),
                r.noise[0][3],
                r.noise.last().map_or(f64::NAN, |n| n[3]),
                r.disorder_ratio(),
                r.peak_speed(),
                r.speed_decay()
            );
            if f == "moving-frame-form2" && jitter == 0.3 {
                let e = r.outcome.failure.as_ref().expect("form 2 stops on the 30% jittered box");
                assert!(e.step < 20, "form 2 now stops at step {}", e.step);
                continue;
            }
            assert!(r.outcome.ok(), "{f}, {jitter}: {}", r.outcome.status());
            // The disorder falls (the lattice relaxes); the motion it caused decays slowly.
            assert!(r.disorder_ratio() < 0.6, "{f}, {jitter}: disorder ratio {}", r.disorder_ratio());
            assert!(
                r.peak_speed() > 0.1 * jitter && r.peak_speed() < 0.6 * jitter,
                "{f}, {jitter}: {}",
                r.peak_speed()
            );
            assert!(r.speed_decay() < 0.95, "{f}, {jitter}: the noise does not decay ({})", r.speed_decay());
        }
    }
}

#[test]
fn sod_on_a_jittered_lattice() {
    for f in FORMULATIONS {
        let (even, _) = perturbed_sod(f, 0.0, 100);
        for jitter in [0.1, 0.3] {
            let (r, disorder) = perturbed_sod(f, jitter, 100);
            println!(
                "{f}, jitter {jitter}: {}, L1 density {:.4} (even lattice {:.4}), lattice disorder {:.2} -> {:.2}",
                r.outcome.status(),
                r.l1[0],
                even.l1[0],
                disorder[0],
                disorder[1]
            );
            if f == "moving-frame-form2" {
                // Stops earlier than on the even lattice (step 52 with these output times).
                let e = r.outcome.failure.as_ref().expect("form 2 stops");
                let even_step = even.outcome.failure.as_ref().map_or(u64::MAX, |e| e.step);
                assert!(e.step < even_step, "form 2, jitter {jitter}: step {} vs {even_step}", e.step);
                continue;
            }
            assert!(r.outcome.ok(), "{f}, {jitter}: {}", r.outcome.status());
            // Accuracy degrades with the jitter, by at most a factor 2.2 at 30%.
            assert!(
                r.l1[0] > even.l1[0] && r.l1[0] < 2.2 * even.l1[0],
                "{f}, {jitter}: {} vs {}",
                r.l1[0],
                even.l1[0]
            );
        }
    }
}

#[test]
fn long_runs_conserve_energy_per_period() {
    for f in FORMULATIONS {
        let bar = breathing_bar(f, 30, 10);
        println!(
            "{f}, 1D bar, 30 periods: {}, drift {:+.2e} of KE0 per period, largest deviation {:.2e}, \
             kinetic amplitude last / first period {:.3}",
            bar.outcome.status(),
            bar.drift_per_period,
            bar.max_deviation,
            bar.amplitude_ratio
        );
        assert!(bar.outcome.ok(), "{f}");
        assert!(bar.drift_per_period.abs() < 5e-4 && bar.max_deviation < 0.01, "{f}: {bar:?}");
        // Viscosity damps the oscillation (the energy goes to heat), to about half in 30 periods.
        assert!(bar.amplitude_ratio > 0.3 && bar.amplitude_ratio < 0.7, "{f}: {}", bar.amplitude_ratio);
    }
}
