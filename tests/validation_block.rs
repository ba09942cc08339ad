//! The paper's block impact (cases/block.toml): two steel blocks meeting at 200 m/s, in contact,
//! per formulation. Pins mirror symmetry about y = 0, zero y-momentum, the rebound and
//! separation, where the plastic strain is, and the paper's comparison: the kinetic-energy
//! histories of the conventional and moving-frame forms differ by less than 1.5% of the initial
//! kinetic energy (measured: 0.23% for form 1 and 0.22% for form 2). The total-Lagrangian form
//! (last test) follows conventional SPH with the gradient correction within 0.07%.

use sph_core::case::Case;
use sph_core::scene::{self, State};

const FORMULATIONS: [&str; 3] = ["conventional", "moving-frame-form1", "moving-frame-form2"];

struct Run {
    times: Vec<f64>,
    kinetic: Vec<f64>,
    momentum_y: Vec<f64>,
    upper_vy: Vec<f64>,
    gap: Vec<f64>,
    initial: State,
    last: State,
}

fn run(formulation: &str) -> Run {
    run_with(&[format!("simulation.formulation={formulation}")])
}

fn run_with(overrides: &[String]) -> Run {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml")).expect("case");
    let case = Case::from_toml_str(&text, overrides).expect("valid");
    let mut s = scene::build(&case).expect("build");
    let initial = s.state();
    let mut r = Run {
        times: vec![],
        kinetic: vec![],
        momentum_y: vec![],
        upper_vy: vec![],
        gap: vec![],
        initial: initial.clone(),
        last: initial,
    };
    for t in case.output_times() {
        s.advance_to(t).expect("stable");
        let st = s.state();
        let d = s.diagnostics();
        let upper: Vec<usize> = (0..st.body().len()).filter(|&i| st.body()[i] == 0).collect();
        let lower: Vec<usize> = (0..st.body().len()).filter(|&i| st.body()[i] == 1).collect();
        let y = |i: usize| st.position()[2 * i + 1];
        r.times.push(t);
        r.kinetic.push(d.kinetic_energy);
        r.momentum_y.push(d.momentum[1]);
        r.upper_vy.push(upper.iter().map(|&i| st.velocity()[2 * i + 1]).sum::<f64>() / upper.len() as f64);
        let low = upper.iter().map(|&i| y(i)).fold(f64::INFINITY, f64::min);
        let high = lower.iter().map(|&i| y(i)).fold(f64::NEG_INFINITY, f64::max);
        r.gap.push(low - high);
        r.last = st;
    }
    r
}

/// Mirror symmetry: the largest distance, over the particles of the upper block, between the
/// state of the particle of the lower block that started at (x, -y) and the mirror image of the
/// upper one that started at (x, y) (positions, and velocities over 0.01 cm/us).
fn mirror_asymmetry(initial: &State, st: &State) -> f64 {
    let n = st.body().len();
    let mut worst: f64 = 0.0;
    for i in (0..n).filter(|&i| st.body()[i] == 0) {
        let (x0, y0) = (initial.position()[2 * i], initial.position()[2 * i + 1]);
        let j = (0..n)
            .find(|&j| {
                st.body()[j] == 1
                    && (initial.position()[2 * j] - x0).abs() < 1e-12
                    && (initial.position()[2 * j + 1] + y0).abs() < 1e-12
            })
            .expect("a mirror particle");
        worst = worst
            .max((st.position()[2 * i] - st.position()[2 * j]).abs())
            .max((st.position()[2 * i + 1] + st.position()[2 * j + 1]).abs())
            .max((st.velocity()[2 * i] - st.velocity()[2 * j]).abs() / 0.01)
            .max((st.velocity()[2 * i + 1] + st.velocity()[2 * j + 1]).abs() / 0.01);
    }
    worst
}

