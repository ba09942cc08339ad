//! Stability under rigid motions (issue #7): a body at rest, translated fast, and in rigid
//! rotation must not change its density, stress or energy beyond what the motion itself does.
//!
//! - At rest and in translation every rate depends on velocity differences only, so the elastic
//!   square (`cases/stability_square.toml`) stays exactly unstressed (all three formulations);
//!   the gas box (`cases/stability_box.toml`) translated at 9.4 times its sound speed equals the
//!   resting one to round-off.
//! - An even square lattice of gas at rest is an unstable equilibrium: round-off grows by a
//!   factor of about 80 per 0.5 time units, every formulation alike (they coincide at uniform
//!   density), whatever the Courant number or viscosity (docs/stability.md). So the box is
//!   checked at t = 0.5, where the round-off is still below 1e-12 of the sound speed.
//! - In rigid rotation the interior of the square keeps zero deviatoric stress to the
//!   integrator's O(omega dt) (the Jaumann rate rotates nothing, and a straight-line step of a
//!   rotating lattice dilates it by (omega dt)^2), but the free surface does not: its truncated
//!   kernel sum gives a shear strain rate of about 0.23 omega, so within 0.7 rad of rotation the
//!   surface carries about 100 times the centrifugal stress and 15% of the angular momentum is
//!   lost. No formulation holds there; the test pins the measured failure so that a fix (a
//!   kernel-gradient correction) shows up.

use sph_studies::stability::*;

#[test]
fn a_body_at_rest_or_translated_fast_stays_exactly_unstressed() {
    for f in FORMULATIONS {
        for motion in [Motion::Rest, Motion::Translation([10.0, 5.0])] {
            let r = rigid_square(f, motion, 5.0, 5);
            println!(
                "{f}, {}: density change {:e}, von Mises {:e}/{:e} Mbar, velocity error {:e}, energy change {:e}",
                motion.name(),
                r.density_change,
                r.stress.0,
                r.stress.1,
                r.velocity_error,
                r.energy_change
            );
            assert!(r.outcome.ok(), "{f}: {}", r.outcome.status());
            // v_ij = 0 exactly (every particle has the same velocity): exactly zero rates.
            assert_eq!(r.density_change, 0.0, "{f}, {}", motion.name());
            assert_eq!(r.stress, (0.0, 0.0), "{f}, {}", motion.name());
            assert_eq!(r.velocity_error, 0.0, "{f}, {}", motion.name());
            assert_eq!(r.energy_change, 0.0, "{f}, {}", motion.name());
        }
    }
}

#[test]
fn a_gas_box_translated_at_mach_9_equals_the_resting_one_to_round_off() {
    // (10, 5) in the box's units, |v| = 11.2 = 9.4 c, for 0.5 time units (the box moves 224
    // particle spacings). The runs take the same steps; what differs is the round-off of the
    // shifted positions (x ~ 5: 5 eps = 1e-15 per step) amplified by the pressure sums (O(1/dx)).
    for f in FORMULATIONS {
        let (worst, rest_speed) = box_translation(f, [10.0, 5.0], 0.5);
        println!(
            "{f}: |dx| {:.1e}, |dv| {:.1e}, drho/rho {:.1e}, dp/p {:.1e}; largest speed at rest {:.1e}",
            worst[0], worst[1], worst[2], worst[3], rest_speed
        );
        assert!(worst[0] < 1e-12, "{f}: positions differ by {:e}", worst[0]);
        for (k, name) in [(1, "velocity"), (2, "density"), (3, "pressure")] {
            assert!(worst[k] < 1e-11, "{f}: {name} differs by {:e}", worst[k]);
        }
        // At rest the lattice is in equilibrium to round-off (c = 1.18) at this time.
        assert!(rest_speed < 1e-12, "{f}: the resting gas moves at {rest_speed:e}");
    }
}

#[test]
fn the_square_gas_lattice_at_rest_amplifies_round_off() {
    // Pins the lattice instability the report measures: conventional and form 1 (form 2
    // coincides with form 1 at uniform density). Once the growth is exponential, each 0.5 time
    // units multiplies the noise by 30 to 300 (measured: about 75); by t = 3 round-off has
    // reached 1e-6 of the sound speed.
    for f in ["conventional", "moving-frame-form1"] {
        let r = perturbed_box(f, 0.0, 3.0, 6);
        let speeds: Vec<f64> = r.noise.iter().map(|n| n[1]).collect();
        let shown: Vec<String> = speeds.iter().map(|v| format!("{v:.1e}")).collect();
        println!("{f}: rms speed / c at t = 0, 0.5, ..., 3: {}", shown.join(" "));
        assert!(speeds[1] < 1e-13, "{f}: {speeds:?}");
        // After a transient (a factor of about 17 from t = 0.5 to 1), the growth is exponential.
        for k in 3..speeds.len() {
            let growth = speeds[k] / speeds[k - 1];
            assert!(growth > 30.0 && growth < 300.0, "{f}: growth {growth} by t = {}", r.noise[k][0]);
        }
        assert!(speeds[6] > 1e-8, "{f}: {speeds:?}");
    }
}

