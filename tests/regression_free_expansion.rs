//! Gas expanding into vacuum with adaptive smoothing lengths, which broke an early version:
//! without a cap, an escaping particle's `h` grew without bound, and the neighbour grid (sized
//! by the largest `h`) made every particle search the whole domain. And because `h` changes in
//! the middle of a step, the list must be re-validated before the forces use the new `h`.

use sph_core::case::Case;
use sph_core::formulation::Conventional;
use sph_core::kernel::{CubicSpline, Kernel};
use sph_core::scene;
use sph_core::simulation::Simulation;

const SLAB: &str = r#"
[simulation]
dimension = 1
spacing = 0.01
smoothing_length_factor = 2.0
smoothing_length = "adaptive"
end_time = 0.4

[[materials]]
name = "gas"
eos = { type = "ideal-gas", gamma = 1.4 }

[[bodies]]
name = "slab"
material = "gas"
shape = { type = "box", min = [0.0], max = [0.5] }
density = 1.0
pressure = 1.0
"#;

#[test]
fn the_neighbour_list_covers_every_interacting_pair_as_h_grows() {
    let case = Case::from_toml_str(SLAB, &[]).expect("valid");
    let (particles, materials) = scene::particles::<1>(&case).expect("particles");
    let mut sim =
        Simulation::<1, CubicSpline, Conventional>::new(particles, materials, scene::settings(&case))
            .expect("start");
    for _ in 0..150 {
        sim.step().expect("stable");
        let p = sim.particles();
        let list = sim.neighbours().list();
        for i in 0..p.active {
            for j in 0..p.len() {
                let h = 0.5 * (p.smoothing_length[i] + p.smoothing_length[j]);
                if j != i && (p.position[i] - p.position[j]).norm() < CubicSpline::SUPPORT * h {
                    assert!(
                        list.of(i).contains(&(j as u32)),
                        "step {}: pair ({i}, {j}) missing",
                        sim.steps()
                    );
                }
            }
        }
    }
}

#[test]
fn adaptive_smoothing_lengths_stay_capped_in_a_1d_expansion_into_vacuum() {
    let case = Case::from_toml_str(SLAB, &[]).expect("valid");
    let mut s = scene::build(&case).expect("build");
    s.advance_to(0.4).expect("stable");
    let st = s.state();
    let h_max = st.smoothing_length().iter().cloned().fold(0.0, f64::max);
    assert!(h_max <= 3.0 * 2.0 * 0.01 * (1.0 + 1e-12), "h grew to {h_max}");
    // The surface particles did rarefy past the cap, so the cap is what held.
    let uncapped = (0..st.active).map(|i| 2.0 * st.mass()[i] / st.density()[i]).fold(0.0, f64::max);
    assert!(uncapped > 3.0 * 2.0 * 0.01, "the expansion never reached the cap ({uncapped})");
    assert!(s.pairs() < 50 * st.active, "{} pairs for {} particles", s.pairs(), st.active);
}
