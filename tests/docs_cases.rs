//! `docs/cases.md` documents every key the case schema accepts: a case with every optional key
//! set is serialised, and each key it holds must appear in the document as `key`.

use sph_core::case::{Case, Damage, Eos, RelativePath, Strength};

#[test]
fn every_case_key_is_documented() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/sod.toml")).expect("case");
    let mut case = Case::from_toml_str(&text, &[]).expect("valid");
    case.simulation.max_steps = Some(10);
    case.simulation.smoothing_length_growth = Some(3.0);
    case.output.directory = Some(RelativePath::new("out/x").expect("a relative path"));
    case.output.interval = Some(0.1);
    case.bodies[0].spacing = Some(0.01);
    case.bodies[0].velocity = Some(vec![0.0]);
    case.bodies[0].internal_energy = Some(1.0);
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cases.md"))
        .expect("docs/cases.md");
    let block =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml")).expect("case");
    let tillotson =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/plate_impact_tillotson.toml"))
            .expect("case");
    let taylor_jc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_bar_jc.toml"))
        .expect("case");
    let mut failing = Case::from_toml_str(&taylor_jc, &[]).expect("valid");
    failing.materials[0].damage = Some(Damage::JohnsonCook(sph_core::damage::JohnsonCookDamage {
        d1: 0.05,
        d2: 3.44,
        d3: -2.12,
        d4: 0.002,
        d5: 0.61,
        reference_strain_rate: 1.0,
    }));
    failing.materials[0].pressure_cutoff = Some(-0.01);
    let mut fracturing = failing.clone();
    fracturing.materials[0].damage = Some(Damage::GradyKipp(sph_core::damage::GradyKipp {
        weibull_k: 1e16,
        weibull_m: 8.0,
        crack_speed_fraction: 0.4,
        flaws_per_particle: 10,
        seed: 1,
    }));
    let periodic = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/periodic_flow.toml"))
        .expect("case");
    let mut periodic = Case::from_toml_str(&periodic, &[]).expect("valid");
    periodic.simulation.dimension = 3;
    periodic.domain.periodic.z = Some([0.0, 1.0]);
    periodic.domain.symmetry.push(sph_core::case::SymmetryPlane { axis: sph_core::case::Axis::Z, at: 0.0 });
    let toml = case.to_toml()
        + &failing.to_toml()
        + &fracturing.to_toml()
        + &Case::from_toml_str(&block, &[]).expect("valid").to_toml()
        + &Case::from_toml_str(&tillotson, &[]).expect("valid").to_toml()
        + &periodic.to_toml();
    let mut keys = Vec::new();
    for line in toml.lines() {
        let line = line.trim();
        if let Some(section) = line.strip_prefix("[[").or(line.strip_prefix('[')) {
            keys.extend(section.trim_end_matches(']').split('.').map(str::to_string));
        } else if let Some((key, value)) = line.split_once(" = ") {
            keys.push(key.to_string());
            if let Some(inner) = value.strip_prefix('{') {
                keys.extend(
                    inner
                        .split(", ")
                        .filter_map(|kv| kv.split_once(" = "))
                        .map(|(k, _)| k.trim().to_string()),
                );
            }
        }
    }
    assert!(keys.len() > 30, "{keys:?}");
    for key in keys {
        let documented =
            [format!("`{key}`"), format!("`[{key}]`"), format!("`[[{key}]]`"), format!("type = \"{key}")];
        assert!(
            documented.iter().any(|d| docs.contains(d.as_str())),
            "docs/cases.md does not document `{key}`"
        );
    }
}

/// Every model a case can name by `type` (each list in `sph_core::eos` and `sph_core::strength`)
/// has its line in docs/cases.md.
#[test]
fn every_model_type_is_documented() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cases.md"))
        .expect("docs/cases.md");
    for name in Eos::NAMES.iter().chain(Strength::NAMES).chain(Damage::NAMES) {
        assert!(docs.contains(&format!("type = \"{name}\"")), "docs/cases.md does not document `{name}`");
    }
}