#[test]
fn rigid_rotation_keeps_the_interior_unstressed_but_not_the_free_surface() {
    let omega = 0.035; // rim speed 0.01 cm/us at the corners
    for f in FORMULATIONS {
        let r = rigid_square(f, Motion::Rotation(omega), 20.0, 10);
        println!(
            "{f}: first step: drho/rho {:.2e}, von Mises / (2 G omega dt) interior {:.2e}, surface {:.3}; \
             over 0.7 rad: drho/rho {:.2e}, von Mises interior {:.2e}, surface {:.2e} Mbar \
             (centrifugal {:.2e}), velocity error {:.3} of the rim speed, energy {:+.2e} of KE0, \
             angular momentum {:+.3}",
            r.density_first_step,
            r.stress_first_step.0,
            r.stress_first_step.1,
            r.density_change,
            r.stress.0,
            r.stress.1,
            r.centrifugal,
            r.velocity_error,
            r.energy_change,
            r.angular_momentum_change
        );
        assert!(r.outcome.ok(), "{f}: {}", r.outcome.status());
        let dt = r.outcome.dt_range.0;
        let w_dt = omega * dt;
        // The density change of one straight-line step of a rotating lattice is (omega dt)^2 in
        // 2D: the kinematics, not the SPH sums (v_ij . gW = 0 for a rigid rotation).
        assert!(r.density_first_step < 1.5 * w_dt * w_dt, "{f}: {} vs {}", r.density_first_step, w_dt * w_dt);
        // Interior: zero deviatoric rate but for the plane-strain deviator of that dilation.
        assert!(r.stress_first_step.0 < w_dt, "{f}: interior {}", r.stress_first_step.0);
        // The free surface: the measured failure (0.23 of 2 G omega dt in one step, 30 to 150
        // times the centrifugal stress, 15% of the angular momentum lost).
        assert!(
            r.stress_first_step.1 > 0.1,
            "{f}: the surface error is gone ({}): update docs/stability.md",
            r.stress_first_step.1
        );
        assert!(r.stress.1 > 30.0 * r.centrifugal, "{f}: the surface stress is {} Mbar", r.stress.1);
        assert!(r.angular_momentum_change < -0.1, "{f}: angular momentum {}", r.angular_momentum_change);
        // Energy stays within 1% of the kinetic energy all the same.
        assert!(r.energy_change.abs() < 0.01, "{f}: energy {}", r.energy_change);
    }
}

/// The cure named above: with the kernel-gradient correction (`simulation.gradient_correction =
/// "bonet-lok"`) the velocity gradient of a rigid rotation is exact at the free surface too, so
/// the surface stays as unstressed as the interior and the angular momentum holds.
#[test]
fn rigid_rotation_with_the_gradient_correction_leaves_the_free_surface_unstressed() {
    let omega = 0.035;
    let corrected = ["simulation.gradient_correction=bonet-lok".to_string()];
    for f in FORMULATIONS {
        let r = rigid_square_with(f, Motion::Rotation(omega), 20.0, 10, &corrected);
        println!(
            "{f}, corrected: first step: von Mises / (2 G omega dt) interior {:.2e}, surface {:.2e}; \
             over 0.7 rad: von Mises interior {:.2e}, surface {:.2e} Mbar (centrifugal {:.2e}), velocity \
             error {:.2e} of the rim speed, energy {:+.2e} of KE0, angular momentum {:+.2e}",
            r.stress_first_step.0,
            r.stress_first_step.1,
            r.stress.0,
            r.stress.1,
            r.centrifugal,
            r.velocity_error,
            r.energy_change,
            r.angular_momentum_change
        );
        assert!(r.outcome.ok(), "{f}: {}", r.outcome.status());
        let w_dt = omega * r.outcome.dt_range.0;
        // The surface now differs from the interior only by the integrator's O(omega dt).
        assert!(r.stress_first_step.1 < w_dt, "{f}: surface {}", r.stress_first_step.1);
        assert!(r.stress.1 < 3.0 * r.centrifugal, "{f}: the surface stress is {} Mbar", r.stress.1);
        assert!(
            r.angular_momentum_change.abs() < 0.01,
            "{f}: angular momentum {}",
            r.angular_momentum_change
        );
        assert!(r.energy_change.abs() < 0.01, "{f}: energy {}", r.energy_change);
    }
}
