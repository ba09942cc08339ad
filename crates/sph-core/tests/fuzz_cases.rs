//! Case files are untrusted input: no mutation of a case makes the parser, `validate` or the
//! scene builder panic, and every rejection is a `CaseError` (the CLI's exit code 2).
//!
//! Every case in `cases/` is mutated by a seeded generator (so a failure is reproducible from its
//! mutant number; `SPH_FUZZ_SEED=N` draws another set): values swapped for values of other lines or for awkward ones (NaN, infinities,
//! huge and tiny numbers, wrong types, paths), lines deleted, duplicated and swapped, bytes
//! flipped, the text truncated, and `--set` overrides of random dotted keys. Each mutant goes
//! through `Case::from_toml_str`; an accepted one must survive its own `run.toml` (what
//! `sph restart` reads back) and its output times, and is built into a solver when it has few
//! particles. Nothing is run.

use sph_core::random::SplitMix64;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Component, Path};

use sph_core::case::{Case, CaseError, MAX_OUTPUT_TIMES};
use sph_core::scene;

/// Mutants per case file (12 files: 12,000 mutants, about a second and a half in release).
const MUTANTS_PER_CASE: usize = 1000;

/// Accepted mutants with at most this many particles (estimated) are also built.
const MAX_PARTICLES_TO_BUILD: f64 = 2_000.0;

/// Values that a careless or hostile case file might hold.
const AWKWARD: [&str; 34] = [
    "0",
    "-1",
    "1",
    "3",
    "4",
    "0.5",
    "-0.0",
    "1e-300",
    "1e300",
    "1.7976931348623157e308",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "true",
    "\"\"",
    "\"x\"",
    "\"../../sec-escape\"",
    "\"/tmp/sec-abs\"",
    "\"box\"",
    "\"cylinder\"",
    "\"ideal-gas\"",
    "\"elastic-plastic\"",
    "[]",
    "[0.0]",
    "[0.0, 1.0]",
    "[1.0, 2.0, 3.0]",
    "[1.0, 2.0, 3.0, 4.0]",
    "[[1.0]]",
    "[\"a\", \"a\"]",
    "{}",
    "{ type = \"box\", min = [0.0], max = [1e-9] }",
    "1979-05-27T07:32:00Z",
];

/// The seeded generator of the mutants (the one the jitter uses).
type Rng = SplitMix64;

/// One of `items`, drawn by `rng`.
fn pick<'a>(rng: &mut Rng, items: &[&'a str]) -> &'a str {
    items[rng.below(items.len())]
}

/// The values of `key = value` lines of every case, for swapping between lines.
fn values_of(texts: &[String]) -> Vec<String> {
    texts
        .iter()
        .flat_map(|t| t.lines())
        .filter_map(|l| l.split_once(" = ").map(|(_, v)| v.to_string()))
        .collect()
}

/// One mutation of `text`.
fn mutate(text: &str, rng: &mut Rng, values: &[String]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len();
    match rng.below(7) {
        // A value swapped for another line's value or an awkward one.
        0 | 1 => {
            let assignments: Vec<usize> = (0..n).filter(|&i| lines[i].contains(" = ")).collect();
            if let Some(&i) = assignments.get(rng.below(assignments.len())) {
                let value = if rng.below(2) == 0 {
                    values[rng.below(values.len())].clone()
                } else {
                    pick(rng, &AWKWARD).to_string()
                };
                let key = lines[i].split_once(" = ").map(|(k, _)| k.to_string()).unwrap_or_default();
                lines[i] = format!("{key} = {value}");
            }
        }
        2 => {
            if n > 0 {
                lines.remove(rng.below(n));
            }
        }
        3 => {
            if n > 0 {
                let line = lines[rng.below(n)].clone();
                lines.insert(rng.below(n + 1), line);
            }
        }
        4 => {
            if n > 1 {
                let (a, b) = (rng.below(n), rng.below(n));
                lines.swap(a, b);
            }
        }
        5 => {
            // A flipped bit (the result is read as the CLI would: invalid UTF-8 is replaced).
            let mut bytes = lines.join("\n").into_bytes();
            if !bytes.is_empty() {
                let at = rng.below(bytes.len());
                bytes[at] ^= 1 << rng.below(8);
            }
            return String::from_utf8_lossy(&bytes).into_owned();
        }
        _ => {
            let joined = lines.join("\n");
            let mut cut = rng.below(joined.len() + 1);
            while !joined.is_char_boundary(cut) {
                cut -= 1;
            }
            return joined[..cut].to_string();
        }
    }
    lines.join("\n")
}

/// A `--set` override of a random dotted key, some valid, most not.
fn override_of(rng: &mut Rng, values: &[String]) -> String {
    let sections = ["simulation", "viscosity", "materials", "bodies", "walls", "output", "contact", "x"];
    let fields = [
        "name",
        "dimension",
        "spacing",
        "end_time",
        "courant",
        "density",
        "shape",
        "eos",
        "gamma",
        "min",
        "max",
        "directory",
        "interval",
        "times",
        "velocity",
        "0",
        "1",
        "99",
        "",
        "type",
    ];
    let mut key = pick(rng, &sections).to_string();
    for _ in 0..rng.below(4) {
        key.push('.');
        key.push_str(pick(rng, &fields));
    }
    let value = if rng.below(2) == 0 {
        values[rng.below(values.len())].clone()
    } else {
        pick(rng, &AWKWARD).to_string()
    };
    match rng.below(10) {
        0 => key,
        1 => format!("{key}=={value}"),
        _ => format!("{key}={value}"),
    }
}

