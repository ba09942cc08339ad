//! Spall in a flyer-plate impact (cases/spall_plate.toml): 2 mm of aluminium onto 4 mm of
//! aluminium at 400 m/s in 1D, the target's tension limited by a pressure cutoff of -1.2 GPa at
//! which a particle fails, or by Grady-Kipp tensile fracture (Weibull flaws, cracks growing at
//! 0.4 c_l) in place of the cutoff.
//!
//! What theory says (acoustic waves, Antoun et al., *Spall Fracture*, Springer 2003, ch. 2):
//! - the two release waves meet inside the target at one flyer thickness from its free surface:
//!   the spall plane, where the tension first reaches what the material carries;
//! - the free surface first moves at about the impact speed (the symmetric impact's particle
//!   velocity, doubled at the free surface); then it is pulled back, and an intact plate rings
//!   down to rest (its free surface back near zero), while a spalled one is arrested part-way
//!   (the spall plane's opening reflects the tension).
//!
//! The acoustic estimate of the spall strength from the pull-back, `rho0 c0 du / 2`, reads 0.82
//! GPa here against the 1.39 GPa the plane carried (the cutoff and the yielding deviator `2 Y /
//! 3`) at 200 particles in the target, the same at 400 and 800: not asserted, see
//! docs/validation.md.

use sph_core::case::{Case, Damage};
use sph_core::damage::GradyKipp;
use sph_core::scene;

const RHO0: f64 = 2.703;
const C0: f64 = 0.524;
const CUTOFF: f64 = -0.012;
const YIELD: f64 = 0.0029;

/// The free-surface velocity history and where the target first failed.
struct Spall {
    /// (time, free-surface velocity), every 0.01 us.
    history: Vec<(f64, f64)>,
    /// Where (x) and when the first particle was damaged (for the cutoff: failed).
    plane: Option<(f64, f64)>,
    /// Where and when the first crack opened (two neighbouring particles failed).
    failed: Option<(f64, f64)>,
    /// The target's initial free surface.
    free_surface: f64,
}

/// The shipped case with `overrides`.
fn case(overrides: &[String]) -> Case {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/spall_plate.toml"))
        .expect("cases/spall_plate.toml");
    Case::from_toml_str(&text, overrides).expect("valid")
}

/// Grady-Kipp fracture for the aluminium in place of the cutoff: m = 8 and k such that a
/// particle (volume 0.002 cm^3 per cm^2) has its ten flaws active by a strain of about 0.028,
/// where `(1 - D) E eps` has peaked at about 1.4 GPa (`E eps m / (m + 1)` at `eps = eps_10 (m +
/// 1)^(-1/m)`): the stress the cutoff run's plane carried, cutoff and deviator.
fn grady_kipp() -> GradyKipp {
    GradyKipp {
        weibull_k: 1.4e16,
        weibull_m: 8.0,
        crack_speed_fraction: 0.4,
        flaws_per_particle: 10,
        seed: 1,
    }
}

fn run(case: &Case) -> Spall {
    let mut s = scene::build(case).expect("builds");
    let st = s.state();
    let last = (0..st.active).max_by(|&a, &b| st.position()[a].total_cmp(&st.position()[b])).unwrap();
    let free_surface = st.position()[last];
    let (mut history, mut plane, mut failed) = (vec![], None, None);
    let mut t = 0.0;
    while t < case.simulation.end_time - 1e-9 {
        t += 0.01;
        s.advance_to(t).expect("stable");
        let st = s.state();
        history.push((t, st.velocity()[last]));
        let damage = st.damage().expect("a cutoff or a damage model carries damage");
        if plane.is_none() {
            if let Some(i) = (0..st.active).find(|&i| damage[i] > 0.0) {
                plane = Some((st.position()[i], t));
            }
        }
        if failed.is_none() {
            // The first crack: two particles next to each other along x both failed (their
            // pair parts).
            let mut order: Vec<usize> = (0..st.active).collect();
            order.sort_by(|&a, &b| st.position()[a].total_cmp(&st.position()[b]));
            if let Some(w) = order.windows(2).find(|w| damage[w[0]] >= 1.0 && damage[w[1]] >= 1.0) {
                failed = Some((0.5 * (st.position()[w[0]] + st.position()[w[1]]), t));
            }
        }
    }
    Spall { history, plane, failed, free_surface }
}

impl Spall {
    /// The free surface's plateau velocity and the pull-back's minimum: the minimum after the
    /// velocity first reaches 85% of the impact speed, and the plateau the highest velocity
    /// between the two.
    fn pull_back(&self) -> (f64, f64) {
        let reach = self.history.iter().position(|h| h.1 >= 0.85 * 0.04).expect("the free surface moves");
        let after = &self.history[reach..];
        let low = (0..after.len()).min_by(|&a, &b| after[a].1.total_cmp(&after[b].1)).unwrap();
        let peak = after[..=low].iter().map(|h| h.1).fold(f64::MIN, f64::max);
        (peak, after[low].1)
    }
}

