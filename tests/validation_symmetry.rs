//! Symmetry planes (`[domain] symmetry`): a part of a symmetric problem with its mirror planes
//! computes what the whole does. A 2D gas blast as a quarter (two planes, the corner between
//! them) and as a half, against the full blast; the block impact (2D, elastic-plastic, two bodies
//! in contact) as a half against the full; each matching particle's density, pressure, velocity
//! and stress equal to round-off. The same part without its planes (free surfaces where the
//! planes were) differs at the order of the solution, so the comparison can fail. And planes that
//! cut a body are refused.

use sph_core::case::Case;
use sph_core::scene::{self, Initial, State};
use sph_core::Real;

/// The blast: gas at rho = 1 in the box `[lo, 1]^2` (`lo` = -1 for the full box, 0 for the
/// quarter's axes), pressure `1 + 9 exp(-(r / 0.15)^2)` about the origin, with `planes`.
fn blast(lo: [Real; 2], planes: &str) -> (Vec<Real>, State) {
    let text = format!(
        r#"
[simulation]
dimension = 2
spacing = 0.025
end_time = 0.12

[[materials]]
name = "gas"
eos = {{ type = "ideal-gas", gamma = 1.4 }}

[[bodies]]
name = "gas"
material = "gas"
shape = {{ type = "box", min = [{}, {}], max = [1.0, 1.0] }}
density = 1.0
pressure = 1.0

[domain]
symmetry = [{planes}]
"#,
        lo[0], lo[1]
    );
    let case = Case::from_toml_str(&text, &[]).expect("valid");
    let x = scene::build(&case).expect("build").state().position().to_vec();
    let pressure =
        x.chunks_exact(2).map(|p| 1.0 + 9.0 * (-(p[0] * p[0] + p[1] * p[1]) / 0.0225).exp()).collect();
    let mut solver =
        scene::build_with(&case, &Initial { pressure: Some(pressure), ..Initial::default() }).expect("build");
    solver.advance_to(case.simulation.end_time).expect("stable");
    (x, solver.state())
}

/// The particle of `whole` at each initial position of `part` (to 1e-9 of the spacing), by
/// index: both runs start from lattices built alike.
fn matching(part: &[Real], whole: &[Real], d: usize, spacing: Real) -> Vec<usize> {
    let key = |p: &[Real]| -> Vec<i64> { p.iter().map(|x| (x / spacing * 2.0).round() as i64).collect() };
    let index: std::collections::HashMap<Vec<i64>, usize> =
        whole.chunks_exact(d).enumerate().map(|(i, p)| (key(p), i)).collect();
    part.chunks_exact(d)
        .map(|p| {
            let i = index[&key(p)];
            assert!((0..d).all(|a| (whole[i * d + a] - p[a]).abs() < 1e-9 * spacing));
            i
        })
        .collect()
}

/// The largest difference between `part` and the matching particles of `whole`, over the
/// fields' scales: density and pressure over their largest values, velocity over the largest
/// speed, stress over its largest component.
fn largest_difference(part: &State, whole: &State, map: &[usize]) -> Real {
    let d = part.dimension;
    let scale = |v: &[Real]| v.iter().map(|x| x.abs()).fold(0.0, Real::max).max(Real::MIN_POSITIVE);
    let mut worst: Real = 0.0;
    for (a, b) in [
        (part.density(), whole.density()),
        (part.pressure(), whole.pressure()),
        (part.velocity(), whole.velocity()),
        (part.position(), whole.position()),
    ] {
        let width = a.len() / map.len();
        let s = scale(b);
        for (k, &i) in map.iter().enumerate() {
            for q in 0..width {
                worst = worst.max((a[k * width + q] - b[i * width + q]).abs() / s);
            }
        }
    }
    if let (Some(a), Some(b)) = (part.stress(), whole.stress()) {
        let (width, s) = (a.len() / map.len(), scale(b));
        for (k, &i) in map.iter().enumerate() {
            for q in 0..width {
                worst = worst.max((a[k * width + q] - b[i * width + q]).abs() / s);
            }
        }
    }
    let _ = d;
    worst
}

