//! The Taylor bar (cases/taylor_bar.toml) for the tests and the example: the case with
//! overrides and a run of it, measured as `sph_studies::taylor` measures it (length, face
//! radius, foot profile, largest gap).
#![allow(dead_code, unused_imports)]

use sph_core::case::Case;
pub use sph_studies::taylor::{face_reach, length_mm, TaylorRun, LENGTH0_MM, RADIUS0_MM};

/// The Taylor bar case with `overrides`.
pub fn case(overrides: &[String]) -> Case {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_bar.toml"))
        .expect("cases/taylor_bar.toml");
    Case::from_toml_str(&text, overrides).expect("the Taylor bar case is valid")
}

/// Runs the Taylor bar with `overrides` to its end time, sampled every `every` microseconds.
pub fn run(overrides: &[String], every: f64) -> Result<TaylorRun, String> {
    sph_studies::taylor::run(&case(overrides), every)
}