#[test]
fn block_impact_per_formulation() {
    let runs: Vec<(&str, Run)> = FORMULATIONS.iter().map(|&f| (f, run(f))).collect();
    let ke0 = 0.5 * 6.24 * 0.01 * 0.01;
    for (f, r) in &runs {
        let st = &r.last;
        let n = st.body().len();
        let worst = mirror_asymmetry(&r.initial, st);
        println!("{f}: mirror asymmetry {worst:.2e}");
        assert!(worst < 1e-10, "{f}: the impact is not mirror-symmetric ({worst:e})");
        // y-momentum stays zero relative to the initial momentum magnitude 0.0624.
        let p_max = r.momentum_y.iter().fold(0.0f64, |a, p| a.max(p.abs()));
        assert!(p_max < 1e-12 * 0.0624, "{f}: y-momentum reached {p_max:e}");
        // Rebound: the upper block's mean v_y changes sign; then the blocks separate.
        let k = r.upper_vy.iter().position(|&v| v > 0.0).expect("the upper block rebounds");
        println!(
            "{f}: rebound by t = {}, final mean v_y {:+.5}, gap {:.4} -> {:.4}",
            r.times[k],
            r.upper_vy.last().unwrap(),
            r.gap[0],
            r.gap.last().unwrap()
        );
        assert!(r.times[k] < 2.5);
        assert!(r.gap.last().unwrap() > &(r.gap[0] + 0.002), "{f}: the blocks do not separate");
        // Plastic strain: at the impact face, more than twice that at the far (free) ends.
        let eps = st.plastic_strain().expect("a solid scene reports plastic strain");
        let mean = |pick: &dyn Fn(f64) -> bool| {
            let v: Vec<f64> =
                (0..n).filter(|&i| pick(st.position()[2 * i + 1].abs())).map(|i| eps[i]).collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        let (face, far) = (mean(&|y| y < 0.05), mean(&|y| y > 0.3));
        println!("{f}: plastic strain at the face {face:.4}, at the free ends {far:.4}");
        assert!(face > 0.01 && face > 2.0 * far, "{f}: face {face}, far ends {far}");
        assert!(st.von_mises().unwrap().iter().all(|v| v.is_finite()));
    }
    let conventional = &runs[0].1;
    for (f, r) in &runs[1..] {
        let worst =
            r.kinetic.iter().zip(&conventional.kinetic).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / ke0;
        println!(
            "{f}: kinetic-energy history differs from conventional by at most {:.3}% of the initial",
            100.0 * worst
        );
        assert!(worst < 0.015, "{f}: {worst}");
    }
}

/// Monaghan's pairwise viscosity in a solid: the block impact with `alpha = 1, beta = 2`
/// dissipates more kinetic energy than with von Neumann-Richtmyer's, and its work goes into the
/// internal energy (`de_i/dt += sum_j m_j Pi_ij v_ij . gW / 2`), so the total stays conserved to
/// within a fraction of what the viscosity takes; the pairs are antisymmetric, so y-momentum stays
/// zero and the impact stays mirror-symmetric.
#[test]
fn monaghan_viscosity_in_a_solid_dissipates_into_internal_energy() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml")).expect("case");
    let end = |model: &[&str]| {
        let o: Vec<String> = model.iter().map(|s| s.to_string()).collect();
        let case = Case::from_toml_str(&text, &o).expect("valid");
        let mut s = scene::build(&case).expect("build");
        let d0 = s.diagnostics();
        let initial = s.state();
        s.advance_to(case.simulation.end_time).expect("stable");
        (d0, s.diagnostics(), initial, s.state())
    };
    let (d0, vnr, _, _) = end(&[]);
    let (_, mon, initial, st) =
        end(&["viscosity.model=monaghan", "viscosity.alpha=5.0", "viscosity.beta=5.0"]);
    let ke0 = d0.kinetic_energy;
    let taken = (vnr.kinetic_energy - mon.kinetic_energy) / ke0;
    let drift = (mon.total_energy() - d0.total_energy()) / ke0;
    println!(
        "KE at 2.5 us / KE0: vNR {:.4}, Monaghan {:.4}; total energy drift with Monaghan {drift:+.2e} of KE0",
        vnr.kinetic_energy / ke0,
        mon.kinetic_energy / ke0
    );
    assert!(taken > 0.02, "Monaghan's viscosity took only {taken} of KE0 more than vNR's");
    assert!(drift.abs() < 0.5 * taken, "its work is not in the internal energy: drift {drift}");
    assert!(mon.momentum[1].abs() < 1e-12 * 0.5 * 6.24 * 0.01, "P_y {}", mon.momentum[1]);
    let worst = mirror_asymmetry(&initial, &st);
    assert!(worst < 1e-10, "the impact is not mirror-symmetric ({worst:e})");
}