/// The blast (6,400 particles in the full box, 90 steps, the shock a third of the way out) as a
/// quarter with planes x = 0 and y = 0 and as a half with x = 0: every particle of the part
/// matches the full run's to 1e-10 of each field's scale. Why that bound: the part and the whole
/// differ only in the order in which each particle adds its neighbours (the whole by id, the
/// part by id and then its images), a rounding of 1e-16 a sum; the shock amplifies such
/// differences by no more than its density ratio a step, and over 90 steps 1e-10 leaves six
/// orders of magnitude above what the measurement gives and below any physical difference (the
/// quarter without its planes differs at 1e-1).
#[test]
fn a_quarter_and_a_half_blast_equal_the_full_blast() {
    let (x_full, full) = blast([-1.0, -1.0], "");
    for (lo, planes, name) in [
        ([0.0, 0.0], r#"{ axis = "x", at = 0.0 }, { axis = "y", at = 0.0 }"#, "quarter"),
        ([0.0, -1.0], r#"{ axis = "x", at = 0.0 }"#, "half"),
        ([0.0, 0.0], "", "quarter without its planes"),
    ] {
        let (x_part, part) = blast(lo, planes);
        let map = matching(&x_part, &x_full, 2, 0.025);
        // Positions at the end: each particle of the part where the whole's is.
        let worst = largest_difference(&part, &full, &map);
        eprintln!(
            "blast {name}: {} particles, largest difference {worst:e} of the fields' scales",
            map.len()
        );
        if planes.is_empty() {
            assert!(worst > 1e-2, "{name}: the planes matter: {worst:e}");
        } else {
            assert!(worst < 1e-10, "{name}: {worst:e}");
        }
    }
}

/// The block impact (`cases/block.toml`: two steel blocks, elastic-plastic, meeting through
/// contact) to 1 us as its half x > 0.5 with the plane x = 0.5: the images of the other body meet
/// through contact, those of its own as one continuum, the stress's shear component reverses in
/// the mirror. Every particle of the half matches the full run to 1e-10 of each field's scale
/// (the reason as for the blast; here the plane's reflection 2 x 0.5 - x rounds too, 1e-16).
#[test]
fn a_half_block_impact_equals_the_full_one() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml"))
        .expect("cases/block.toml");
    let run = |o: &[&str]| {
        let mut set: Vec<String> = vec!["simulation.end_time=1.0".into()];
        set.extend(o.iter().map(|s| s.to_string()));
        let case = Case::from_toml_str(&text, &set).expect("valid");
        let mut s = scene::build(&case).expect("build");
        let x0 = s.state().position().to_vec();
        s.advance_to(1.0).expect("stable");
        (x0, s.state(), s.steps())
    };
    let (x_full, full, steps) = run(&[]);
    let half = [
        "bodies.0.shape.min=[0.5, 0.0]",
        "bodies.1.shape.min=[0.5, -0.4]",
        "domain.symmetry=[{ axis = \"x\", at = 0.5 }]",
    ];
    let (x_half, part, half_steps) = run(&half);
    // The full blocks with the plane through their middle: the plane keeps the half above it
    // (on the full lattice, whose sites round differently from the half's by an ulp).
    let (x_cut, cut, _) = run(&half[2..]);
    assert_eq!(x_cut.len(), x_half.len(), "the cut keeps the particles of the half");
    let cut_worst = largest_difference(&cut, &full, &matching(&x_cut, &x_full, 2, 0.02));
    eprintln!("block cut through its middle: largest difference {cut_worst:e}");
    assert!(cut_worst < 1e-10, "{cut_worst:e}");
    let map = matching(&x_half, &x_full, 2, 0.02);
    let worst = largest_difference(&part, &full, &map);
    eprintln!(
        "block half: {} particles, {half_steps} steps (full {steps}), largest difference {worst:e}",
        map.len()
    );
    assert!(worst < 1e-10, "{worst:e}");
    let (x_open, open, _) = run(&half[..2]);
    let map = matching(&x_open, &x_full, 2, 0.02);
    let worst = largest_difference(&open, &full, &map);
    eprintln!("block half without its plane: largest difference {worst:e}");
    assert!(worst > 1e-2, "the plane matters: {worst:e}");
}

/// Planes are refused where they cut a body off-centre (through its middle they keep the half
/// above them, see the block test), name an axis the case does not have, or lie on a periodic
/// axis.
#[test]
fn bad_planes_are_refused_naming_the_key() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml"))
        .expect("cases/block.toml");
    let refused = |o: &[&str], key: &str, says: &str| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        let e =
            Case::from_toml_str(&text, &o).and_then(|c| scene::build(&c).map(|_| ())).expect_err("refused");
        assert_eq!(e.key.as_deref(), Some(key), "{o:?}: {e}");
        assert!(e.message.contains(says), "{o:?}: {e}");
    };
    refused(&["domain.symmetry=[{ axis = \"x\", at = 0.3 }]"], "domain.symmetry[0].at", "off-centre");
    refused(&["domain.symmetry=[{ axis = \"x\", at = 0.51 }]"], "domain.symmetry[0].at", "off-centre");
    refused(&["domain.symmetry=[{ axis = \"z\", at = 0.0 }]"], "domain.symmetry[0].axis", "axis");
    refused(
        &["domain.symmetry=[{ axis = \"x\", at = 0.0 }]", "domain.periodic.x=[0.0, 1.0]"],
        "domain.symmetry[0].axis",
        "periodic",
    );
}

/// `cases/taylor_bar_quarter.toml` (3D, J2 plasticity, the gradient correction, a wall; two
/// planes through the bar's axis) against `cases/taylor_bar.toml`, coarse (dx = 0.8 mm) to 20 us,
/// when the foot has formed: every particle of the quarter matches the full bar's to 1e-10 of
/// each field's scale (the reason as for the blast), so its length and face radius are the full
/// bar's.
#[test]
fn the_quarter_taylor_bar_equals_the_full_bar() {
    let read = |name: &str| {
        std::fs::read_to_string(format!("{}/cases/{name}", env!("CARGO_MANIFEST_DIR"))).expect("the case")
    };
    let run = |text: &str| {
        let set = ["simulation.spacing=0.08".to_string(), "simulation.end_time=20.0".to_string()];
        let case = Case::from_toml_str(text, &set).expect("valid");
        let mut s = scene::build(&case).expect("build");
        let x0 = s.state().position().to_vec();
        s.advance_to(20.0).expect("stable");
        (x0, s.state(), s.steps())
    };
    let (x_full, full, steps) = run(&read("taylor_bar.toml"));
    let (x_quarter, quarter, quarter_steps) = run(&read("taylor_bar_quarter.toml"));
    assert_eq!(4 * x_quarter.len(), x_full.len(), "a quarter of the particles");
    let map = matching(&x_quarter, &x_full, 3, 0.08);
    let worst = largest_difference(&quarter, &full, &map);
    eprintln!(
        "Taylor bar quarter: {} particles, {quarter_steps} steps (full {steps}), largest difference {worst:e}",
        map.len()
    );
    assert!(worst < 1e-10, "{worst:e}");
}