#[test]
fn the_target_spalls_one_flyer_thickness_deep_and_the_pull_back_is_arrested() {
    let spall = run(&case(&[]));
    let (peak, trough) = spall.pull_back();
    let (x, when) = spall.plane.expect("the target reaches the cutoff");
    let depth = spall.free_surface - x;
    let estimate = 0.5 * RHO0 * C0 * (peak - trough);
    let carried = -CUTOFF + 2.0 / 3.0 * YIELD;
    println!(
        "free surface: plateau {peak:.5} cm/us, pull-back to {trough:.5} (rho0 c0 du / 2 = {estimate:.5} Mbar \
         against {carried:.5} carried); the cutoff first reached {depth:.4} cm from the free surface at {when:.2} us"
    );
    // The plateau is the impact speed less the elastic-plastic wave's loss (measured -0.7%):
    // within 3%.
    assert!((peak / 0.04 - 1.0).abs() < 0.03, "plateau free-surface velocity {peak}");
    // The plane one flyer thickness deep (measured -1.4%), within a particle spacing (1%) and
    // the shock's lead over the release (U_s is 6% above c0, which moves the meeting by 4%).
    assert!((depth / 0.2 - 1.0).abs() < 0.05, "the spall plane is {depth} cm from the free surface, not 0.2");
    // The acoustic time of the meeting: the shock crosses the target (0.4 cm at U_s = 0.58
    // cm/us) and the release comes back 0.2 cm at c_l = 0.64: 0.69 + 0.31 = 1.0 us, within the
    // release fan's spread (10%) and the 0.01 us sampling; measured 1.11 us.
    assert!((when - 1.0).abs() < 0.15, "the plane opened at {when} us");
    // An intact plate (the cutoff out of reach) rings down to near rest; the spalled one is
    // arrested at more than half the plateau.
    let intact = run(&case(&["materials.0.pressure_cutoff=-1.0".to_string()]));
    let (_, intact_trough) = intact.pull_back();
    println!("with the cutoff out of reach: pull-back to {intact_trough:.5} cm/us");
    assert!(intact.plane.is_none());
    assert!(intact_trough < 0.1 * peak, "the intact plate's free surface stays at {intact_trough}");
    assert!(trough > 0.5 * peak, "the spalled plate's free surface falls to {trough}");
}

/// Grady-Kipp fracture in place of the cutoff: the plane opens where the release waves meet and
/// where the cutoff run's does, a little later (the flaws activate over a range of strain and the
/// cracks take a few steps to grow), and the pull-back is arrested as the cutoff's is.
#[test]
fn grady_kipp_spalls_where_the_cutoff_does() {
    let mut gk = case(&[]);
    gk.materials[0].pressure_cutoff = None;
    gk.materials[0].damage = Some(Damage::GradyKipp(grady_kipp()));
    let fracture = run(&gk);
    let cutoff = run(&case(&[]));
    let (peak, trough) = fracture.pull_back();
    let (x0, t0) = fracture.plane.expect("a flaw activates");
    let (x, when) = fracture.failed.expect("the target fails");
    let (xc, tc) = cutoff.failed.expect("the cutoff is reached");
    let (depth, depth_cutoff) = (fracture.free_surface - x, cutoff.free_surface - xc);
    let (_, trough_cutoff) = cutoff.pull_back();
    println!(
        "Grady-Kipp: first damage {:.4} cm deep at {t0:.2} us, first failure {depth:.4} cm deep at {when:.2} us; \
         cutoff: {depth_cutoff:.4} cm at {tc:.2} us; free surface plateau {peak:.5}, pull-back to {trough:.5} \
         (cutoff: {trough_cutoff:.5}) cm/us",
        fracture.free_surface - x0
    );
    // One flyer thickness deep (the acoustic meeting of the releases), within the 5% of the
    // cutoff's test, and within two particle spacings (0.004 cm) of the cutoff run's plane.
    assert!((depth / 0.2 - 1.0).abs() < 0.05, "the plane is {depth} cm from the free surface, not 0.2");
    assert!((depth - depth_cutoff).abs() <= 0.004 + 1e-9, "{depth} against the cutoff's {depth_cutoff}");
    // At the acoustic time (1.0 us) within the cutoff test's 0.15 us, and no earlier than the
    // cutoff run's plane (the damaged plane carries tension while its cracks grow).
    assert!((when - 1.0).abs() < 0.15, "the plane failed at {when} us");
    assert!(when >= tc - 0.01, "Grady-Kipp failed at {when} us, before the cutoff's {tc}");
    // The pull-back arrested, as the cutoff's.
    assert!(trough > 0.5 * peak, "the spalled plate's free surface falls to {trough}");
}

