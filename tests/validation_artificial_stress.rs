//! Monaghan's artificial stress against the tensile instability: a 2D elastic steel strip pulled
//! apart by its two ends (boundary particles moving outwards at 0.005 cm/us each, so the strip
//! is in growing uniaxial tension). Without the artificial stress the lattice clumps into pairs;
//! with it (epsilon = 0.3, n = 4) the particles stay apart and the strip carries the load.
//! Measured at t = 4 us (2% nominal strain; quasi-static plane-strain stress E/(1-nu^2) 0.02 =
//! 0.046 Mbar), the same to 3 digits for the three formulations: smallest pair distance over dx
//! 0.53 without and 0.84 with (never below 0.81 with); mean axial stress 0.0028 Mbar without (the
//! strip has clumped apart) and 0.039 with.

use sph_core::case::Case;
use sph_core::scene::{self, State};

fn strip(formulation: &str, artificial: bool, end_time: f64) -> Case {
    let extra = if artificial { "[artificial_stress]\nepsilon = 0.3\nexponent = 4\n" } else { "" };
    let text = format!(
        r#"
[simulation]
dimension = 2
formulation = "{formulation}"
spacing = 0.02
courant = 0.8
end_time = {end_time}

[[materials]]
name = "steel"
eos = {{ type = "linear", bulk_modulus = 1.75, reference_density = 7.8 }}
strength = {{ type = "elastic", shear_modulus = 0.8076923076923077 }}

[[bodies]]
name = "strip"
material = "steel"
shape = {{ type = "box", min = [0.0, 0.0], max = [2.0, 0.4] }}
density = 7.8

[[bodies]]
name = "left grip"
material = "steel"
shape = {{ type = "box", min = [-0.08, 0.0], max = [0.0, 0.4] }}
density = 7.8
velocity = [-0.005, 0.0]
boundary = true

[[bodies]]
name = "right grip"
material = "steel"
shape = {{ type = "box", min = [2.0, 0.0], max = [2.08, 0.4] }}
density = 7.8
velocity = [0.005, 0.0]
boundary = true
{extra}"#
    );
    Case::from_toml_str(&text, &[]).expect("valid")
}

/// The smallest distance between two evolving particles, over dx.
fn closest_pair(s: &State, dx: f64) -> f64 {
    let p = |i: usize| (s.position()[2 * i], s.position()[2 * i + 1]);
    let mut best = f64::INFINITY;
    for i in 0..s.active {
        for j in i + 1..s.active {
            let (a, b) = (p(i), p(j));
            best = best.min((a.0 - b.0).hypot(a.1 - b.1));
        }
    }
    best / dx
}

/// The smallest pair distance over dx at each of `samples` times up to `end`, and the mean
/// axial stress at the end.
fn pull(formulation: &str, artificial: bool, end: f64, samples: usize) -> (Vec<f64>, f64) {
    let mut s = scene::build(&strip(formulation, artificial, end)).expect("build");
    let mut history = Vec::new();
    for k in 1..=samples {
        if s.advance_to(end * k as f64 / samples as f64).is_err() {
            history.push(0.0);
            break;
        }
        history.push(closest_pair(&s.state(), 0.02));
    }
    let st = s.state();
    let stress = st.stress().expect("solid");
    let sxx = (0..st.active).map(|i| stress[4 * i]).sum::<f64>() / st.active as f64;
    (history, sxx)
}

#[test]
fn artificial_stress_keeps_a_strip_in_tension_from_clumping() {
    for f in ["conventional", "moving-frame-form1", "moving-frame-form2"] {
        let (without, s_without) = pull(f, false, 4.0, 8);
        let (with, s_with) = pull(f, true, 4.0, 8);
        println!("{f}: min pair distance / dx without {without:.3?} (sxx {s_without:.4}), with {with:.3?} (sxx {s_with:.4})");
        let quasi_static = 2.1 / (1.0 - 0.3 * 0.3) * 0.02;
        assert!(*without.last().unwrap() < 0.6, "{f}: without artificial stress the strip should clump");
        assert!(s_without < 0.2 * quasi_static, "{f}: without it the clumped strip should lose its load");
        assert!(with.iter().all(|&d| d > 0.75), "{f}: with artificial stress no pair may close in: {with:?}");
        assert!(s_with > 0.7 * quasi_static, "{f}: with it the strip should carry the load: {s_with}");
    }
}
