//! The hourglass viscosity (`simulation.hourglass`, issue #7): the free plate's zero-energy
//! modes made it too soft in bending, more so on finer lattices; the viscosity on the part of
//! `v_ij` that `L` does not explain (src/hourglass.rs) removes them without touching the motion
//! the gradients explain.
//!
//! - The free-free 2.0 x 0.2 cm steel plate (`cases/stability_plate.toml` without its clamp),
//!   started near its first symmetric bending mode, with the kernel-gradient correction, at
//!   dx = 0.02 cm: thin-plate theory gives 35.8 us, and shear and rotary inertia (Timoshenko,
//!   L/H = 10) lengthen it by about 4%, to about 37.3 us. Without hourglass control the period
//!   over the first two swings is 42.3 us (1.18 times thin-plate); with `hourglass = 0.5`, 38.6 us (1.08), with the swing's
//!   amplitude kept (0.998 of the first period's in the second) and the total energy to 4e-5 of
//!   the kinetic energy (the viscosity's work is heat).
//! - Rigid rotation with the correction: `e_ij = 0`, so the viscosity must leave the rotation as
//!   unstressed as without it, and the angular momentum as well kept.

use sph_studies::stability::*;

#[test]
fn the_hourglass_viscosity_gives_the_free_plate_its_bending_period() {
    let theory = free_plate_theory();
    let without = free_plate(0.02, &[correction(true)], 80.0);
    let with = free_plate(0.02, &[correction(true), "simulation.hourglass=0.5".into()], 80.0);
    for (name, f) in [("without", &without), ("with", &with)] {
        println!(
            "{name} hourglass viscosity: period {:?} us (thin plate {theory:.1}), amplitude {:.3}, \
             energy {:.3e} of KE0, {} steps, momentum {:?}",
            f.period,
            f.amplitude_ratio,
            f.energy_change,
            f.outcome.steps,
            f.outcome.end().momentum
        );
        assert!(f.outcome.ok(), "{name}: {}", f.outcome.status());
    }
    let ratio = |f: &FreePlate| f.period.expect("the plate swings") / theory;
    assert!(ratio(&without) > 1.15, "without: {}", ratio(&without));
    assert!(ratio(&with) > 1.0 && ratio(&with) < 1.10, "with: {}", ratio(&with));
    // The swing the gradients explain is not damped, and the energy balance closes: the largest
    // change of the total energy is 4.1e-5 of the kinetic energy (without the viscosity 1.0e-3),
    // held to 25% above that (the headroom of tests/validation_sod.rs), so that a viscosity
    // whose heat is not its work fails.
    assert!(with.amplitude_ratio > 0.98, "amplitude {}", with.amplitude_ratio);
    assert!(with.energy_change < 1.25 * 4.15e-5, "energy {:.3e}", with.energy_change);
    // Pairwise antisymmetric forces: the momentum the lattice starts with (-2.1e-7 g cm/us, from
    // sampling the mode on particles) is kept to round-off.
    let (p0, scale) = (with.outcome.first().momentum, with.outcome.first().mass * 0.002);
    for s in &with.outcome.samples {
        let change = (0..3).map(|k| (s.momentum[k] - p0[k]).abs()).fold(0.0, f64::max);
        assert!(change < 1e-12 * scale, "momentum change {change:e} at t = {}", s.time);
    }
}

#[test]
fn the_hourglass_viscosity_leaves_a_rigid_rotation_alone() {
    for f in FORMULATIONS {
        rotation_is_left_alone(f, "simulation.hourglass=1.0");
    }
}

/// The rigidly rotating square with the correction, with and without `option`: the option must
/// not stress the surface or change the angular momentum, energy or velocity.
fn rotation_is_left_alone(f: &str, option: &str) {
    let omega = 0.035;
    let a = rigid_square_with(f, Motion::Rotation(omega), 20.0, 10, &[correction(true)]);
    let b = rigid_square_with(f, Motion::Rotation(omega), 20.0, 10, &[correction(true), option.into()]);
    println!(
        "{f}, {option}: surface von Mises {:.3e} / {:.3e} Mbar without / with, angular momentum \
         {:+.2e} / {:+.2e}, energy {:+.2e} / {:+.2e}, velocity error {:.2e} / {:.2e}",
        a.stress.1,
        b.stress.1,
        a.angular_momentum_change,
        b.angular_momentum_change,
        a.energy_change,
        b.energy_change,
        a.velocity_error,
        b.velocity_error
    );
    assert!(b.outcome.ok(), "{f}: {}", b.outcome.status());
    assert!(b.stress.1 < 3.0 * b.centrifugal, "{f}: the surface stress is {} Mbar", b.stress.1);
    assert!(b.angular_momentum_change.abs() < 0.01, "{f}: angular momentum {}", b.angular_momentum_change);
    assert!(b.energy_change.abs() < 0.01, "{f}: energy {}", b.energy_change);
    assert!(b.velocity_error < 2.0 * a.velocity_error.max(1e-6), "{f}: velocity {}", b.velocity_error);
}

/// A viscosity cannot hold a hourglass pattern that grows quasi-statically, as at the clamped
/// plate's root (at dx = 0.01 cm the root's deflection zig-zags with a 2 dx wavelength, and the
/// period is 342 us with `hourglass = 0.5`); the stiffness does. The clamped plate
/// (`cases/stability_plate.toml`, thin-plate period 228 us, about 229.1 us with shear and rotary
/// inertia) with the correction and `hourglass_stiffness = 1` swings with 241.7 us at dx =
/// 0.02 cm (233.3 us at 0.01; 285.5 us without hourglass control), conserving energy to 1e-5
/// of its kinetic energy.
#[test]
fn the_hourglass_stiffness_gives_the_clamped_plate_its_bending_period() {
    let theory = clamped_plate_theory() * timoshenko_factor(1.875);
    let o = [correction(true), "simulation.hourglass_stiffness=1.0".into()];
    let swing = clamped_plate(0.02, &o, 520.0);
    println!(
        "clamped plate with the hourglass stiffness: period {:?} us (theory {theory:.1}), energy \
         {:.3e} of KE0, {} steps",
        swing.period, swing.energy_change, swing.outcome.steps
    );
    assert!(swing.outcome.ok(), "{}", swing.outcome.status());
    let ratio = swing.period.expect("the plate swings") / theory;
    assert!(ratio > 1.0 && ratio < 1.08, "period ratio {ratio}");
    // Measured 6.9e-6 of the kinetic energy: held to 25% above, as the viscosity's above.
    assert!(swing.energy_change < 1.25 * 6.95e-6, "energy {:.3e}", swing.energy_change);
}

/// The stiffness acts on the non-affine part of the motion only: a rigid rotation (`F = R`)
/// feels none of it.
#[test]
fn the_hourglass_stiffness_leaves_a_rigid_rotation_alone() {
    rotation_is_left_alone("conventional", "simulation.hourglass_stiffness=1.0");
}
