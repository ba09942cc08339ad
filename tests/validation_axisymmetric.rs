//! Axisymmetric (RZ) runs (`[domain] axisymmetric = true`, `sph_core::terms::axisymmetric`)
//! against exact answers: Noh's spherical implosion (`cases/noh_rz.toml`, the 3D solution of
//! `sph_core::exact::noh`), a cold uniform compression (the density of a homologous 3D flow,
//! `(1 - a t)^-3`, not the planar `(1 - a t)^-2`), a gas at rest under a uniform pressure
//! (no force near the axis), and the total energy of a hot compression; and the case checks.

use sph_core::case::Case;
use sph_core::eos::{Eos, IdealGas};
use sph_core::exact::noh::Noh;
use sph_core::scene;

#[path = "common/binning.rs"]
mod binning;
#[path = "common/implosion.rs"]
mod implosion;

fn case(text: &str, overrides: &[&str]) -> Case {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Case::from_toml_str(text, &o).expect("valid")
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(format!("{}/{name}", env!("CARGO_MANIFEST_DIR"))).expect("case")
}

/// What one RZ implosion measured at its end time.
#[derive(Debug)]
#[allow(dead_code)] // printed
struct Implosion {
    profile: implosion::Profile,
    energy_drift: f64,
}

fn implosion(overrides: &[&str]) -> Implosion {
    let case = case(&shipped("cases/noh_rz.toml"), overrides);
    let Eos::IdealGas(IdealGas { gamma }) = case.materials[0].eos else { panic!("an ideal gas") };
    let dx = case.simulation.spacing;
    let mut solver = scene::build(&case).expect("build");
    // As in tests/validation_noh.rs: the particles from within three spacings of the free faces
    // are left out of the bins.
    let start = solver.state();
    let interior: Vec<bool> =
        start.position().chunks(2).map(|x| x.iter().all(|&c| c < 1.0 - 3.0 * dx)).collect();
    let e0 = solver.diagnostics().total_energy();
    let t = case.simulation.end_time;
    solver.advance_to(t).expect("stable");
    let e1 = solver.diagnostics().total_energy();
    let state = solver.state();
    let exact = Noh { dimension: 3, gamma, density: 1.0, speed: 1.0 };
    let (x, rho) = (state.position(), state.density());
    let particles =
        (0..state.active).filter(|&i| interior[i]).map(|i| (x[2 * i].hypot(x[2 * i + 1]), rho[i]));
    Implosion { profile: implosion::measure(&exact, t, dx, particles), energy_drift: (e1 - e0) / e0 }
}

/// 50 x 50 rings (dx = 0.02, the shock 10 spacings out at t = 0.6; the 3D octant at this
/// spacing would be 125,000 particles, and cases/noh_3d.toml at 16^3 has no plateau at all).
/// Measured: radius +2.5%, plateau 0.959 of 64 (outer part 1.004), centre 0.23 (wall heating),
/// ahead of the shock 0.91% L1, energy -0.044%. Bounds: the radius within 1.5 bins (7.5%), the
/// plateau the measured less 3% and not above 64 by more than 10%, ahead the measured plus a
/// quarter, the energy within 0.5% (the Noh and Sedov tests' bound).
#[test]
fn spherical_noh_in_rz_at_50_squared() {
    let n = implosion(&["simulation.spacing=0.02"]);
    println!("RZ Noh, 50 x 50: {n:?}");
    assert!(n.profile.radius_error.abs() < 0.075, "{n:?}");
    assert!(n.profile.plateau > 0.93 && n.profile.plateau < 1.1, "{n:?}");
    assert!(n.profile.ahead_l1 < 0.0115, "{n:?}");
    assert!(n.energy_drift.abs() < 0.005, "{n:?}");
}

