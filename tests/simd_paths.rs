//! The pair loops' two instruction sets ([`sph_core::simd`]: the portable target and AVX2 with
//! FMA) compute the same states, bit for bit, and each gives the same state on 1 and 2 threads.
//!
//! The bound is zero, not a rounding tolerance, for a reason: both paths process neighbours in
//! batches of the same four lanes and add each pair's terms in the neighbour row's order, the
//! lane-wise arithmetic is the same IEEE operations on either (AVX2 only carries more lanes an
//! instruction), and the code asks for no fused multiply-add. A difference of one rounding would
//! mean that one of these no longer holds.
//!
//! The path is a setting of the process, so every comparison is in the one test of this file (a
//! test binary of its own): nothing else changes the path while it runs. On a CPU without AVX2
//! and FMA the AVX2 runs fall back to the portable path, which the test reports.

use sph_core::case::Case;
use sph_core::scene;
use sph_core::simd::{self, Path};
use sph_core::State;

/// The scenes: a case, its overrides, the steps. They cover 1D, 2D and 3D, gas and solid, each
/// kernel's batch code, options that read the kernel's value, periodic axes and symmetry planes
/// (whose images the lanes gather), and contact.
const SCENES: &[(&str, &[&str], u64)] = &[
    ("sod", &[], 120),
    ("sod", &["simulation.kernel=wendland-c4", "viscosity.model=monaghan"], 80),
    ("shock_tube_2d", &["simulation.formulation=moving-frame-form2", "simulation.kernel=wendland-c2"], 40),
    ("block", &[], 40),
    ("block", &["simulation.kernel=quintic-spline", "artificial_stress.epsilon=0.3", "simulation.xsph=0.5"], 30),
    ("block", &["domain.symmetry=[{ axis = \"x\", at = 0.5 }]"], 40),
    ("periodic_flow", &["bodies.0.jitter=0.1"], 40),
    ("taylor_bar", &["simulation.spacing=0.08"], 15),
];

/// The state after `steps` of `name` with `overrides`, on `path` and `threads` threads.
fn run(name: &str, overrides: &[&str], steps: u64, path: Path, threads: usize) -> (u64, State) {
    let text = std::fs::read_to_string(format!("{}/cases/{name}.toml", env!("CARGO_MANIFEST_DIR")))
        .expect("the case");
    let mut set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    set.push(format!("simulation.max_steps={steps}"));
    let case = Case::from_toml_str(&text, &set).expect("valid case");
    simd::force(path);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    pool.install(|| {
        let mut s = scene::build(&case).expect("build");
        for _ in 0..steps {
            s.step().expect("stable");
        }
        (s.steps(), s.state())
    })
}

#[test]
fn portable_and_avx2_paths_and_one_and_two_threads_give_identical_states() {
    let avx2 = simd::force(Path::Avx2);
    eprintln!("AVX2 path on this CPU: {}", avx2.name());
    for &(name, overrides, steps) in SCENES {
        let label = format!("{name} {overrides:?}");
        let (steps_p1, portable_1) = run(name, overrides, steps, Path::Portable, 1);
        let (_, portable_2) = run(name, overrides, steps, Path::Portable, 2);
        let (steps_a1, avx2_1) = run(name, overrides, steps, Path::Avx2, 1);
        let (_, avx2_2) = run(name, overrides, steps, Path::Avx2, 2);
        assert_eq!(steps_p1, steps, "{label}");
        assert_eq!(steps_a1, steps, "{label}");
        assert!(portable_1 == portable_2, "{label}: the portable path differs on 1 and 2 threads");
        assert!(avx2_1 == avx2_2, "{label}: the AVX2 path differs on 1 and 2 threads");
        assert!(portable_1 == avx2_1, "{label}: the portable and the AVX2 paths differ");
    }
    simd::force(simd::available());
}