/// The particle count a case would make, estimated from its bodies' bounding boxes.
fn particle_estimate(case: &Case) -> f64 {
    case.bodies
        .iter()
        .map(|b| {
            let dx = b.spacing.unwrap_or(case.simulation.spacing);
            let Some((lo, hi)) = b.shape.bounds() else { return 0.0 };
            lo.iter().zip(&hi).map(|(a, b)| (b - a) / dx + 1.0).product::<f64>()
        })
        .sum()
}

#[derive(Debug, Default)]
struct Counts {
    tried: usize,
    rejected: usize,
    accepted: usize,
    built: usize,
    build_rejected: usize,
    not_built: usize,
}

/// What a rejection must be: a `CaseError` whose message is not empty.
fn check_rejection(label: &str, error: &CaseError, mutant: &str, overrides: &[String]) {
    let shown = error.to_string();
    assert!(
        !error.message.is_empty() && !shown.is_empty(),
        "{label}: an empty error: {error:?}\n{mutant:?}\n--set {overrides:?}"
    );
}

#[test]
fn mutated_cases_are_accepted_or_rejected_with_a_case_error_never_a_panic() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("cases/")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    let texts: Vec<String> = paths.iter().map(|p| std::fs::read_to_string(p).expect("a case")).collect();
    assert!(texts.len() >= 10, "{paths:?}");
    let values = values_of(&texts);
    let started = std::time::Instant::now();
    // CI runs the fixed seed; `SPH_FUZZ_SEED=N` runs another set of mutants.
    let seed = std::env::var("SPH_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0xCA5E_F11E);
    let mut rng = SplitMix64(seed);
    let mut counts = Counts::default();
    let mut k = 0;
    for (path, text) in paths.iter().zip(&texts) {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        Case::from_toml_str(text, &[]).unwrap_or_else(|e| panic!("{name} is valid: {e}"));
        for _ in 0..MUTANTS_PER_CASE {
            k += 1;
            let label = format!("mutant {k} of {name}");
            let mut mutant = text.clone();
            for _ in 0..1 + rng.below(3) {
                mutant = mutate(&mutant, &mut rng, &values);
            }
            let overrides: Vec<String> = (0..if rng.below(4) == 0 { 1 + rng.below(2) } else { 0 })
                .map(|_| override_of(&mut rng, &values))
                .collect();
            counts.tried += 1;
            let parsed = catch_unwind(AssertUnwindSafe(|| Case::from_toml_str(&mutant, &overrides)))
                .unwrap_or_else(|_| panic!("{label} panicked the parser:\n{mutant}\n--set {overrides:?}"));
            let case = match parsed {
                Err(e) => {
                    counts.rejected += 1;
                    check_rejection(&label, &e, &mutant, &overrides);
                    continue;
                }
                Ok(case) => case,
            };
            counts.accepted += 1;
            let checked = catch_unwind(AssertUnwindSafe(|| {
                // What `sph run` writes as run.toml, and `sph restart` reads back.
                let again = Case::from_toml_str(&case.to_toml(), &[]);
                assert!(
                    again.as_ref().is_ok_and(|c| *c == case),
                    "{label}: run.toml does not read back: {again:?}"
                );
                assert!(case.output_times().len() <= MAX_OUTPUT_TIMES + 1, "{label}: too many output times");
                assert!(!case.name().contains('/'), "{label}");
                if let Some(dir) = &case.output.directory {
                    let below = Path::new(dir.as_str())
                        .components()
                        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
                    assert!(below, "{label}: output.directory {dir} leaves the current directory");
                }
            }));
            if checked.is_err() {
                panic!("{label} was accepted but failed its checks:\n{mutant}\n--set {overrides:?}");
            }
            if particle_estimate(&case) > MAX_PARTICLES_TO_BUILD {
                counts.not_built += 1;
                continue;
            }
            let built = catch_unwind(AssertUnwindSafe(|| scene::build(&case).map(|s| s.len())))
                .unwrap_or_else(|_| {
                    panic!("{label} panicked the scene builder:\n{mutant}\n--set {overrides:?}")
                });
            match built {
                Ok(_) => counts.built += 1,
                Err(e) => {
                    counts.build_rejected += 1;
                    check_rejection(&label, &e, &mutant, &overrides);
                }
            }
        }
    }
    // A panic fails the test above, so a printed line always has 0 panics.
    eprintln!(
        "case mutants of {} files (seed {seed}): {} tried, {} rejected, {} accepted ({} built into a solver, {} \
         rejected by the builder, {} too large to build), 0 panics, {:.2} s",
        paths.len(),
        counts.tried,
        counts.rejected,
        counts.accepted,
        counts.built,
        counts.build_rejected,
        counts.not_built,
        started.elapsed().as_secs_f64()
    );
    assert!(counts.tried >= 1_000);
    assert!(counts.rejected > 0 && counts.accepted > 0, "{counts:?}");
}

/// Found by the fuzzer: toml 0.8 reports a control character in a comment with an empty message,
/// which the user would have seen as a bare `(line 2)`.
#[test]
fn a_control_character_in_a_comment_is_reported_with_its_line() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases/sod.toml")).expect("sod");
    let text = text.replacen("Sod's", "Sod\u{10}s", 1);
    for overrides in [vec![], vec!["simulation.courant=0.5".to_string()]] {
        let e = Case::from_toml_str(&text, &overrides).expect_err("a control character");
        assert_eq!(e.line, Some(1), "{e}");
        assert!(e.message.contains("U+0010"), "{e}");
    }
}