/// The shipped resolution, 100 x 100 (about 20 s). Measured: radius +3.75% (1.5 bins of 2.5%),
/// plateau 1.10 of 64 (10% above it: the continuity density overshoots behind the converging
/// shock, where at 50 x 50 it fell short), centre 0.25, ahead 0.73%, energy -0.028%. Bounds:
/// radius 2 bins, the plateau within 15% of 64 (a guard, not a target), ahead the measured plus a
/// quarter, energy 0.5%.
#[test]
#[ignore = "the shipped resolution, 100 x 100: about 20 s"]
fn spherical_noh_in_rz_at_100_squared() {
    let n = implosion(&[]);
    println!("RZ Noh, 100 x 100: {n:?}");
    assert!(n.profile.radius_error.abs() < 0.05, "{n:?}");
    assert!((n.profile.plateau - 1.0).abs() < 0.15, "{n:?}");
    assert!(n.profile.ahead_l1 < 0.0092, "{n:?}");
    assert!(n.energy_drift.abs() < 0.005, "{n:?}");
}

/// A gas section `[0, 0.5] x [0, 0.5]` (RZ, the plane z = 0) with `v = -a x`, given by a
/// velocity gradient about the box's centre plus the velocity at the centre.
fn compression(pressure: f64, end_time: f64) -> String {
    format!(
        r#"
[simulation]
name = "rz_compression"
dimension = 2
spacing = 0.01
end_time = {end_time}
formulation = "conventional"
smoothing_length_factor = 1.3
energy = "compatible"
courant = 0.3

[viscosity]
model = "none"

[domain]
axisymmetric = true
symmetry = [{{ axis = "y", at = 0.0 }}]

[[materials]]
name = "gas"
eos = {{ type = "ideal-gas", gamma = 1.4 }}

[[bodies]]
name = "gas"
material = "gas"
shape = {{ type = "box", min = [0.0, 0.0], max = [0.5, 0.5] }}
density = 1.0
pressure = {pressure}
velocity = [-0.25, -0.25]
velocity_gradient = [[-1.0, 0.0], [0.0, -1.0]]
"#
    )
}

/// A cold gas compressed homologously, `v = -x` (a = 1), is ballistic: every particle's density
/// is `(1 - t)^-3` (the rings shrink as their sections do). At t = 0.3, 2.915 (planar 2D would
/// give 2.041). Measured over the particles that started 3 supports inside the free faces,
/// those beside the axis included: worst 4.1e-4 (bound 1e-3; the planar density would be 30%
/// off, and a hoop divergence missing beside the axis shows there).
#[test]
fn a_cold_uniform_compression_has_the_density_of_the_3d_flow() {
    let (t, dx) = (0.3, 0.01);
    let case = case(&compression(1e-9, t), &[]);
    let mut solver = scene::build(&case).expect("build");
    let start = solver.state();
    let inner: Vec<bool> =
        start.position().chunks(2).map(|x| x[0] < 0.5 - 8.0 * dx && x[1] < 0.5 - 8.0 * dx).collect();
    let near_axis: Vec<bool> = start.position().chunks(2).map(|x| x[0] < 3.0 * dx).collect();
    // In steps of at most 1e-3: a cold gas's stable step knows no sound speed.
    for k in 1..=300 {
        solver.advance_to(k as f64 * t / 300.0).expect("stable");
    }
    let state = solver.state();
    let exact = (1.0f64 - t).powi(-3);
    let (mut worst, mut worst_axis) = (0.0f64, 0.0f64);
    for (i, &rho) in state.density().iter().enumerate().take(state.active) {
        if inner[i] {
            let error = (rho / exact - 1.0).abs();
            worst = worst.max(error);
            if near_axis[i] {
                worst_axis = worst_axis.max(error);
            }
        }
    }
    if std::env::var_os("RZ_PROFILE").is_some() {
        let x = state.position();
        for (i, &rho) in state.density().iter().enumerate().take(state.active) {
            if (start.position()[2 * i + 1] - 0.105).abs() < 0.004 {
                println!("{:.5} {:.5} {:.5}", start.position()[2 * i], x[2 * i], rho / exact);
            }
        }
    }
    println!("cold RZ compression at t = {t}: exact {exact:.4}, worst {worst:.2e}, beside the axis {worst_axis:.2e}");
    assert!(worst < 1e-3, "{worst:e}");
}

