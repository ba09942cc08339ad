//! Issue 38, item 6: a bad case's message says how to fix it. A check made after parsing names
//! the line of its key (negative spacing, unknown material, overlap, zero particles); types are
//! named in plain words; a misspelt key gets the key meant, not the list of all; a `--set`
//! error names the `--set` argument, not the case file; two particles at one place in a
//! particle file are refused at set-up, naming the file and the rows. Each exits 2.

mod common;

use std::path::Path;

use common::{repo, sph, stderr};

/// Sod's case with `from` replaced by `to`, written into `dir`; its path, and the 1-based line
/// of the first line of the new text that starts with `needle`.
fn edited(dir: &Path, from: &str, to: &str, needle: &str) -> (String, usize) {
    let sod = std::fs::read_to_string(repo().join("cases/sod.toml")).unwrap();
    assert!(sod.contains(from), "cases/sod.toml has no {from:?}");
    let text = sod.replacen(from, to, 1);
    let line = text.lines().position(|l| l.trim_start().starts_with(needle)).expect("the needle") + 1;
    let path = dir.join("edited.toml");
    std::fs::write(&path, &text).unwrap();
    (path.to_str().unwrap().to_string(), line)
}

/// `sph check` and `sph run` of `args` exit 2 with a message holding every one of `wanted`.
fn refused(args: &[&str], wanted: &[&str]) -> String {
    let o = sph(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    for w in wanted {
        assert!(e.contains(w), "{args:?}: no {w:?} in: {e}");
    }
    e
}

#[test]
fn a_check_after_parsing_gives_the_line_of_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("spacing = 0.01", "spacing = -0.01", "spacing =", "`simulation.spacing`"),
        ("material = \"air\"", "material = \"aire\"", "material =", "`bodies[0].material`"),
        // The right body moved onto the left one.
        (
            "min = [0.5], max = [1.0]",
            "min = [0.4], max = [1.0]",
            "shape = { type = \"box\", min = [0.4]",
            "overlaps",
        ),
        // A body smaller than half a spacing holds no particle.
        (
            "min = [0.5], max = [1.0]",
            "min = [0.5], max = [0.504]",
            "shape = { type = \"box\", min = [0.5], max = [0.504]",
            "holds no particle",
        ),
    ];
    for (from, to, needle, what) in cases {
        let (path, line) = edited(dir.path(), from, to, needle);
        for command in ["check", "run"] {
            let out = dir.path().join("out");
            let args = [command, path.as_str(), "-o", out.to_str().unwrap(), "-q"];
            let args = if command == "check" { &args[..2] } else { &args[..] };
            refused(args, &[what, &format!("(line {line})"), &format!("in {path}")]);
            assert!(!out.exists(), "{command} {to:?} wrote its output");
        }
    }
}

#[test]
fn types_are_named_in_plain_words() {
    let dir = tempfile::tempdir().unwrap();
    let (path, line) = edited(dir.path(), "spacing = 0.01", "spacing = \"fine\"", "spacing =");
    let e = refused(&["check", &path], &["must be a number, not the text \"fine\"", &format!("line {line}")]);
    assert!(!e.contains("f64"), "{e}");
    let (path, _) = edited(dir.path(), "dimension = 1", "dimension = 1.5", "dimension =");
    let e = refused(&["check", &path], &["must be a whole number, 0 or more, not 1.5"]);
    assert!(!e.contains("usize"), "{e}");
}

#[test]
fn a_misspelt_key_gets_the_key_meant() {
    let dir = tempfile::tempdir().unwrap();
    let (path, line) = edited(dir.path(), "courant = 0.6", "courrant = 0.6", "courrant");
    let e = refused(&["check", &path], &["did you mean `courant`?", &format!("line {line}")]);
    // Not the list of all 24 keys of [simulation].
    assert!(!e.contains("smoothing_length_factor"), "{e}");
    // A misspelt value likewise.
    let (path, _) = edited(dir.path(), "kernel = \"cubic-spline\"", "kernel = \"cubic-spine\"", "kernel");
    refused(&["check", &path], &["did you mean `cubic-spline`?"]);
}

#[test]
fn a_set_error_names_the_set_argument() {
    let e = refused(
        &["check", "cases/sod.toml", "--set", "simulation.spacing=-0.01"],
        &["`--set simulation.spacing=-0.01`", "`simulation.spacing`", "positive"],
    );
    assert!(!e.contains("cases/sod.toml") && !e.contains("line"), "blamed on the file: {e}");
    let e = refused(
        &["check", "cases/sod.toml", "--set", "simulation.spacing=fine"],
        &["`--set simulation.spacing=fine`", "must be a number"],
    );
    assert!(!e.contains("cases/sod.toml"), "{e}");
    refused(&["check", "cases/sod.toml", "--set", "spacing"], &["`--set spacing`", "key=value"]);
    // A key of [simulation] given at the top is pointed to its table.
    let e = refused(
        &["check", "cases/sod.toml", "--set", "spacing=0.005"],
        &["`--set spacing=0.005`", "did you mean `simulation.spacing`?"],
    );
    assert!(!e.contains("cases/sod.toml"), "{e}");
    refused(&["run", "cases/sod.toml", "-q", "--set", "bodies.0.materal=air"], &["did you mean `material`?"]);
}

#[test]
fn two_particles_at_one_place_in_a_particle_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rows = ["0.1", "0.3", "0.5", "0.3", "0.7"];
    std::fs::write(dir.path().join("gas.csv"), format!("x\n{}\n", rows.join("\n"))).unwrap();
    let (path, line) = edited(
        dir.path(),
        "shape = { type = \"box\", min = [0.0], max = [0.5] }",
        "shape = { type = \"particles\", file = \"gas.csv\" }",
        "shape = { type = \"particles\"",
    );
    for command in ["check", "run"] {
        let out = dir.path().join("out");
        let args = [command, path.as_str(), "-o", out.to_str().unwrap(), "-q"];
        let args = if command == "check" { &args[..2] } else { &args[..] };
        refused(args, &["gas.csv", "rows 1 and 3", "same position (0.3)", &format!("line {line}")]);
        assert!(!out.exists());
    }
}

/// The set-up's guard against a lattice too large to list (about 2e8 sites) names the key that
/// sets the body's spacing: `simulation.spacing` when the body has none of its own (it named
/// `bodies[0].spacing`, a key not in the file).
#[test]
fn the_lattice_guard_names_the_spacing_key_in_the_file() {
    let text = std::fs::read_to_string(repo().join("cases/sod.toml")).unwrap();
    for (set, key) in
        [("simulation.spacing=1e-9", "simulation.spacing"), ("bodies.0.spacing=1e-9", "bodies[0].spacing")]
    {
        let case = sph_core::case::Case::from_toml_str(&text, &[set.to_string()]).unwrap();
        let e = sph_core::scene::build(&case).err().expect("too large a lattice");
        assert_eq!(e.key.as_deref(), Some(key), "{set}: {e}");
        assert!(e.message.contains("coarser spacing") && e.message.contains("body `left`"), "{e}");
    }
}
