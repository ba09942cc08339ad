//! Two elastic steel spheres meeting head-on (3D, through contact), against Hertz's theory.
//!
//! Spheres of radius R = 0.5 cm (E = 2.1 Mbar, nu = 0.3, rho = 7.8 g/cm^3) approach at a
//! relative 0.01 cm/us. Hertz (Johnson, Contact Mechanics, 1985, section 11.4): with
//! `m* = m/2`, `R* = R/2`, `E* = E / (2 (1 - nu^2))`, the contact lasts
//! `t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5)` = 11.94 us, six times the longitudinal wave's
//! transit of a sphere (1.66 us), so the quasi-static theory holds; the contact radius reaches
//! `a = 0.20 R` and the restitution is 1.
//!
//! What the lattice spheres give (measured with this test's set-up, `R/dx` particles a radius):
//!
//! | R/dx | particles | t_c / Hertz | restitution |
//! |---|---:|---:|---:|
//! | 6 | 1,824 | 0.768 | 0.985 |
//! | 8 | 4,352 | 0.754 | 0.990 |
//! | 12 | 14,416 | 0.822 | 0.980 |
//! | 16 | 34,512 | 0.817 | 0.976 |
//!
//! The contact is 18-25% short, and at R/dx = 8 and 12 it lasts the same at a fifth of the speed
//! (9.05 and 9.90 us at 0.002 cm/us, where Hertz gives 16.5): the spheres meet as linear springs,
//! not as Hertz contacts. The cause is the lattice: each sphere's outermost layer is a flat facet
//! of radius about `sqrt(R dx)` (0.35 R at R/dx = 8), wider than Hertz's contact radius, so the
//! spheres touch as two flat punches. Hertz needs the facet well inside the contact, `sqrt(R dx)
//! << 0.2 R`, that is R/dx of order 100 (about 4 million particles a sphere): beyond this
//! machine. The test pins the measured behaviour at R/dx = 8 and the elastic rebound.

use sph_core::case::Case;
use sph_core::fields::{Field, FieldData};
use sph_core::scene;

const R: f64 = 0.5;
const SPEED: f64 = 0.01;
const GAP: f64 = 0.02;

fn hertz_contact_time() -> f64 {
    let (rho, e, nu) = (7.8, 2.1, 0.3);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let (m_eff, r_eff, e_eff) = (m / 2.0, R / 2.0, e / (2.0 * (1.0 - nu * nu)));
    2.868 * (m_eff * m_eff / (r_eff * e_eff * e_eff * SPEED)).powf(0.2)
}

fn spheres(per_radius: usize) -> Case {
    let (k, g) = (2.1 / (3.0 * (1.0 - 0.6)), 2.1 / (2.0 * 1.3));
    let z = R + GAP / 2.0;
    let text = format!(
        r#"
[simulation]
dimension = 3
spacing = {dx}
smoothing_length_factor = 1.3
courant = 0.8
end_time = 1.0

[viscosity]
model = "von-neumann-richtmyer"
linear = 0.06
quadratic = 1.5

[[materials]]
name = "steel"
eos = {{ type = "linear", bulk_modulus = {k}, reference_density = 7.8 }}
strength = {{ type = "elastic", shear_modulus = {g} }}

[[bodies]]
name = "upper"
material = "steel"
shape = {{ type = "sphere", centre = [0, 0, {z}], radius = {R} }}
density = 7.8
velocity = [0, 0, {down}]

[[bodies]]
name = "lower"
material = "steel"
shape = {{ type = "sphere", centre = [0, 0, -{z}], radius = {R} }}
density = 7.8
velocity = [0, 0, {up}]

[[contact]]
bodies = ["upper", "lower"]
"#,
        dx = R / per_radius as f64,
        down = -SPEED / 2.0,
        up = SPEED / 2.0,
    );
    Case::from_toml_str(&text, &[]).unwrap()
}

#[test]
fn two_lattice_spheres_rebound_elastically_with_a_contact_shorter_than_hertz() {
    let case = spheres(8);
    let mut sim = scene::build(&case).unwrap();
    let FieldData::Real(mass) = sim.field(Field::Mass).unwrap() else { panic!("masses are real") };
    let FieldData::Integer(body) = sim.field(Field::Body).unwrap() else { panic!("bodies are integers") };
    let momentum = |sim: &dyn scene::Solver| {
        let FieldData::Real(v) = sim.field(Field::Velocity).unwrap() else { panic!("velocities are real") };
        let mut p = [0.0; 2];
        for i in 0..mass.len() {
            p[body[i] as usize] += mass[i] * v[3 * i + 2];
        }
        p
    };
    let upper_mass: f64 = (0..mass.len()).filter(|&i| body[i] == 0).map(|i| mass[i]).sum();
    let hertz = hertz_contact_time();
    let (mut start, mut end) = (None, 0.0);
    let mut before = momentum(&*sim);
    while sim.time() < GAP / SPEED + 2.5 * hertz {
        let t = sim.time();
        sim.step().unwrap();
        let now = momentum(&*sim);
        // Without contact each sphere's momentum is constant (the pair forces within a body are
        // antisymmetric): any change is the contact force.
        if (now[0] - before[0]).abs() > 1e-7 * upper_mass * SPEED {
            start.get_or_insert(t);
            end = sim.time();
        }
        // Contact forces are equal and opposite: the total momentum stays zero.
        assert!((now[0] + now[1]).abs() < 1e-12 * upper_mass * SPEED, "momentum {:?}", now);
        before = now;
    }
    let start = start.expect("the spheres met");
    let ratio = (end - start) / hertz;
    let restitution = before[0] / upper_mass / (SPEED / 2.0);
    eprintln!(
        "Hertz: t_c = {:.3} us against {hertz:.3} (ratio {ratio:.3}), restitution {restitution:.3}",
        end - start
    );
    // The contact starts as the nominal surfaces meet (facing particles one spacing apart);
    // measured 0.09 us early, two steps.
    assert!((start - GAP / SPEED).abs() < 0.15, "contact from t = {start}");
    // Measured 0.754; the band is the resolution study's 0.75-0.82 with a margin of 0.05.
    assert!(ratio > 0.70 && ratio < 0.87, "t_c / Hertz = {ratio}");
    // Elastic: measured 0.990, the loss the artificial viscosity takes; at most 3% allowed.
    assert!(restitution > 0.97 && restitution < 1.0 + 1e-9, "restitution {restitution}");
}