/// A gas at rest under a uniform pressure stays at rest away from its free faces, beside the
/// axis too: the hoop force `p / (rho r)` balances the planar pressure force of the odd ring
/// density. Measured at t = 0.05 (a sound wave from the free faces, c = 1.18, has run 0.06).
#[test]
fn a_uniform_pressure_exerts_no_force_beside_the_axis() {
    let text = compression(1.0, 0.05)
        .replace("velocity = [-0.25, -0.25]\nvelocity_gradient = [[-1.0, 0.0], [0.0, -1.0]]", "");
    let case = case(&text, &["simulation.spacing=0.01"]);
    let mut solver = scene::build(&case).expect("build");
    let start = solver.state();
    let inner: Vec<bool> = start.position().chunks(2).map(|x| x[0] < 0.3 && x[1] < 0.3).collect();
    solver.advance_to(0.05).expect("stable");
    let state = solver.state();
    let v = state.velocity();
    let fastest =
        (0..state.active).filter(|&i| inner[i]).map(|i| v[2 * i].hypot(v[2 * i + 1])).fold(0.0, f64::max);
    println!("uniform pressure at rest: fastest inner speed {fastest:.3e} (sound speed 1.18)");
    assert!(fastest < 1e-3, "{fastest:e}");
}

/// A hot gas (p = 1, rho = 1) compressed at `v = -x` to t = 0.2: its kinetic energy goes into
/// internal energy and the free faces expand; the total energy is kept to the order of the
/// time integration. Measured: -6.7e-5 at Courant number 0.3 (-4.7e-5 at 0.15, -4.2e-5 at
/// 0.075: second order in the step down to -4e-5, the pairs with images across the axis,
/// which keep energy only to the scheme's order); bound 2e-4.
#[test]
fn a_hot_compression_keeps_the_total_energy() {
    let extra = std::env::var("RZ_SET").unwrap_or_default();
    let extra: Vec<&str> = extra.split_whitespace().collect();
    let case = case(&compression(1.0, 0.2), &extra);
    let mut solver = scene::build(&case).expect("build");
    let d0 = solver.diagnostics();
    solver.advance_to(0.2).expect("stable");
    let d1 = solver.diagnostics();
    let drift = (d1.total_energy() - d0.total_energy()) / d0.total_energy();
    println!(
        "hot RZ compression: kinetic {:.5} -> {:.5}, total {:.6} -> {:.6}, drift {drift:.2e}",
        d0.kinetic_energy,
        d1.kinetic_energy,
        d0.total_energy(),
        d1.total_energy()
    );
    assert!(drift.abs() < 2e-4, "{drift:e}");
}

/// What an axisymmetric case refuses, each a clear error naming its key.
#[test]
fn the_case_refuses_rz_outside_2d_and_bodies_at_negative_radius() {
    let text = compression(1.0, 0.1);
    let three = text
        .replace("dimension = 2", "dimension = 3")
        .replace("velocity = [-0.25, -0.25]", "")
        .replace("velocity_gradient = [[-1.0, 0.0], [0.0, -1.0]]", "")
        .replace("[0.0, 0.0]", "[0.0, 0.0, 0.0]")
        .replace("[0.5, 0.5]", "[0.5, 0.5, 0.5]");
    let error = Case::from_toml_str(&three, &[]).expect_err("3D RZ");
    assert!(error.to_string().contains("domain.axisymmetric"), "{error}");
    let left = case(&text.replace("min = [0.0, 0.0]", "min = [-0.1, 0.0]"), &[]);
    let Err(error) = scene::build(&left) else { panic!("r < 0 accepted") };
    assert!(error.to_string().contains("bodies[0].shape") && error.to_string().contains("r = x"), "{error}");
    let summation =
        text.replace("energy = \"compatible\"", "energy = \"compatible\"\ndensity = \"summation\"");
    let error = Case::from_toml_str(&summation, &[]).expect_err("summation");
    assert!(error.to_string().contains("simulation.density"), "{error}");
    let plane = text.replace("axis = \"y\"", "axis = \"x\"");
    let error = Case::from_toml_str(&plane, &[]).expect_err("x plane");
    assert!(error.to_string().contains("domain.axisymmetric"), "{error}");
}

