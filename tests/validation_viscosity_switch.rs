//! The viscosity switch of Morris and Monaghan (1997), `viscosity.switch = "morris-monaghan"`:
//! its update rule, that it takes the viscosity away from a smooth sound wave (which Monaghan's
//! fixed `alpha` damps), and that it turns it on at Sod's shock.

use sph_core::case::Case;
use sph_core::scene;
use sph_core::viscosity::MorrisMonaghan;
use sph_core::Real;

mod common;

const SWITCH: MorrisMonaghan = MorrisMonaghan { alpha_min: 0.1, alpha_max: 1.0, decay: 0.2 };

#[test]
fn alpha_decays_to_its_floor_and_rises_under_compression_within_its_bounds() {
    // No compression: alpha - alpha_min decays as exp(-t / tau), tau = h / (l c); the implicit
    // step is within (dt / tau)^2 of it per step.
    let (h, c, dt) = (0.02, 1.0, 1e-3);
    let tau = h / (SWITCH.decay * c);
    let mut alpha = 1.0;
    for _ in 0..100 {
        alpha = SWITCH.step(alpha, 0.0, h, c, dt);
    }
    let exact = 0.1 + 0.9 * (-100.0 * dt / tau).exp();
    assert!((alpha - exact).abs() < 100.0 * (dt / tau).powi(2), "{alpha} against {exact}");
    // Strong compression drives it to alpha_max, never beyond; expansion is not a source.
    let mut a = 0.1;
    for _ in 0..1000 {
        a = SWITCH.step(a, -1e3, h, c, 1e-2);
        assert!((0.1..=1.0).contains(&a), "{a}");
    }
    assert!(a > 0.99, "{a}");
    assert!(SWITCH.step(0.5, 1e3, h, c, 1e-2) < 0.5);
    // Any step keeps alpha within [alpha_min, alpha_max].
    for dt in [1e-6, 1e-2, 1.0, 1e6] {
        for div in [-1e6, -1.0, 0.0, 1.0] {
            let a = SWITCH.step(1.0, div, h, c, dt);
            assert!((0.1..=1.0 + 1e-15).contains(&a), "dt {dt} div {div}: {a}");
        }
    }
}

/// A closed tube of gas (rho = 1, p = 1, gamma 1.4) ringing in its fundamental mode, u = A sin(pi
/// x), A = 1e-3 (Mach 8.5e-4), for one period 2 / c: the kinetic energy at the end over the
/// start, and the largest alpha at the end.
fn ringing(overrides: &[&str]) -> (Real, Real) {
    let mut o: Vec<String> = [
        "viscosity.model=\"monaghan\"",
        "bodies.1.density=1",
        "bodies.1.pressure=1",
        "bodies.3.density=1",
        "bodies.3.pressure=1",
        "simulation.initial_density=\"given\"",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    o.extend(overrides.iter().map(|s| s.to_string()));
    let case = common::sod_case(&o);
    let mut solver = scene::build(&case).expect("build");
    let state = solver.state();
    let u: Vec<Real> =
        (0..solver.len())
            .map(|i| {
                if i < state.active {
                    1e-3 * (std::f64::consts::PI * state.position()[i]).sin()
                } else {
                    0.0
                }
            })
            .collect();
    solver.set_velocity(&u).expect("velocities");
    let k0 = solver.diagnostics().kinetic_energy;
    let period = 2.0 / (1.4 as Real).sqrt();
    solver.advance_to(period).expect("stable");
    let alpha = solver.state().viscosity_alpha().map_or(0.0, |a| a.iter().cloned().fold(0.0, Real::max));
    (solver.diagnostics().kinetic_energy / k0, alpha)
}

/// Measured (100 particles, one period): Monaghan's fixed alpha = 1 keeps 0.891 of the wave's
/// kinetic energy (its linear term damps any compression), with the switch 0.971: alpha stays at
/// its floor (largest 0.1002; the wave's compression, of order A pi = 3e-3 per unit time, is a
/// tiny source), and the switch loses 0.27 of what the fixed viscosity loses (alpha_min / alpha
/// = 0.1 of the viscous part, plus what is not viscous). The bounds: at most half, and alpha
/// below 0.15.
#[test]
fn the_switch_spares_a_smooth_sound_wave() {
    let (fixed, _) = ringing(&[]);
    let (switched, alpha) = ringing(&["viscosity.switch=\"morris-monaghan\""]);
    println!("kinetic energy after one period: fixed alpha {fixed:.5}, switch {switched:.5} (largest alpha {alpha:.4})");
    assert!(fixed < 0.99, "the fixed viscosity damps the wave: {fixed}");
    assert!(1.0 - switched < (1.0 - fixed) / 2.0, "{switched} against {fixed}");
    assert!(alpha < 0.15, "{alpha}");
}

/// On Sod's tube at t = 0.2 the switch is on at the shock and off ahead of it. Measured (100
/// particles): the largest alpha within 0.03 of the exact shock is 0.42; in the gas ahead of it
/// the largest is 0.100055 (the walls' slight mismatch compresses it a little). The bounds: three
/// times the floor at the shock, within 1e-3 of the floor ahead (20 times the measured rise).
#[test]
fn the_switch_is_on_at_sods_shock() {
    let run = common::run_sod(
        "conventional",
        100,
        0.125,
        &["viscosity.model=\"monaghan\"", "viscosity.switch=\"morris-monaghan\""],
    )
    .expect("stable");
    let (s, x) = (&run.state, run.state.position());
    let alpha = s.viscosity_alpha().expect("the switch's field");
    // The exact shock: the last point (on a fine grid) still denser than the gas ahead.
    let shock = (0..=10_000)
        .map(|k| 0.5 + 0.5 * k as Real / 10_000.0)
        .filter(|&x| run.exact.sample(x, 0.2).density > 0.126)
        .fold(0.5, Real::max);
    let at_shock =
        (0..s.active).filter(|&i| (x[i] - shock).abs() < 0.03).map(|i| alpha[i]).fold(0.0, Real::max);
    let ahead =
        (0..s.active).filter(|&i| x[i] > shock + 0.05 && x[i] < 1.0).map(|i| alpha[i]).fold(0.0, Real::max);
    println!("alpha at the shock {at_shock:.3}, ahead of it {ahead:.6}; L1 {:?}", run.l1);
    assert!(at_shock > 3.0 * 0.1, "{at_shock}");
    assert!((ahead - 0.1).abs() < 1e-3, "{ahead}");
}

#[test]
fn the_switch_needs_monaghans_viscosity() {
    let text = common::sod_text();
    let error = Case::from_toml_str(&text, &["viscosity.switch=\"morris-monaghan\"".to_string()])
        .expect_err("von Neumann-Richtmyer has no alpha");
    assert!(error.to_string().contains("viscosity.switch"), "{error}");
}

#[test]
fn a_restart_continues_the_switched_run_bit_for_bit() {
    let o: Vec<String> = ["viscosity.model=\"monaghan\"", "viscosity.switch=\"morris-monaghan\""]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let case = common::sod_case(&o);
    let mut whole = scene::build(&case).expect("build");
    whole.advance_to(0.1).expect("stable");
    let mut resumed = scene::resume(&case, &whole.restart()).expect("resume");
    whole.advance_to(0.2).expect("stable");
    resumed.advance_to(0.2).expect("stable");
    let (a, b) = (whole.state(), resumed.state());
    assert_eq!(a.viscosity_alpha(), b.viscosity_alpha());
    assert_eq!(a.density(), b.density());
    assert_eq!(a.position(), b.position());
}
