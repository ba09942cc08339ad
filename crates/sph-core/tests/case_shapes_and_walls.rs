//! The cylinder shape, walls and the artificial stress section: what they build, and the keys
//! their errors name.

use sph_core::case::Case;
use sph_core::scene;

fn bar(extra: &str, dimension: usize) -> String {
    format!(
        r#"
[simulation]
dimension = {dimension}
spacing = 0.04
end_time = 1.0

[[materials]]
name = "copper"
eos = {{ type = "linear", bulk_modulus = 1.3, reference_density = 8.93 }}
strength = {{ type = "elastic", shear_modulus = 0.43 }}

[[bodies]]
name = "bar"
material = "copper"
shape = {{ type = "cylinder", base = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 2.0], radius = 0.32, length = 0.4 }}
density = 8.93
{extra}"#
    )
}

fn error_key(text: &str) -> Option<String> {
    match Case::from_toml_str(text, &[]) {
        Err(e) => e.key,
        Ok(case) => scene::build(&case).err().and_then(|e| e.key),
    }
}

#[test]
fn a_cylinder_fills_its_volume_symmetrically_about_its_axis() {
    let case = Case::from_toml_str(&bar("", 3), &[]).expect("valid");
    let st = scene::build(&case).expect("build").state();
    let n = st.active;
    assert_eq!(n % 10, 0, "10 equal layers");
    let per_layer = n / 10;
    // Cell centres within the radius: the lattice's area is within 4% of pi R^2.
    let area = per_layer as f64 * 0.04 * 0.04;
    assert!((area / (std::f64::consts::PI * 0.32 * 0.32) - 1.0).abs() < 0.04, "{per_layer} per layer");
    for i in 0..n {
        let (x, y, z) = (st.position()[3 * i], st.position()[3 * i + 1], st.position()[3 * i + 2]);
        assert!(x.hypot(y) <= 0.32 + 1e-12 && z > 0.0 && z < 0.4);
        // Mirror images about both cross axes are particles too.
        for (mx, my) in [(-x, y), (x, -y), (y, x)] {
            let found = (0..n).any(|j| {
                (st.position()[3 * j] - mx).abs() < 1e-12
                    && (st.position()[3 * j + 1] - my).abs() < 1e-12
                    && (st.position()[3 * j + 2] - z).abs() < 1e-12
            });
            assert!(found, "no mirror of particle {i}");
        }
    }
}

#[test]
fn bad_shapes_walls_and_artificial_stress_name_their_key() {
    assert_eq!(error_key(&bar("", 2)).as_deref(), Some("bodies[0].shape.type"));
    let behind = "[[walls]]\npoint = [0.0, 0.0, 0.1]\nnormal = [0.0, 0.0, 1.0]\n";
    assert_eq!(error_key(&bar(behind, 3)).as_deref(), Some("walls[0].point"));
    let zero = "[[walls]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\n";
    assert_eq!(error_key(&bar(zero, 3)).as_deref(), Some("walls[0].normal"));
    let short = "[[walls]]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n";
    assert_eq!(error_key(&bar(short, 3)).as_deref(), Some("walls[0]"));
    let exponent = "[artificial_stress]\nexponent = 0\n";
    assert_eq!(error_key(&bar(exponent, 3)).as_deref(), Some("artificial_stress.exponent"));
    let fluid = bar("[artificial_stress]\n", 3)
        .replace("strength = { type = \"elastic\", shear_modulus = 0.43 }", "");
    assert_eq!(error_key(&fluid).as_deref(), Some("artificial_stress"));
    // Contact separates bodies only in the solid pair loops: a fluid case asking for it is refused.
    let two = "[[bodies]]\nname = \"cap\"\nmaterial = \"copper\"\n\
               shape = { type = \"box\", min = [-0.1, -0.1, 0.5], max = [0.1, 0.1, 0.6] }\ndensity = 8.93\n\
               [[contact]]\nbodies = [\"bar\", \"cap\"]\n";
    assert_eq!(error_key(&bar(two, 3)), None);
    let fluid = bar(two, 3).replace("strength = { type = \"elastic\", shear_modulus = 0.43 }", "");
    assert_eq!(error_key(&fluid).as_deref(), Some("contact"));
    let below = "[[walls]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n[artificial_stress]\n";
    assert_eq!(error_key(&bar(below, 3)), None);
}

#[test]
fn a_wall_stops_a_body_and_sends_it_back() {
    // An elastic bar 0.4 cm long dropped onto a wall at 0.002 cm/us bounces. Measured at 4 us:
    // momentum -2.38e-3 -> +1.82e-3 (the rest rings on in lateral and axial vibration), total
    // energy +1.3%, lowest centre 0.021 cm (rest: 0.02), sideways momentum zero.
    let wall =
        "velocity = [0.0, 0.0, -0.002]\n[[walls]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n";
    let case = Case::from_toml_str(&bar(wall, 3), &["simulation.end_time=4.0".into()]).expect("valid");
    let mut s = scene::build(&case).expect("build");
    let p0 = s.diagnostics().momentum[2];
    let e0 = s.diagnostics().total_energy();
    s.advance_to(4.0).expect("stable");
    let d = s.diagnostics();
    let st = s.state();
    let lowest = (0..st.active).map(|i| st.position()[3 * i + 2]).fold(f64::INFINITY, f64::min);
    println!(
        "momentum {p0:.4e} -> {:.4e}, energy {e0:.4e} -> {:.4e}, lowest {lowest:.4}",
        d.momentum[2],
        d.total_energy()
    );
    assert!(d.momentum[2] > 0.5 * p0.abs(), "did not bounce: {:.3e} from {p0:.3e}", d.momentum[2]);
    assert!(lowest > 0.0, "a particle went through the wall");
    assert!((d.total_energy() / e0 - 1.0).abs() < 0.03, "energy {e0:e} -> {:e}", d.total_energy());
    assert!(
        d.momentum[0].abs() < 1e-12 * p0.abs() && d.momentum[1].abs() < 1e-12 * p0.abs(),
        "frictionless: no sideways push"
    );
}
