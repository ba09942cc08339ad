//! Re-sorting the particles by cell (`simulation.reorder_threshold`, see
//! `sph_core::particle_order`) changes where the solver stores them, never the results: the
//! neighbour rows are in id order, so each pair sum adds the same terms in the same order, and
//! every output is in id order. A run that re-sorts at every rebuild that finds any particle out
//! of order (threshold 0) must equal one that never re-sorts (threshold 1) bit for bit, on gas
//! and solid scenes with every per-particle state a scheme carries (stress, plastic strain, the
//! hourglass stiffness's reference positions and kick heating, the viscosity switch's alpha),
//! through a restart too.

use sph_core::case::Case;
use sph_core::fields::{Field, FieldData};
use sph_core::scene::{self, Solver};

fn case(file: &str, overrides: &[&str], threshold: f64) -> Case {
    let path = format!("{}/cases/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let mut sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    sets.push(format!("simulation.reorder_threshold={threshold}"));
    Case::from_toml_str(&text, &sets).unwrap()
}

fn bits(solver: &dyn Solver) -> Vec<(String, Vec<u64>)> {
    Field::ALL
        .iter()
        .filter_map(|&f| {
            let bits = match solver.field(f)? {
                FieldData::Real(v) => v.iter().map(|x| x.to_bits()).collect(),
                FieldData::Integer(v) => v.iter().map(|&x| x as u64).collect(),
            };
            Some((f.spec().name.to_string(), bits))
        })
        .collect()
}

/// The scenes: a 2D gas tube (its two bodies interleave in the cell rows, so the first build
/// re-sorts), the block impact with the hourglass stiffness and the gradient correction, the
/// block as a gas-like splash with the viscosity switch and XSPH, and a coarse 3D Taylor bar.
const SCENES: &[(&str, &[&str], usize)] = &[
    ("shock_tube_2d.toml", &[], 40),
    ("block.toml", &["simulation.gradient_correction=bonet-lok", "simulation.hourglass_stiffness=1"], 60),
    (
        "block.toml",
        &[
            "viscosity.model=monaghan",
            "viscosity.switch=morris-monaghan",
            "simulation.xsph=0.5",
            "simulation.hourglass=0.5",
        ],
        60,
    ),
    ("taylor_bar.toml", &["simulation.spacing=0.08"], 20),
];

#[test]
fn re_sorting_changes_no_bit_of_a_gas_or_a_solid_run() {
    for (file, overrides, steps) in SCENES {
        let mut sorted = scene::build(&case(file, overrides, 0.0)).unwrap();
        let mut kept = scene::build(&case(file, overrides, 1.0)).unwrap();
        for _ in 0..*steps {
            sorted.step().unwrap();
            kept.step().unwrap();
        }
        assert!(
            sorted.particle_sorts() > 0,
            "{file} {overrides:?}: never re-sorted, so the test shows nothing"
        );
        assert_eq!(kept.particle_sorts(), 0, "{file}: threshold 1 re-sorted");
        let (a, b) = (bits(sorted.as_ref()), bits(kept.as_ref()));
        assert_eq!(a.len(), b.len());
        for ((name, x), (_, y)) in a.iter().zip(&b) {
            assert!(
                x == y,
                "{file} {overrides:?}: field {name} differs after {} re-sorts",
                sorted.particle_sorts()
            );
        }
        let (da, db) = (sorted.diagnostics(), kept.diagnostics());
        assert_eq!(
            da.total_energy().to_bits(),
            db.total_energy().to_bits(),
            "{file}: the energy sum differs"
        );
        assert_eq!(da.momentum, db.momentum, "{file}: the momentum sum differs");
    }
}

#[test]
fn outputs_are_in_id_order_whatever_the_storage_order() {
    // The 2D tube with its right gas at twice the spacing: the two gases have different masses,
    // smoothing lengths and so smoothing-length caps, and body ids. Read in id order after many
    // re-sorts, each particle's mass, cap and body are still its own, and the id field counts up.
    let tube = ["bodies.1.spacing=0.01", "bodies.1.density=0.5"];
    let mut solver = scene::build(&case("shock_tube_2d.toml", &tube, 0.0)).unwrap();
    let start = solver.state();
    let initial_caps = solver.field(Field::SmoothingLengthCap).unwrap();
    for _ in 0..40 {
        solver.step().unwrap();
    }
    assert!(solver.particle_sorts() > 1);
    let end = solver.state();
    assert_eq!(start.mass(), end.mass());
    assert_eq!(start.body(), end.body());
    let cap = |s: &dyn Solver| s.field(Field::SmoothingLengthCap).unwrap();
    assert_eq!(cap(solver.as_ref()), initial_caps, "the caps are not each particle's own");
    let ids = end.get(Field::Id).unwrap().integers().to_vec();
    assert!(ids.iter().enumerate().all(|(k, &id)| id == k as i32), "the id field is not 0..n");
}

#[test]
fn a_restart_of_a_re_sorted_run_continues_it_bit_for_bit() {
    let (file, overrides, _) = SCENES[2];
    let c = case(file, overrides, 0.0);
    let mut whole = scene::build(&c).unwrap();
    for _ in 0..30 {
        whole.step().unwrap();
    }
    assert!(whole.particle_sorts() > 0);
    let mut resumed = scene::resume(&c, &whole.restart()).expect("resume");
    for _ in 0..30 {
        whole.step().unwrap();
        resumed.step().unwrap();
    }
    assert!(bits(whole.as_ref()) == bits(resumed.as_ref()), "the resumed run left the uninterrupted one");
}
