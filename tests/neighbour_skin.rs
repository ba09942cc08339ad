//! The neighbour list's skin changes how often the list is rebuilt and how many pairs it holds,
//! never the results: the pair loops skip the pairs beyond their own support, and the rows are
//! in index order whenever they were built. Runs with skins from 0.05 to 1 agree bit for bit.

use sph_core::case::Case;
use sph_core::scene;

fn run(path: &str, overrides: &[&str], skin: f64, steps: usize) -> Vec<(String, Vec<u64>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    sets.push(format!("simulation.neighbour_skin={skin}"));
    let case = Case::from_toml_str(&text, &sets).unwrap();
    let mut sim = scene::build(&case).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim.state()
        .fields()
        .map(|(f, data)| {
            let bits = match data {
                sph_core::fields::FieldData::Real(v) => v.iter().map(|x| x.to_bits()).collect(),
                sph_core::fields::FieldData::Integer(v) => v.iter().map(|&x| x as u64).collect(),
            };
            (f.spec().name.to_string(), bits)
        })
        .collect()
}

#[test]
fn the_skin_changes_no_bit_of_a_gas_or_a_solid_run() {
    for (path, overrides, steps) in [
        ("cases/sod.toml", &[][..], 150),
        ("cases/sod_equal_mass.toml", &[][..], 150),
        ("cases/block.toml", &["simulation.hourglass=0.05"][..], 60),
    ] {
        let path = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
        let reference = run(&path, overrides, 0.2, steps);
        for skin in [0.05, 1.0] {
            assert!(run(&path, overrides, skin, steps) == reference, "{path}: skin {skin} changed the state");
        }
    }
}
