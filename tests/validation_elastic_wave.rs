//! An elastic wave with an analytic answer: a steel bar in uniaxial strain (1D) whose left half
//! moves at v = 0.002 cm/us into its right half at rest. Two waves leave the step at the
//! longitudinal speed c = sqrt((K + 4G/3) / rho) = 0.602 cm/us, and between them the material
//! moves at v/2 under the stress sigma_xx = -rho c v / 2. And a 2D shear wave, which sees the
//! shear modulus alone.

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
    let (rho, k, g, v): (f64, f64, f64, f64) = (7.8, 1.75, 0.8076923076923077, 0.002);
    let c = ((k + 4.0 * g / 3.0) / rho).sqrt();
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

/// A shear wave: a 2D steel block (2 x 1 cm, dx = 0.01 cm, plane strain) whose lower half moves
/// at +v along x and upper half at -v. Two shear waves leave the interface at
/// `c_s = sqrt(G / rho) = 0.3218 cm/us`, and between them `sigma_xy = -rho c_s v`. Measured in
/// the column x = 1 (the free ends' disturbance has not reached it by t = 1 us): the front (where
/// `sigma_xy` passes half its plateau) at 0.973 c_s t, converging at first order in dx (0.950,
/// 0.973, 0.987 at dx 0.02, 0.01, 0.005: the front is smeared over the kernel), and the plateau at
/// 0.98 rho c_s v. The longitudinal test above does not see G alone.
#[test]
fn shear_wave_speed_and_stress_match_elasticity() {
    let (rho, g, v, t): (f64, f64, f64, f64) = (7.8, 0.8076923076923077, 0.001, 1.0);
    let c_s = (g / rho).sqrt();
    let amplitude = -rho * c_s * v;
    for f in ["conventional", "moving-frame-form1", "moving-frame-form2"] {
        let text = format!(
            r#"
[simulation]
dimension = 2
formulation = "{f}"
spacing = 0.01
smoothing_length_factor = 1.3
courant = 0.8
end_time = {t}

[[materials]]
name = "steel"
eos = {{ type = "linear", bulk_modulus = 1.75, reference_density = 7.8 }}
strength = {{ type = "elastic", shear_modulus = {g} }}

[[bodies]]
name = "lower"
material = "steel"
shape = {{ type = "box", min = [0.0, 0.0], max = [2.0, 0.5] }}
density = 7.8
velocity = [{v}, 0.0]

[[bodies]]
name = "upper"
material = "steel"
shape = {{ type = "box", min = [0.0, 0.5], max = [2.0, 1.0] }}
density = 7.8
velocity = [-{v}, 0.0]
"#
        );
        let case = Case::from_toml_str(&text, &[]).expect("valid");
        let mut s = scene::build(&case).expect("build");
        s.advance_to(t).expect("stable");
        let st = s.state();
        let stress = st.stress.as_ref().expect("solid");
        // The upper half of the column x = 1, from the top down: (y, sigma_xy).
        let mut column: Vec<(f64, f64)> = (0..st.active)
            .filter(|&i| (st.position[2 * i] - 1.0).abs() < 0.03 && st.position[2 * i + 1] > 0.5)
            .map(|i| (st.position[2 * i + 1], stress[4 * i + 1]))
            .collect();
        column.sort_by(|a, b| b.0.total_cmp(&a.0));
        let k = column.iter().position(|p| p.1 < 0.5 * amplitude).expect("a shear front");
        let ((y1, s1), (y2, s2)) = (column[k - 1], column[k]);
        let front = y1 + (y2 - y1) * (0.5 * amplitude - s1) / (s2 - s1) - 0.5;
        let plateau: Vec<f64> =
            column.iter().filter(|p| p.0 > 0.55 && p.0 < 0.4 + c_s * t).map(|p| p.1).collect();
        let mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
        println!(
            "{f}: shear front at {:.4} of c_s t, plateau {:.4} of rho c_s v",
            front / (c_s * t),
            mean / amplitude
        );
        assert!((front / (c_s * t) - 1.0).abs() < 0.04, "{f}: front at {front} against {}", c_s * t);
        assert!((mean / amplitude - 1.0).abs() < 0.05, "{f}: plateau {mean} against {amplitude}");
    }
}
