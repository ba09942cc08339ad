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

/// The same for the space's boundaries: a jittered periodic box whose flow crosses the faces
/// (`cases/periodic_flow.toml`) and the block impact as a half with a symmetry plane, whose
/// neighbour rows hold mirror images.
#[test]
fn one_and_two_threads_give_identical_states_with_periodic_axes_and_symmetry_planes() {
    let read = |name: &str| {
        std::fs::read_to_string(format!("{}/cases/{name}", env!("CARGO_MANIFEST_DIR"))).expect("the case")
    };
    let scenes = [
        (read("periodic_flow.toml"), vec!["bodies.0.jitter=0.1", "simulation.end_time=0.5"]),
        (read("block.toml"), vec!["domain.symmetry=[{ axis = \"x\", at = 0.5 }]", "simulation.end_time=0.5"]),
    ];
    for (text, set) in &scenes {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let case = Case::from_toml_str(text, &set).expect("valid case");
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| {
                let mut s = scene::build(&case).expect("build");
                s.advance_to(case.simulation.end_time).expect("stable");
                (s.steps(), s.state())
            })
        };
        let (steps1, one) = run(1);
        let (steps2, two) = run(2);
        assert!(steps1 > 10, "{set:?}");
        assert_eq!(steps1, steps2, "{set:?}");
        assert_eq!(one, two, "{set:?}: 1 and 2 threads differ");
    }
}
