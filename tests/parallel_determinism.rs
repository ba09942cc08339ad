//! "The parallel loops must not change what the solver computes, only who computes it": a 2D
//! run on 1 and on 2 threads gives bit-identical states.

mod common;

use sph_core::case::Case;
use sph_core::scene;

/// A weak 2D shock tube with a sliding right half, 200 x 8 particles with free surfaces: enough
/// particles that rayon splits the loops. (Form 2 goes unstable on stronger 2D tubes.)
fn case(formulation: &str) -> Case {
    let text = format!(
        r#"
[simulation]
dimension = 2
formulation = "{formulation}"
spacing = 0.005
smoothing_length_factor = 1.3
end_time = 0.06

[[materials]]
name = "gas"
eos = {{ type = "ideal-gas", gamma = 1.4 }}

[[bodies]]
name = "left"
material = "gas"
shape = {{ type = "box", min = [0.0, 0.0], max = [0.5, 0.04] }}
density = 1.0
pressure = 1.0

[[bodies]]
name = "right"
material = "gas"
shape = {{ type = "box", min = [0.5, 0.0], max = [1.0, 0.04] }}
density = 1.0
pressure = 0.5
velocity = [0.0, 0.1]
"#
    );
    Case::from_toml_str(&text, &[]).expect("valid case")
}

#[test]
fn one_and_two_threads_give_identical_states() {
    for f in ["conventional", "moving-frame-form1", "moving-frame-form2"] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| {
                let mut s = scene::build(&case(f)).expect("build");
                assert!(s.len() > 1500);
                s.advance_to(0.06).expect("stable");
                (s.steps(), s.state())
            })
        };
        let (steps1, one) = run(1);
        let (steps2, two) = run(2);
        assert!(steps1 > 10);
        assert_eq!(steps1, steps2, "{f}");
        assert_eq!(one, two, "{f}: 1 and 2 threads differ");
    }
}
