//! Total-Lagrangian SPH (`simulation.formulation = "total-lagrangian"`) on the stability
//! study's solids, beside the Eulerian-kernel formulations' figures of tests/stability_tension.rs
//! and tests/stability_rigid_motion.rs (the numbers are in docs/stability.md, section 8).
//!
//! - The elastic bar of `cases/stability_bar.toml` stretched at 0.12 /us (a peak strain of
//!   about 20%) keeps its lattice and its energy; the three other formulations pair at 0.02 /us
//!   (3.3%).
//! - The block rebound at 0.05 and 0.1 cm/us (five and ten times the paper's speed) keeps its
//!   lattice; the others pair from 0.05.
//! - A free square turning rigidly keeps its angular momentum to round-off (conventional SPH
//!   loses 19% of it in 20 us) and its velocity field within 1% of the rigid one.
//! - The free plate's bending period at dx 0.02 cm is within 4% of the thin-plate reference with
//!   Timoshenko's factor, and conserves energy.

use sph_studies::stability::*;

const TL: &str = "total-lagrangian";

fn show(r: &TensionRow) {
    println!("{}", r.summary());
}

#[test]
fn a_stretched_bar_keeps_its_lattice_to_twenty_per_cent_strain() {
    // Measured: closest pair in tension 0.975 of the local spacing at 0.02 /us and 0.863 at
    // 0.12 /us (the lattice stretched uniformly: the spacing along the bar grows, the local
    // spacing from the density less), energy +7.4e-5 and +7.8e-5 of the initial kinetic energy.
    // The bounds: above the 0.7 every unpaired run of the study keeps (tests/stability_tension.rs),
    // and an energy change a sixth of the conventional one's 3e-3 at 0.005 /us.
    for rate in [0.02, 0.12] {
        let r = stretched_bar(TL, rate, 20.0, 40, false);
        show(&r);
        assert!(r.outcome.ok(), "{}", r.outcome.status());
        assert!(r.onset.is_none() && r.min_tension > 0.8, "{rate} /us: {}", r.min_tension);
        assert!(r.energy_change.abs() < 5e-4, "{rate} /us: energy {:+.2e}", r.energy_change);
    }
}

#[test]
fn the_block_rebound_keeps_its_lattice_at_ten_times_the_papers_speed() {
    // Measured: closest pair in tension 0.759 of the local spacing at 0.05 cm/us and 0.558 at
    // 0.1 cm/us (the Eulerian-kernel formulations pair by 2 us at 0.05), energy -3.6e-4 and
    // -7.9e-4 of the initial kinetic energy. With re-referencing at a Green strain of 0.3 instead
    // of the default 1, the layers in contact are re-referenced every few steps and pair at
    // 0.1 cm/us (docs/stability.md, section 7). The bounds: no onset (0.5), and a tenth of the
    // 1% energy change the conventional rebound shows.
    for (speed, least) in [(0.05, 0.65), (0.1, 0.5)] {
        let r = rebound_tension(TL, speed, 5.0, false);
        show(&r);
        assert!(r.outcome.ok() && r.onset.is_none() && r.min_tension > least, "{speed}: {}", r.min_tension);
        assert!(r.energy_change.abs() < 2e-3, "{speed}: energy {:+.2e}", r.energy_change);
    }
}

#[test]
fn a_rigid_rotation_keeps_its_angular_momentum() {
    // The pair force is antisymmetric and P F^T symmetric for the corrected reference gradient,
    // so angular momentum is conserved to round-off (measured 1.3e-16 of L0 over 20 us); the
    // velocity field stays within 0.84% of the rigid one (conventional: 19%), and the energy
    // within 5.3e-8 of the initial kinetic energy.
    let r = rigid_square(TL, Motion::Rotation(0.05), 20.0, 20);
    println!(
        "{TL}, rotation 0.05 /us: {}, angular momentum {:+.2e}, velocity error {:.2e}, energy {:+.2e}",
        r.outcome.status(),
        r.angular_momentum_change,
        r.velocity_error,
        r.energy_change
    );
    assert!(r.outcome.ok());
    assert!(r.angular_momentum_change.abs() < 1e-12, "{:+.2e}", r.angular_momentum_change);
    assert!(r.velocity_error < 0.01 && r.energy_change.abs() < 1e-6, "{r:?}");
    let conventional = rigid_square("conventional", Motion::Rotation(0.05), 20.0, 20);
    assert!(conventional.angular_momentum_change.abs() > 0.1, "{conventional:?}");
}

#[test]
fn the_free_plate_bends_at_its_thin_plate_period() {
    // Reference: thin-plate theory times Timoshenko's factor for shear and rotary inertia,
    // 37.3 us. Measured: 38.63 us at dx 0.02 cm (+3.6%) and 37.47 us at dx 0.01 cm (+0.4%,
    // docs/stability.md); the bound at dx 0.02 is 4%.
    let reference = free_plate_theory() * timoshenko_factor(4.730);
    let p = free_plate(0.02, &[format!("simulation.formulation={TL}")], 120.0);
    let period = p.period.expect("the plate swings");
    println!(
        "{TL}, free plate dx 0.02: period {period:.2} us (reference {reference:.2}), energy {:.2e}, amplitude ratio {:.3}",
        p.energy_change, p.amplitude_ratio
    );
    assert!((period / reference - 1.0).abs() < 0.04, "period {period:.2} us");
    // Energy to 1.3e-4 of the initial kinetic energy measured, the swing undamped (0.997).
    assert!(p.energy_change < 1e-3 && p.amplitude_ratio > 0.98, "{p:?}");
}