/// The Taylor bar of cases/taylor_bar.toml in RZ: the bar's (r, z) section, x the radius (0 to
/// 3.2 mm) and y the axis (0 to 32.4 mm), 8 x 81 = 648 rings at dx = 0.4 mm (the 3D bar: 16,848
/// particles); the 3D case's material, impact (227 m/s onto the rigid wall y = 0), viscosity
/// and h = 2 dx, without the kernel-gradient correction (no RZ form yet). Not shipped as
/// cases/taylor_bar_rz.toml while it goes unstable (below).
const TAYLOR_BAR_RZ: &str = r#"
[simulation]
name = "taylor_bar_rz"
dimension = 2
formulation = "conventional"
kernel = "cubic-spline"
spacing = 0.04
smoothing_length_factor = 2.0
courant = 0.8
end_time = 80.0

[viscosity]
model = "von-neumann-richtmyer"
linear = 0.06
quadratic = 1.5

[domain]
axisymmetric = true

[[materials]]
name = "copper"
eos = { type = "linear", bulk_modulus = 1.3, reference_density = 8.93 }
strength = { type = "elastic-plastic", shear_modulus = 0.4333333333333333, yield_stress = 0.004, hardening_modulus = 0.001 }

[[bodies]]
name = "bar"
material = "copper"
shape = { type = "box", min = [0.0, 0.0], max = [0.32, 3.24] }
density = 8.93
velocity = [0.0, -0.0227]

[[walls]]
point = [0.0, 0.0]
normal = [0.0, 1.0]

[output]
interval = 10.0
"#;

/// The Taylor bar's length and face radius (mm) at its end time, and the run's wall time (s).
fn taylor_bar_rz(overrides: &[&str]) -> (f64, f64, f64) {
    let case = case(TAYLOR_BAR_RZ, overrides);
    let dx = case.simulation.spacing;
    let mut solver = scene::build(&case).expect("build");
    // The face layer: the particles within dx/2 of the lowest centre; its reach, the largest
    // radius among them (as sph_studies::taylor measures the 3D bar: R0 plus its growth).
    let reach = |s: &scene::State| {
        let x = s.position();
        let bottom = (0..s.active).map(|i| x[2 * i + 1]).fold(f64::INFINITY, f64::min);
        (0..s.active).filter(|&i| x[2 * i + 1] < bottom + 0.5 * dx).map(|i| x[2 * i]).fold(0.0, f64::max)
    };
    let start = reach(&solver.state());
    let clock = std::time::Instant::now();
    solver.advance_to(case.simulation.end_time).expect("stable");
    let seconds = clock.elapsed().as_secs_f64();
    let s = solver.state();
    let top = (0..s.active).map(|i| s.position()[2 * i + 1]).fold(f64::NEG_INFINITY, f64::max);
    (10.0 * (top + 0.5 * dx), 10.0 * (0.32 + reach(&s) - start), seconds)
}

/// The J2 Taylor bar in RZ against the 3D bar of cases/taylor_bar.toml at the same spacing and
/// numerics (no kernel-gradient correction, which has no RZ form yet): 20.59 mm long with a
/// 6.79 mm face (the 3D case's own measurement, `--set simulation.gradient_correction=none`).
/// The issue's targets: length within 1%, face radius within 3%. NOT MET: the RZ bar goes
/// unstable beside the axis and the wall at t = 2.3 us (particle 8, the second layer's ring
/// beside the axis, falls onto the face layer's while its density drops, then is ejected; the
/// energy guard stops the run), whatever the step (Courant 0.8 to 0.1), the smoothing length
/// (1.3 to 2 dx) or the linear viscosity; with the axis as a plain mirror (`s_j = +1`) it lasts
/// to 8.7 us. Left as the failing measurement it is.
#[test]
#[ignore = "fails: the RZ Taylor bar goes unstable beside the axis at 2.3 us (docs/theory.md)"]
fn taylor_bar_in_rz_against_the_3d_bar() {
    let (length, radius, seconds) = taylor_bar_rz(&[]);
    println!("RZ Taylor bar: length {length:.3} mm, face radius {radius:.3} mm, {seconds:.1} s");
    assert!((length / 20.59 - 1.0).abs() < 0.01, "{length}");
    assert!((radius / 6.79 - 1.0).abs() < 0.03, "{radius}");
}

