//! What the integration tests of the `sph` binary share: the repository root, running `sph` from
//! it, and its standard error as text.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository's root (the binary runs there, as a user's first commands do).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `sph` with `args` from the repository root.
pub fn sph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph")).args(args).current_dir(repo()).output().expect("run sph")
}

/// The standard error of a run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
