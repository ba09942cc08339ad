//! "The parallel loops must not change what the solver computes, only who computes it": a 2D
//! run on 1 and on 2 threads gives bit-identical states.

use sph_core::case::Case;
use sph_core::scene;

/// The repository's 2D tube (200 x 8 particles): enough particles that rayon splits the loops.
fn case(formulation: &str) -> Case {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/shock_tube_2d.toml"))
        .expect("cases/shock_tube_2d.toml");
    Case::from_toml_str(&text, &[format!("simulation.formulation={formulation}")]).expect("valid case")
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

/// The same for the total-Lagrangian scheme, whose loops run over the reference pairs, on the
/// block impact (2,000 particles) with a re-referencing threshold its contact layer passes within
/// the first steps, so that the rebuilt reference is covered too.
#[test]
fn one_and_two_threads_give_identical_total_lagrangian_states() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml"))
        .expect("cases/block.toml");
    let overrides =
        ["simulation.formulation=total-lagrangian", "simulation.rereference_strain=1e-3"].map(String::from);
    let case = Case::from_toml_str(&text, &overrides).expect("valid case");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| {
            let mut s = scene::build(&case).expect("build");
            s.advance_to(0.5).expect("stable");
            (s.steps(), s.state())
        })
    };
    let (steps1, one) = run(1);
    let (steps2, two) = run(2);
    assert!(steps1 > 10);
    assert_eq!(steps1, steps2);
    assert_eq!(one, two, "1 and 2 threads differ");
}
