//! An elastic wave with an analytic answer: a steel bar in uniaxial strain (1D) whose left half
//! moves at v = 0.002 cm/us into its right half at rest. Two waves leave the step at the
//! longitudinal speed c = sqrt((K + 4G/3) / rho) = 0.602 cm/us, and between them the material
//! moves at v/2 under the stress sigma_xx = -rho c v / 2.

use sph_core::case::Case;
use sph_core::scene;

fn bar(formulation: &str) -> Case {
    let text = format!(
        r#"
[simulation]
dimension = 1
formulation = "{formulation}"
spacing = 0.005
smoothing_length_factor = 1.3
courant = 0.8
end_time = 2.0

[[materials]]
name = "steel"
eos = {{ type = "linear", bulk_modulus = 1.75, reference_density = 7.8 }}
strength = {{ type = "elastic", shear_modulus = 0.8076923076923077 }}

[[bodies]]
name = "left"
material = "steel"
shape = {{ type = "box", min = [0.0], max = [2.0] }}
density = 7.8
velocity = [0.002]

[[bodies]]
name = "right"
material = "steel"
shape = {{ type = "box", min = [2.0], max = [4.0] }}
density = 7.8
"#
    );
    Case::from_toml_str(&text, &[]).expect("valid")
}

#[test]
fn wave_speed_and_stress_amplitude_match_elasticity() {
    let (rho, k, g, v) = (7.8, 1.75, 0.8076923076923077, 0.002);
    let c = ((k + 4.0 * g / 3.0) / rho as f64).sqrt();
    let amplitude = -rho * c * v / 2.0;
    let t = 2.0;
    for f in ["conventional", "moving-frame-form1", "moving-frame-form2"] {
        let mut s = scene::build(&bar(f)).expect("build");
        let x0: Vec<f64> = s.state().position.clone();
        s.advance_to(t).expect("stable");
        let st = s.state();
        let stress = st.stress.as_ref().expect("solid");
        // The plateau between the two fronts (away from them by 0.3 cm).
        let plateau: Vec<usize> = (0..st.active).filter(|&i| (x0[i] - 2.0).abs() < c * t - 0.3).collect();
        let mean = plateau.iter().map(|&i| stress[i]).sum::<f64>() / plateau.len() as f64;
        // The right-going front: the first particle (from the right) whose stress passes half
        // the amplitude, by initial position.
        let front = (0..st.active)
            .filter(|&i| x0[i] > 2.0 && stress[i] < 0.5 * amplitude)
            .map(|i| x0[i])
            .fold(f64::NEG_INFINITY, f64::max);
        let speed = (front - 2.0) / t;
        println!(
            "{f}: plateau stress {mean:.5e} (exact {amplitude:.5e}), front speed {speed:.4} (c = {c:.4})"
        );
        assert!((mean / amplitude - 1.0).abs() < 0.05, "{f}: stress amplitude {mean} vs {amplitude}");
        assert!((speed / c - 1.0).abs() < 0.02, "{f}: wave speed {speed} vs {c}");
    }
}