/// The free-surface velocity history near the axis (the mean of the target's free-surface
/// particles within half a spacing of y = 0, every 0.01 us) and where and when a target
/// particle within 0.1 cm of the axis was first damaged, in a 2D run.
fn run_2d(case: &Case) -> Spall {
    let mut s = scene::build(case).expect("builds");
    let dx = case.simulation.spacing;
    let st = s.state();
    let x = |st: &sph_core::fields::State, i: usize| [st.position()[2 * i], st.position()[2 * i + 1]];
    let axis: Vec<usize> = (0..st.active).filter(|&i| x(&st, i)[1].abs() < 0.5 * dx).collect();
    let free_surface = axis.iter().map(|&i| x(&st, i)[0]).fold(f64::MIN, f64::max);
    let surface: Vec<usize> = axis.into_iter().filter(|&i| x(&st, i)[0] == free_surface).collect();
    assert_eq!(surface.len(), 2, "the two rows either side of the axis");
    let (mut history, mut plane) = (vec![], None);
    let mut t = 0.0;
    while t < case.simulation.end_time - 1e-9 {
        t += 0.01;
        s.advance_to(t).expect("stable");
        let st = s.state();
        let v = st.velocity();
        history.push((t, surface.iter().map(|&i| v[2 * i]).sum::<f64>() / surface.len() as f64));
        let damage = st.damage().expect("a cutoff carries damage");
        if plane.is_none() {
            let hit: Vec<usize> =
                (0..st.active).filter(|&i| damage[i] > 0.0 && x(&st, i)[1].abs() < 0.1).collect();
            if !hit.is_empty() {
                let mean = hit.iter().map(|&i| x(&st, i)[0]).sum::<f64>() / hit.len() as f64;
                plane = Some((mean, t));
            }
        }
    }
    Spall { history, plane, failed: None, free_surface }
}

/// `cases/spall_plate_2d.toml`: the plates of the 1D case 20 mm high in plane strain, at a
/// spacing of 0.005 cm. Near the axis the 2D run is the 1D one until the releases from the free
/// edges arrive (about 1.5 us; the run ends there), so it is held to the 1D run at the same
/// spacing: the spall plane at the same depth and time, the free surface's plateau and
/// pull-back the same. Measured: depth 0.1744 against 0.1745 cm, first damage at 1.14 against
/// 1.13 us, plateau 0.03999 against 0.04009 cm/us, pull-back to 0.0284 against 0.0280 at 1.42
/// us. At this spacing both planes are 13% shallower than the acoustic 0.2 cm that the 1D case
/// meets within 1.5% at 0.002 cm (the first test): a resolution error of the coarse CI run,
/// shared by 1D and 2D.
#[test]
fn the_2d_plate_spalls_like_the_1d_one_near_its_axis() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/spall_plate_2d.toml"))
        .expect("cases/spall_plate_2d.toml");
    let end = ["simulation.end_time=1.5".to_string()];
    let planar = Case::from_toml_str(&text, &end).expect("valid");
    let dx = planar.simulation.spacing;
    let two = run_2d(&planar);
    let one = run(&case(&[format!("simulation.spacing={dx}"), end[0].clone()]));
    let ((x2, t2), (x1, t1)) = (two.plane.expect("2D spalls"), one.plane.expect("1D spalls"));
    let (depth2, depth1) = (two.free_surface - x2, one.free_surface - x1);
    let ((peak2, trough2), (peak1, trough1)) = (two.pull_back(), one.pull_back());
    println!(
        "2D near the axis: plane {depth2:.4} cm deep at {t2:.2} us, plateau {peak2:.5}, pull-back to \
         {trough2:.5} cm/us; 1D at dx = {dx}: {depth1:.4} cm at {t1:.2} us, {peak1:.5}, {trough1:.5}"
    );
    // The same plane: within one spacing, and within two samples of 0.01 us.
    assert!((depth2 - depth1).abs() <= dx, "2D plane {depth2} cm deep against 1D {depth1}");
    assert!((t2 - t1).abs() <= 0.02 + 1e-9, "2D plane at {t2} us against 1D {t1}");
    // The same free-surface history: the plateau within 1% (measured 0.25%), the pull-back's
    // trough within 5% of the plateau (measured 1%).
    assert!((peak2 / peak1 - 1.0).abs() < 0.01, "plateau {peak2} against {peak1}");
    assert!((trough2 - trough1).abs() < 0.05 * peak1, "trough {trough2} against {trough1}");
    // And the spall is arrested as in 1D (more than half the plateau).
    assert!(trough2 > 0.5 * peak2, "the 2D free surface falls to {trough2}");
}