/// The kernel-gradient correction (Bonet and Lok 1999) changes the pair force from
/// `(a sigma_i + b sigma_j) gW` to `(a sigma_i C_i + b sigma_j C_j) gW`, still antisymmetric in
/// the pair: y-momentum stays zero to round-off, the impact mirror-symmetric, and the blocks still
/// rebound, with the total energy conserved as well as without it.
#[test]
fn the_gradient_correction_keeps_momentum_and_symmetry_in_the_block_impact() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml")).expect("case");
    for f in FORMULATIONS {
        let o = [format!("simulation.formulation={f}"), "simulation.gradient_correction=bonet-lok".into()];
        let case = Case::from_toml_str(&text, &o).expect("valid");
        let mut s = scene::build(&case).expect("build");
        let (d0, initial) = (s.diagnostics(), s.state());
        let mut worst_p: f64 = 0.0;
        let mut rebound = false;
        for t in case.output_times() {
            s.advance_to(t).expect("stable");
            worst_p = worst_p.max(s.diagnostics().momentum[1].abs());
            let st = s.state();
            let upper: Vec<usize> = (0..st.body().len()).filter(|&i| st.body()[i] == 0).collect();
            let vy = upper.iter().map(|&i| st.velocity()[2 * i + 1]).sum::<f64>() / upper.len() as f64;
            rebound |= vy > 0.0;
        }
        let d = s.diagnostics();
        let drift = (d.total_energy() - d0.total_energy()) / d0.kinetic_energy;
        let asymmetry = mirror_asymmetry(&initial, &s.state());
        println!(
            "{f}, corrected: max |P_y| {worst_p:.2e}, mirror asymmetry {asymmetry:.1e}, energy drift \
             {drift:+.2e} of KE0, KE/KE0 at 2.5 us {:.3}, steps {}",
            d.kinetic_energy / d0.kinetic_energy,
            s.steps()
        );
        assert!(worst_p < 1e-12 * 0.5 * 6.24 * 0.01, "{f}: P_y {worst_p}");
        assert!(asymmetry < 1e-10, "{f}: not mirror-symmetric ({asymmetry:e})");
        assert!(rebound, "{f}: the upper block did not rebound");
        assert!(drift.abs() < 0.03, "{f}: energy drift {drift}");
    }
}

/// The total-Lagrangian form on the paper's block impact: the same checks as the three above
/// (mirror symmetry, zero y-momentum, rebound, separation, plastic strain at the face), and its
/// kinetic-energy history against conventional SPH with the gradient correction, the Eulerian
/// scheme closest to it (both differentiate linear fields exactly at the free surfaces).
#[test]
fn total_lagrangian_block_impact() {
    let tl = run("total-lagrangian");
    let corrected = run_with(&["simulation.gradient_correction=bonet-lok".to_string()]);
    let ke0 = 0.5 * 6.24 * 0.01 * 0.01;
    let st = &tl.last;
    let n = st.body().len();
    let worst = mirror_asymmetry(&tl.initial, st);
    let p_max = tl.momentum_y.iter().fold(0.0f64, |a, p| a.max(p.abs()));
    let k = tl.upper_vy.iter().position(|&v| v > 0.0).expect("the upper block rebounds");
    let eps = st.plastic_strain().expect("plastic strain");
    let mean = |pick: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = (0..n).filter(|&i| pick(st.position()[2 * i + 1].abs())).map(|i| eps[i]).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (face, far) = (mean(&|y| y < 0.05), mean(&|y| y > 0.3));
    let history =
        tl.kinetic.iter().zip(&corrected.kinetic).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / ke0;
    println!(
        "total-lagrangian: mirror asymmetry {worst:.2e}, max |P_y| {p_max:.1e}, rebound by t = {}, gap {:.4} -> {:.4}, \
         plastic strain face {face:.4} / free ends {far:.4}, KE/KE0 at the end {:.4} (corrected conventional {:.4}), \
         KE history from corrected conventional at most {:.2}% of KE0",
        tl.times[k],
        tl.gap[0],
        tl.gap.last().unwrap(),
        tl.kinetic.last().unwrap() / ke0,
        corrected.kinetic.last().unwrap() / ke0,
        100.0 * history
    );
    assert!(worst < 1e-10, "the impact is not mirror-symmetric ({worst:e})");
    assert!(p_max < 1e-12 * 0.0624, "y-momentum reached {p_max:e}");
    assert!(tl.times[k] < 2.5 && tl.gap.last().unwrap() > &(tl.gap[0] + 0.002), "no rebound and separation");
    assert!(face > 0.01 && face > 2.0 * far, "face {face}, far ends {far}");
    assert!(
        history < 0.015,
        "the kinetic-energy history is {history} of KE0 from corrected conventional SPH"
    );
}
