//! What the integration tests of the `sph` binary share: the repository root, running `sph` from
//! it, and its standard error as text, and a check of the SVG plots.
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

/// Whether every element of `svg` closes in order (a small XML well-formedness check: tags,
/// self-closing tags and text; the plot has no comments, CDATA or processing instructions).
pub fn balanced(svg: &str) -> Result<(), String> {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').ok_or("an unclosed `<`")? + start;
        let tag = &rest[start + 1..end];
        if let Some(name) = tag.strip_prefix('/') {
            match stack.pop() {
                Some(open) if open == name.trim() => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
        } else if !tag.ends_with('/') {
            stack.push(tag.split_whitespace().next().unwrap_or("").to_string());
        }
        rest = &rest[end + 1..];
    }
    if stack.is_empty() {
        Ok(())
    } else {
        Err(format!("unclosed: {stack:?}"))
    }
}
