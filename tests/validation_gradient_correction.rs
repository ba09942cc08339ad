//! The kernel-gradient correction of Bonet and Lok (1999), `simulation.gradient_correction =
//! "bonet-lok"` (solid scenes): the corrected gradient `B_i^-T gW` in the velocity gradient and
//! the momentum equation alike.
//!
//! - It differentiates every linear velocity field exactly, at free surfaces and corners too,
//!   where the plain kernel sum misses the truncated part of the support: one step of the
//!   elastic square (`cases/stability_square.toml`) under a general linear field gives the exact
//!   stress and density increments at every particle (the plain sum is 40% off at the corners).
//! - It gives a free plate's stretching mode the plate wave speed `sqrt(E' / rho)`: period
//!   0.9% short of `2 L / sqrt(E' / rho)` (L = 2 cm, the plate's length; its end particles sit
//!   dx/2 inside it), against 3.7% long without (the surface rows are too soft), with the total
//!   energy conserved to 1e-4.
//! - Its momentum equation stays pairwise antisymmetric: in the block impact y-momentum stays
//!   zero to round-off and the impact mirror-symmetric (tests/validation_block.rs).

use sph_studies::stability::*;

/// E' = E / (1 - nu^2) of the plane-strain steel of the stability cases (E = 2.1, nu = 0.3).
const PLANE_STRAIN_MODULUS: f64 = 2.1 / (1.0 - 0.09);

#[test]
fn a_linear_velocity_field_is_differentiated_exactly_to_the_corners() {
    // A general (non-symmetric) gradient: stretching, shear and spin.
    let a = [[1.0e-3, 4.0e-4], [-2.0e-4, -5.0e-4]];
    let field =
        format!("bodies.0.velocity_gradient=[[{:e},{:e}],[{:e},{:e}]]", a[0][0], a[0][1], a[1][0], a[1][1]);
    let one_step = |correction: &str| {
        let o = vec![field.clone(), format!("simulation.gradient_correction={correction}")];
        let case = case("stability_square", &o);
        let mut solver = sph_core::scene::build(&case).expect("builds");
        let s0 = solver.state();
        let dt = solver.next_dt();
        solver.step().expect("stable");
        (s0, solver.state(), dt)
    };
    let g = STEEL_SHEAR;
    // The exact increments: S = 2 G dev(D) dt (plane strain: D_zz = 0), rho = rho0 (1 - tr L dt),
    // with L the gradient of the field over the half-step positions the strain rate is taken at,
    // x^{1/2} = (I + dt/2 A) x^0: L = A (I + dt/2 A)^-1.
    let worst = |correction: &str| {
        let (s0, s1, dt) = one_step(correction);
        let m =
            [[1.0 + 0.5 * dt * a[0][0], 0.5 * dt * a[0][1]], [0.5 * dt * a[1][0], 1.0 + 0.5 * dt * a[1][1]]];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let inv = [[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]];
        let l = |r: usize, c: usize| a[r][0] * inv[0][c] + a[r][1] * inv[1][c];
        let tr = l(0, 0) + l(1, 1);
        let shear = 0.5 * (l(0, 1) + l(1, 0));
        let d = [[l(0, 0), shear], [shear, l(1, 1)]];
        let stress = s1.stress().expect("a solid");
        let (mut stress_error, mut density_error): (f64, f64) = (0.0, 0.0);
        let scale = 2.0 * g * dt * 1e-3;
        for i in 0..s1.active {
            let rho0 = s0.density()[i];
            let rho = rho0 * (1.0 - tr * dt);
            density_error = density_error.max((s1.density()[i] - rho).abs() / (rho0 * tr.abs() * dt));
            let p = s1.pressure()[i];
            for r in 0..2 {
                for c in 0..2 {
                    let deviator = 2.0 * g * (d[r][c] - if r == c { tr / 3.0 } else { 0.0 }) * dt;
                    let exact = deviator - if r == c { p } else { 0.0 };
                    stress_error = stress_error.max((stress[4 * i + 2 * r + c] - exact).abs() / scale);
                }
            }
        }
        println!(
            "{correction}: one step of {dt:.3e} us: largest stress error {stress_error:.2e} of 2 G dt |A|, \
             density error {density_error:.2e} of the exact change"
        );
        (stress_error, density_error)
    };
    let (stress, density) = worst("bonet-lok");
    assert!(stress < 1e-8 && density < 1e-6, "corrected: stress {stress:e}, density {density:e}");
    // The plain kernel sum: right in the interior, far off at the surface and corners.
    let (stress, density) = worst("none");
    assert!(stress > 0.1 && density > 0.1, "plain: stress {stress:e}, density {density:e}");
}

/// The stretching mode of the free 2.0 x 0.2 cm plate (`cases/stability_plate.toml` without
/// its clamp), started with `v_x = w (x - 1)`: the period of its length, and the energy drift
/// over KE0.
fn stretching_period(correction: &str) -> (f64, f64) {
    let w = 0.001;
    let o = vec![
        format!("simulation.gradient_correction={correction}"),
        "simulation.end_time=30.0".into(),
        format!("bodies.0.velocity=[{:e},0.0]", -w),
        format!("bodies.0.velocity_gradient=[[{w:e},0.0],[0.0,0.0]]"),
    ];
    let mut case = case("stability_plate", &o);
    case.bodies.truncate(1);
    let out = run(&case, plain(&case).expect("builds"), &Plan::every(30.0, 300).keep());
    assert!(out.ok(), "{correction}: {}", out.status());
    let length: Vec<f64> = out
        .states
        .iter()
        .map(|st| {
            let x = (0..st.active).map(|i| st.position()[2 * i]);
            x.clone().fold(f64::NEG_INFINITY, f64::max) - x.fold(f64::INFINITY, f64::min)
        })
        .collect();
    let times: Vec<f64> = out.samples.iter().map(|s| s.time).collect();
    let period = measured_period(&times, &length).expect("the plate breathes");
    let (first, last) = (&out.samples[0], &out.samples[out.samples.len() - 1]);
    let drift = (last.total() - first.total()) / first.kinetic;
    (period, drift)
}

#[test]
fn a_free_plate_stretches_at_the_plate_wave_speed() {
    let exact = 2.0 * 2.0 / (PLANE_STRAIN_MODULUS / 7.8).sqrt();
    let (corrected, drift) = stretching_period("bonet-lok");
    let (plain, plain_drift) = stretching_period("none");
    println!(
        "stretching period: corrected {corrected:.4} us ({:+.2}%, energy {drift:+.1e} of KE0), plain \
         {plain:.4} us ({:+.2}%, energy {plain_drift:+.1e}); exact 2L/sqrt(E'/rho) = {exact:.4} us",
        100.0 * (corrected / exact - 1.0),
        100.0 * (plain / exact - 1.0)
    );
    assert!((corrected / exact - 1.0).abs() < 0.015, "corrected period {corrected}");
    assert!(drift.abs() < 1e-3, "corrected energy drift {drift}");
    // Without it the surface rows are too soft: the measured 3.7%, pinned.
    assert!(plain / exact - 1.0 > 0.02, "plain period {plain}");
}
