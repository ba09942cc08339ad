//! A case file cannot choose where on the machine files are written: `simulation.name` is one
//! plain file name and `output.directory` a relative path without `..`, checked when the case is
//! parsed (from a file, from `--set` overrides, and by `Case::set`), with the key and, from a
//! file, the line.

use std::path::Path;

use sph_core::case::{Case, CaseError, CaseName, RelativePath};

fn sod() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/sod.toml")).expect("sod.toml")
}

fn with_name(name: &str) -> String {
    sod().replace("name = \"sod\"", &format!("name = {name:?}"))
}

/// sod.toml with `directory = VALUE` added to its `[output]` table.
fn with_directory(value: &str) -> String {
    let text = sod();
    assert!(text.contains("\n[output]\n"), "sod.toml has an [output] table");
    text.replace("\n[output]\n", &format!("\n[output]\ndirectory = {value}\n"))
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).expect("the line") + 1
}

#[test]
fn a_name_that_is_a_path_is_an_error_naming_the_key_and_line() {
    for name in ["../../sec-escape", "/tmp/sec-abs", "a/b", "..", ".hidden", "my case", "x\ty", ""] {
        let text = with_name(name);
        let e = Case::from_toml_str(&text, &[]).expect_err(name);
        assert_eq!(e.key.as_deref(), Some("simulation.name"), "{name:?}: {e}");
        assert_eq!(e.line, Some(line_of(&text, "name = ")), "{name:?}: {e}");
        assert!(e.to_string().contains("`simulation.name`"), "{e}");
    }
    let e = Case::from_toml_str(&with_name("/tmp/sec-abs"), &[]).unwrap_err();
    assert!(e.message.contains("--output"), "the message says how to write elsewhere: {e}");
}

#[test]
fn overrides_and_set_check_the_name_too() {
    let e = Case::from_toml_str(&sod(), &["simulation.name=../x".into()]).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("simulation.name"), "{e}");
    let mut case = Case::from_toml_str(&sod(), &[]).unwrap();
    let e: CaseError = case.set("simulation.name=/etc").unwrap_err();
    assert_eq!(e.key.as_deref(), Some("simulation.name"), "{e}");
    assert_eq!(case.name(), "sod", "a failed set leaves the case as it was");
    case.set("simulation.name=sod-2.fine").unwrap();
    assert_eq!(case.name(), "sod-2.fine");
}

#[test]
fn the_output_directory_is_relative_without_parent_components() {
    let text = with_directory("\"results/sod\"");
    let case = Case::from_toml_str(&text, &[]).unwrap();
    assert_eq!(case.output.directory.as_ref().map(|d| d.as_str()), Some("results/sod"));
    for bad in ["/tmp/x", "../x", "results/../../x", "..", "", "C:\\x"] {
        let text = with_directory(&format!("{bad:?}"));
        let e = Case::from_toml_str(&text, &[]).expect_err(bad);
        assert_eq!(e.key.as_deref(), Some("output.directory"), "{bad:?}: {e}");
        assert_eq!(e.line, Some(line_of(&text, "directory = ")), "{bad:?}: {e}");
        let e = Case::from_toml_str(&sod(), &[format!("output.directory={bad:?}")]).expect_err(bad);
        assert_eq!(e.key.as_deref(), Some("output.directory"), "--set {bad:?}: {e}");
    }
}

#[test]
fn a_case_without_a_name_is_named_after_its_file_made_valid() {
    let text = sod().replace("name = \"sod\"\n", "");
    let mut case = Case::from_toml_str(&text, &[]).unwrap();
    assert_eq!(case.name(), CaseName::DEFAULT);
    case.name_after_file(Path::new("/some where/my case (2).toml"));
    assert_eq!(case.name(), "my_case__2_");
    let named = Case::from_toml_str(&sod(), &[]).unwrap();
    let mut kept = named.clone();
    kept.name_after_file(Path::new("other.toml"));
    assert_eq!(kept, named, "a case that names itself keeps its name");
    // The derived name survives the round trip through run.toml.
    assert_eq!(Case::from_toml_str(&case.to_toml(), &[]).unwrap().name(), "my_case__2_");
}

#[test]
fn case_names_are_one_plain_path_component() {
    for good in ["sod", "toro_3", "stability-bar.1d", "A1", &"x".repeat(CaseName::MAX_LEN)] {
        assert!(CaseName::new(good).is_ok(), "{good}");
    }
    for bad in [
        "",
        ".",
        "..",
        ".hidden",
        "../../sec-escape",
        "/tmp/sec-abs",
        "a/b",
        "a\\b",
        "my case",
        "tab\there",
        "nul\0",
        "données",
        "C:x",
        &"x".repeat(CaseName::MAX_LEN + 1),
    ] {
        assert!(CaseName::new(bad).is_err(), "{bad:?} was accepted");
    }
    assert!(CaseName::new("/tmp/sec-abs").unwrap_err().contains("--output"));
}

#[test]
fn a_file_stem_always_gives_a_valid_name() {
    let name = |p: &str| CaseName::from_stem(Path::new(p)).to_string();
    assert_eq!(name("cases/sod.toml"), "sod");
    assert_eq!(name("my case.toml"), "my_case");
    assert_eq!(name("/x/.hidden.toml"), "_hidden");
    assert_eq!(name("données.toml"), "donn_es");
    assert_eq!(name(""), "run");
    assert_eq!(name(&format!("{}.toml", "y".repeat(300))).len(), CaseName::MAX_LEN);
    for p in ["a/..toml", "..", "x/...", "\u{7f}.toml", "é.toml"] {
        assert!(CaseName::new(&name(p)).is_ok(), "{p:?} gave {:?}", name(p));
    }
}

#[test]
fn relative_paths_stay_below_their_base() {
    for good in ["out/x", "./out", "results", "a/b/c/", "my results/run 1"] {
        let p = RelativePath::new(good).unwrap_or_else(|e| panic!("{good}: {e}"));
        assert!(p.under(Path::new("/base")).starts_with("/base"));
    }
    for bad in ["", ".", "./", "..", "../x", "out/../../x", "/tmp/x", "//x", "C:\\x", "a\\..\\b", "a\nb"] {
        assert!(RelativePath::new(bad).is_err(), "{bad:?} was accepted");
    }
}
