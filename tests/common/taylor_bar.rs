//! The Taylor bar (cases/taylor_bar.toml) run and measured: the bar's length and the radius of
//! its impact face, in mm, as a finite-element analyst reads them off the deformed mesh.
//!
//! The wall is the plane z = 0 and a particle stands for a cell of size dx around its centre, so
//! - length = highest particle centre + dx/2 (exact at t = 0);
//! - face radius = R0 + the radial growth of the outermost particle of the face layer (the
//!   particles within dx/2 of the lowest centre) since t = 0. On a cubic lattice the outermost
//!   centres of a circle sit a fraction of dx inside it (0.316 cm against R0 = 0.32 cm at
//!   dx = 0.04 cm), so their growth, not their radius plus dx/2, is what measures the bulge.
#![allow(dead_code)]

use sph_core::case::Case;
use sph_core::scene::{self, State};

/// The initial length and radius of the bar [mm].
pub const LENGTH0_MM: f64 = 32.4;
/// The initial radius [mm].
pub const RADIUS0_MM: f64 = 3.2;

/// The Taylor bar case with `overrides`.
pub fn case(overrides: &[String]) -> Case {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_bar.toml"))
        .expect("cases/taylor_bar.toml");
    Case::from_toml_str(&text, overrides).expect("the Taylor bar case is valid")
}

/// Length [mm] of the bar in `s`, particle spacing `dx` [cm].
pub fn length_mm(s: &State, dx: f64) -> f64 {
    let top = (0..s.active).map(|i| s.position()[3 * i + 2]).fold(f64::NEG_INFINITY, f64::max);
    10.0 * (top + 0.5 * dx)
}

/// The largest distance from the axis of a particle in the face layer [cm].
pub fn face_reach(s: &State, dx: f64) -> f64 {
    let z = |i: usize| s.position()[3 * i + 2];
    let bottom = (0..s.active).map(z).fold(f64::INFINITY, f64::min);
    (0..s.active)
        .filter(|&i| z(i) < bottom + 0.5 * dx)
        .map(|i| s.position()[3 * i].hypot(s.position()[3 * i + 1]))
        .fold(0.0, f64::max)
}

/// One Taylor bar run, sampled every `every` microseconds.
#[derive(Debug)]
pub struct TaylorRun {
    pub particles: usize,
    pub steps: u64,
    pub wall_seconds: f64,
    /// (time [us], length [mm], face radius [mm]).
    pub history: Vec<(f64, f64, f64)>,
    /// Largest plastic strain at the end.
    pub max_plastic_strain: f64,
    /// (initial, final) total energy.
    pub energy: (f64, f64),
    /// Mean axial velocity at the end [cm/us].
    pub final_axial_velocity: f64,
    /// The state at the end.
    pub last: State,
}

impl TaylorRun {
    /// The final length [mm].
    pub fn length(&self) -> f64 {
        self.history.last().map_or(f64::NAN, |h| h.1)
    }
    /// The final face radius [mm].
    pub fn radius(&self) -> f64 {
        self.history.last().map_or(f64::NAN, |h| h.2)
    }
}

/// Runs the Taylor bar with `overrides` to its end time.
pub fn run(overrides: &[String], every: f64) -> Result<TaylorRun, String> {
    let case = case(overrides);
    let dx = case.simulation.spacing;
    let t0 = std::time::Instant::now();
    let mut s = scene::build(&case).map_err(|e| e.to_string())?;
    let start = s.state();
    let reach0 = face_reach(&start, dx);
    let measure = |st: &State| (length_mm(st, dx), RADIUS0_MM + 10.0 * (face_reach(st, dx) - reach0));
    let e0 = s.diagnostics().total_energy();
    let mut history = vec![(0.0, measure(&start).0, measure(&start).1)];
    let end = case.simulation.end_time;
    let mut t = 0.0;
    while t < end {
        t = (t + every).min(end);
        s.advance_to(t).map_err(|e| e.to_string())?;
        let st = s.state();
        let (l, r) = measure(&st);
        history.push((t, l, r));
    }
    let st = s.state();
    let vz = (0..st.active).map(|i| st.velocity()[3 * i + 2]).sum::<f64>() / st.active as f64;
    Ok(TaylorRun {
        particles: st.active,
        steps: s.steps(),
        wall_seconds: t0.elapsed().as_secs_f64(),
        history,
        max_plastic_strain: st.plastic_strain().map_or(0.0, |p| p.iter().cloned().fold(0.0, f64::max)),
        energy: (e0, s.diagnostics().total_energy()),
        final_axial_velocity: vz,
        last: st,
    })
}
