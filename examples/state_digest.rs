//! A bit-exact fingerprint of the solver on a set of scenes and options, for refactors that must
//! not change results.
//!
//! `cargo run --release --example state_digest > before.txt`, change the code, run it again and
//! `diff` the two: each line is one scene (a case from `cases/` with `--set`-style overrides, run
//! for a fixed number of steps) and the FNV-1a hash of the bits of every field of its final state,
//! field by field, so a differing line names the scene and the first fields that changed. Runs in
//! about a minute. Arguments are `--set`-style overrides for every scene:
//! `-- simulation.reorder_threshold=0` re-sorts the particles at every rebuild that finds any
//! out of order, which must change nothing.

use sph_core::case::Case;
use sph_core::fields::Field;
use sph_core::scene::{self, State};

/// The scenes: a case, its overrides and the number of steps.
const SCENES: &[(&str, &[&str], u64)] = &[
    ("sod", &[], 200),
    ("sod", &["simulation.formulation=moving-frame-form1"], 200),
    (
        "sod",
        &["simulation.formulation=moving-frame-form2", "bodies.1.density=0.6", "bodies.3.density=0.6"],
        200,
    ),
    ("sod", &["simulation.energy=symmetric"], 200),
    ("sod", &["viscosity.model=monaghan"], 200),
    (
        "sod",
        &[
            "viscosity.model=monaghan",
            "simulation.energy=symmetric",
            "simulation.formulation=moving-frame-form1",
        ],
        200,
    ),
    ("sod", &["simulation.kernel=wendland-c4", "viscosity.model=none"], 100),
    ("sod", &["simulation.smoothing_length=constant"], 200),
    ("shock_tube_2d", &[], 60),
    ("shock_tube_2d", &["simulation.formulation=moving-frame-form2", "viscosity.model=monaghan"], 60),
    ("noh_1d", &[], 100),
    ("block", &[], 60),
    ("block", &["simulation.formulation=moving-frame-form1"], 60),
    ("block", &["simulation.formulation=moving-frame-form2", "viscosity.model=monaghan"], 60),
    ("block", &["simulation.gradient_correction=bonet-lok", "simulation.hourglass=0.5"], 60),
    ("block", &["simulation.gradient_correction=bonet-lok", "simulation.hourglass_stiffness=1"], 60),
    ("block", &["simulation.kernel=quintic-spline", "artificial_stress.epsilon=0.3"], 40),
    (
        "stability_plate",
        &[
            "simulation.gradient_correction=bonet-lok",
            "simulation.hourglass=0.5",
            "simulation.hourglass_stiffness=1",
        ],
        80,
    ),
    ("stability_plate", &["simulation.formulation=moving-frame-form1", "viscosity.model=monaghan"], 80),
    ("stability_square", &["simulation.gradient_correction=bonet-lok"], 60),
    ("stability_bar", &[], 60),
    ("stability_bar_1d", &["simulation.formulation=moving-frame-form2"], 60),
    ("stability_box", &[], 40),
    ("taylor_bar", &["simulation.spacing=0.08"], 25),
    // Total-Lagrangian: with contact and a renewal of the reference within the steps, and on the
    // 3D bar without contact (the loops over the current list skipped).
    ("block", &["simulation.formulation=total-lagrangian", "simulation.rereference_strain=1e-3"], 60),
    ("stability_bar", &["simulation.formulation=total-lagrangian", "simulation.hourglass_stiffness=1"], 60),
    ("taylor_bar", &["simulation.spacing=0.08", "simulation.formulation=total-lagrangian"], 25),
    (
        "taylor_bar",
        &[
            "simulation.spacing=0.08",
            "simulation.formulation=moving-frame-form1",
            "simulation.gradient_correction=none",
        ],
        25,
    ),
];

fn fnv(hash: &mut u64, bits: u64) {
    for byte in bits.to_le_bytes() {
        *hash ^= byte as u64;
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

fn digest(values: &[f64]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325;
    for v in values {
        fnv(&mut h, v.to_bits());
    }
    h
}

fn fields(st: &State) -> Vec<(&'static str, u64)> {
    // The fields the old digest hashed, in its order (velocity before the scalars).
    let names = [
        "position",
        "velocity",
        "density",
        "pressure",
        "internal_energy",
        "smoothing_length",
        "stress",
        "plastic_strain",
    ];
    names
        .iter()
        .filter_map(|&name| {
            let field = Field::named(name)?;
            Some((field.spec().name, digest(st.get(field)?.reals())))
        })
        .collect()
}

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let extra: Vec<String> = std::env::args().skip(1).collect();
    for (name, overrides, steps) in SCENES {
        let text = std::fs::read_to_string(format!("{root}/cases/{name}.toml")).expect("case");
        let mut o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        o.push(format!("simulation.max_steps={steps}"));
        o.extend(extra.iter().cloned());
        let case = Case::from_toml_str(&text, &o).expect("valid case");
        let mut solver = scene::build(&case).expect("build");
        let mut status = "ok".to_string();
        for _ in 0..*steps {
            if let Err(e) = solver.step() {
                status = format!("unstable at step {}", e.step);
                break;
            }
        }
        let st = solver.state();
        let hashes: Vec<String> = fields(&st).iter().map(|(f, h)| format!("{f}={h:016x}")).collect();
        println!(
            "{name} [{}] steps {} t {:e} {status}: {}",
            overrides.join(" "),
            solver.steps(),
            solver.time(),
            hashes.join(" ")
        );
        eprintln!("{name} [{}]: particles re-sorted {} times", overrides.join(" "), solver.particle_sorts());
    }
}