/// A copper section at rest compressed to rho = 9.0 (p = 1.3 (9.0 / 8.93 - 1) = 0.0102 Mbar)
/// stays at rest away from its free faces, beside the axis too: the hoop stress is the
/// pressure, and the solid's hoop force `-(sigma_tt / (rho r)) G_i` balances the planar part.
/// Measured at t = 0.4 us over r, z < 0.1 cm (the longitudinal wave from the free faces, 0.46
/// cm/us, has run 0.18 cm of the 0.4 to there): 3.9e-8 cm/us, against the 2.5e-3 cm/us of the
/// release wave's particle velocity `p / (rho c)` that an unbalanced hoop force would show
/// as; bound 1e-6.
#[test]
fn a_solid_under_uniform_pressure_stays_at_rest_beside_the_axis() {
    let text = compression(1.0, 0.4)
        .replace("velocity = [-0.25, -0.25]\nvelocity_gradient = [[-1.0, 0.0], [0.0, -1.0]]", "")
        .replace("[viscosity]\nmodel = \"none\"", "[viscosity]\nmodel = \"von-neumann-richtmyer\"")
        .replace("energy = \"compatible\"\n", "")
        .replace(
            "eos = { type = \"ideal-gas\", gamma = 1.4 }",
            "eos = { type = \"linear\", bulk_modulus = 1.3, reference_density = 8.93 }\nstrength = { type = \"elastic-plastic\", shear_modulus = 0.4333333333333333, yield_stress = 0.004, hardening_modulus = 0.001 }",
        )
        .replace("density = 1.0\npressure = 1\n", "density = 9.0\n");
    let case = case(&text, &["simulation.spacing=0.02"]);
    let mut solver = scene::build(&case).expect("build");
    let start = solver.state();
    let inner: Vec<bool> = start.position().chunks(2).map(|x| x[0] < 0.1 && x[1] < 0.1).collect();
    solver.advance_to(0.4).expect("stable");
    let state = solver.state();
    let v = state.velocity();
    let fastest =
        (0..state.active).filter(|&i| inner[i]).map(|i| v[2 * i].hypot(v[2 * i + 1])).fold(0.0, f64::max);
    println!("solid under uniform pressure at rest: fastest inner speed {fastest:.3e} cm/us");
    assert!(fastest < 1e-6, "{fastest:e}");
}

/// Run times of the Taylor bar's first 2 us (before the RZ bar's instability) as the full 3D
/// bar, the quarter (two symmetry planes) and the RZ section, at dx = 0.4 mm with the same
/// numerics (no gradient correction): for docs/performance.md.
#[test]
#[ignore = "a timing for docs/performance.md: about a minute"]
fn taylor_bar_run_times() {
    let time = |case: Case| {
        let n = scene::build(&case).expect("build").len();
        let mut solver = scene::build(&case).expect("build");
        let clock = std::time::Instant::now();
        solver.advance_to(2.0).expect("stable");
        (n, solver.steps(), clock.elapsed().as_secs_f64())
    };
    let sets = ["simulation.gradient_correction=none", "simulation.end_time=2.0"];
    for (name, case) in [
        ("3D", case(&shipped("cases/taylor_bar.toml"), &sets)),
        ("quarter", case(&shipped("cases/taylor_bar_quarter.toml"), &sets)),
        ("RZ", case(TAYLOR_BAR_RZ, &["simulation.end_time=2.0"])),
    ] {
        let (n, steps, seconds) = time(case);
        println!("Taylor bar to 2 us, {name}: {n} particles, {steps} steps, {seconds:.2} s");
    }
}
