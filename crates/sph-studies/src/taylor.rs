//! The Taylor bar (`cases/taylor_bar.toml`) run and measured as a finite-element analyst reads
//! the deformed mesh: the bar's length, the radius of its impact face, the radius profile of the
//! foot and the largest gap inside it.
//!
//! The wall is the plane z = 0 and a particle stands for a cell of size dx around its centre, so
//! - length = highest particle centre + dx/2 (exact at t = 0);
//! - face radius = R0 + the radial growth of the outermost particle of the face layer (the
//!   particles within dx/2 of the lowest centre) since t = 0. On a cubic lattice the outermost
//!   centres of a circle sit a fraction of dx inside it (0.316 cm against R0 = 0.32 cm at
//!   dx = 0.04 cm), so their growth, not their radius plus dx/2, is what measures the bulge;
//! - the profile r(z): the largest distance from the axis of the particle centres in each layer
//!   of thickness dx above the wall (the first at the wall). The finite-element references have
//!   the foot widest at the wall;
//! - the largest gap: the largest distance from a point inside the foot (at least dx inside its
//!   profile, below [`FOOT_HEIGHT`]) to the nearest particle centre, in units of dx. A cubic
//!   lattice has sqrt(3)/2 = 0.87 (the cell centres); a strongly sheared but whole lattice a little
//!   more; a void where particles are missing shows as a gap of 1.5 dx and more.

use std::time::Instant;

use sph_core::case::Case;
use sph_core::scene::{self, State};
use sph_core::Real;

/// The bar's initial length (mm).
pub const LENGTH0_MM: Real = 32.4;
/// The bar's initial radius (mm).
pub const RADIUS0_MM: Real = 3.2;
/// The finite-element final length (mm): the references quote 21.42 to 21.48 mm.
pub const FE_LENGTH_MM: Real = 21.45;
/// The finite-element final radius of the impact face (mm).
pub const FE_RADIUS_MM: Real = 7.12;
/// The height above the wall (cm) of the foot searched for gaps (2.4 mm: the six layers of the
/// case's 0.4 mm lattice over which the foot is wider than the shank).
pub const FOOT_HEIGHT: Real = 0.24;
/// The gap (in dx) from which a point counts as inside a hole: a ball of 1.5 dx holds about 14
/// lattice cells, far beyond what shearing a whole lattice opens (about 1.15 dx for a cell
/// stretched 2 x 1 x 0.5).
pub const HOLE_GAP: Real = 1.5;

/// Length (mm) of the bar in `s`, particle spacing `dx` (cm).
pub fn length_mm(s: &State, dx: Real) -> Real {
    let top = (0..s.active).map(|i| s.position()[3 * i + 2]).fold(Real::NEG_INFINITY, Real::max);
    10.0 * (top + 0.5 * dx)
}

/// The largest distance from the axis of a particle in the face layer (cm).
pub fn face_reach(s: &State, dx: Real) -> Real {
    let z = |i: usize| s.position()[3 * i + 2];
    let bottom = (0..s.active).map(z).fold(Real::INFINITY, Real::min);
    (0..s.active)
        .filter(|&i| z(i) < bottom + 0.5 * dx)
        .map(|i| s.position()[3 * i].hypot(s.position()[3 * i + 1]))
        .fold(0.0, Real::max)
}

/// The radius profile (mm) of the particles at `positions` (x, y, z of each, flat): the largest
/// distance from the axis of the particle centres in each layer `[k dx, (k + 1) dx)` above the
/// wall, for the layers below `height` (cm).
pub fn profile_mm(positions: &[Real], dx: Real, height: Real) -> Vec<Real> {
    let layers = (height / dx).round().max(1.0) as usize;
    let mut r = vec![0.0; layers];
    for p in positions.chunks_exact(3) {
        let k = (p[2].max(0.0) / dx) as usize;
        if k < layers {
            r[k] = Real::max(r[k], 10.0 * p[0].hypot(p[1]));
        }
    }
    r
}

/// The largest gap inside the foot and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    /// Distance from the point to the nearest particle centre, over dx.
    pub size: Real,
    /// The point's distance from the axis (mm).
    pub radius_mm: Real,
    /// The point's height above the wall (mm).
    pub height_mm: Real,
    /// The fraction of the sampled foot volume farther than [`HOLE_GAP`] dx from every particle.
    pub hole_fraction: Real,
}

/// The largest gap inside the foot of the particles at `positions` (x, y, z of each, flat; see
/// the module's doc), sampling points on a grid of dx/4 and finding their nearest particle
/// through cells of size 3 dx (so gaps are measured up to 3 dx).
pub fn largest_gap(positions: &[Real], dx: Real) -> Gap {
    let profile = profile_mm(positions, dx, FOOT_HEIGHT);
    let foot: Vec<[Real; 3]> = positions
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .filter(|p| p[2] < FOOT_HEIGHT + 2.0 * dx)
        .collect();
    let cell = 3.0 * dx;
    let reach = profile.iter().fold(0.0, |a: Real, &b| a.max(b)) / 10.0 + 2.0 * dx;
    let n = (2.0 * reach / cell).ceil() as usize + 1;
    let nz = ((FOOT_HEIGHT + 3.0 * dx) / cell).ceil() as usize + 2;
    let index = |p: &[Real; 3]| {
        let c = |v: Real, o: Real, m: usize| (((v - o) / cell).floor().max(0.0) as usize).min(m - 1);
        (c(p[0], -reach, n), c(p[1], -reach, n), c(p[2], -dx, nz))
    };
    let mut cells: Vec<Vec<usize>> = vec![Vec::new(); n * n * nz];
    for (k, p) in foot.iter().enumerate() {
        let (a, b, c) = index(p);
        cells[(c * n + b) * n + a].push(k);
    }
    let nearest = |q: &[Real; 3]| {
        let (a, b, c) = index(q);
        let mut best = Real::INFINITY;
        for cz in c.saturating_sub(1)..(c + 2).min(nz) {
            for cy in b.saturating_sub(1)..(b + 2).min(n) {
                for cx in a.saturating_sub(1)..(a + 2).min(n) {
                    for &k in &cells[(cz * n + cy) * n + cx] {
                        let p = foot[k];
                        best =
                            best.min((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2));
                    }
                }
            }
        }
        // Beyond the 3 x 3 x 3 cells the nearest centre is at least one cell (3 dx) away.
        best.sqrt().min(cell)
    };
    let step = 0.25 * dx;
    let mut gap = Gap { size: 0.0, radius_mm: 0.0, height_mm: 0.0, hole_fraction: 0.0 };
    let (mut points, mut holes) = (0usize, 0usize);
    let steps = (reach / step).ceil() as i64;
    for (layer, &r_mm) in profile.iter().enumerate() {
        let inside = r_mm / 10.0 - dx;
        let mut z = layer as Real * dx + 0.5 * step;
        while z < (layer + 1) as Real * dx {
            for iy in -steps..=steps {
                for ix in -steps..=steps {
                    let (x, y) = (ix as Real * step, iy as Real * step);
                    let r = x.hypot(y);
                    if r > inside {
                        continue;
                    }
                    let d = nearest(&[x, y, z]) / dx;
                    points += 1;
                    if d > HOLE_GAP {
                        holes += 1;
                    }
                    if d > gap.size {
                        gap = Gap { size: d, radius_mm: 10.0 * r, height_mm: 10.0 * z, hole_fraction: 0.0 };
                    }
                }
            }
            z += step;
        }
    }
    gap.hole_fraction = holes as Real / points.max(1) as Real;
    gap
}

/// One Taylor bar run.
#[derive(Debug)]
pub struct TaylorRun {
    /// Evolving particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the solver alone (build and advance) (s).
    pub wall_seconds: Real,
    /// (time in us, length in mm, face radius in mm) at t = 0 and every sampling interval.
    pub history: Vec<(Real, Real, Real)>,
    /// Largest plastic strain at the end.
    pub max_plastic_strain: Real,
    /// (initial, final) total energy.
    pub energy: (Real, Real),
    /// Mean axial velocity at the end [cm/us].
    pub final_axial_velocity: Real,
    /// The particle spacing (cm).
    pub spacing: Real,
    /// The state at the end.
    pub last: State,
}

impl TaylorRun {
    /// The final length (mm).
    pub fn length(&self) -> Real {
        self.history.last().map_or(Real::NAN, |h| h.1)
    }
    /// The final face radius (mm).
    pub fn radius(&self) -> Real {
        self.history.last().map_or(Real::NAN, |h| h.2)
    }
    /// The foot's final radius profile (mm), layer by layer from the wall (see [`profile_mm`]).
    pub fn profile(&self) -> Vec<Real> {
        profile_mm(self.evolving_positions(), self.spacing, FOOT_HEIGHT)
    }
    /// The largest gap inside the final foot (see [`largest_gap`]).
    pub fn gap(&self) -> Gap {
        largest_gap(self.evolving_positions(), self.spacing)
    }
    /// The final positions of the bar's particles (x, y, z of each, flat).
    pub fn evolving_positions(&self) -> &[Real] {
        &self.last.position()[..3 * self.last.active]
    }
}

/// Runs the Taylor bar `case` to its end time, measuring every `every` microseconds; the wall
/// time excludes the measuring.
pub fn run(case: &Case, every: Real) -> Result<TaylorRun, String> {
    let dx = case.simulation.spacing;
    let mut solving = 0.0;
    let mut clock = Instant::now();
    let mut s = scene::build(case).map_err(|e| e.to_string())?;
    solving += clock.elapsed().as_secs_f64();
    let start = s.state();
    let reach0 = face_reach(&start, dx);
    let measure = |st: &State| (length_mm(st, dx), RADIUS0_MM + 10.0 * (face_reach(st, dx) - reach0));
    let e0 = s.diagnostics().total_energy();
    let mut history = vec![(0.0, measure(&start).0, measure(&start).1)];
    let end = case.simulation.end_time;
    let mut t = 0.0;
    while t < end {
        t = (t + every).min(end);
        clock = Instant::now();
        s.advance_to(t).map_err(|e| e.to_string())?;
        solving += clock.elapsed().as_secs_f64();
        let (l, r) = measure(&s.state());
        history.push((t, l, r));
    }
    let st = s.state();
    let vz = (0..st.active).map(|i| st.velocity()[3 * i + 2]).sum::<Real>() / st.active as Real;
    Ok(TaylorRun {
        particles: st.active,
        steps: s.steps(),
        wall_seconds: solving,
        history,
        max_plastic_strain: st.plastic_strain().map_or(0.0, |p| p.iter().cloned().fold(0.0, Real::max)),
        energy: (e0, s.diagnostics().total_energy()),
        final_axial_velocity: vz,
        spacing: dx,
        last: st,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder(dx: Real, radius: Real, height: Real, skip: impl Fn(Real, Real, Real) -> bool) -> Vec<Real> {
        let mut p = vec![];
        let n = (radius / dx) as i64 + 1;
        let mut z = 0.5 * dx;
        while z < height {
            for iy in -n..=n {
                for ix in -n..=n {
                    let (x, y) = ((ix as Real + 0.5) * dx, (iy as Real + 0.5) * dx);
                    if x.hypot(y) < radius && !skip(x, y, z) {
                        p.extend([x, y, z]);
                    }
                }
            }
            z += dx;
        }
        p
    }

    #[test]
    fn a_whole_lattice_has_the_cubic_gap_and_a_missing_ball_is_found() {
        let dx = 0.04;
        let whole = cylinder(dx, 0.5, 0.4, |_, _, _| false);
        let g = largest_gap(&whole, dx);
        // The farthest point from a cubic lattice is a cell centre, sqrt(3)/2 dx away; the grid of
        // dx/4 samples points a quarter cell off the lattice, so it sees at most that.
        assert!(g.size <= 0.75f64.sqrt() + 1e-9 && g.size > 0.6, "{g:?}");
        assert_eq!(g.hole_fraction, 0.0);
        // Remove the particles within 2.5 dx of (0.1, 0, 0.12): the gap there is about 2.5 dx.
        let holed = cylinder(dx, 0.5, 0.4, |x, y, z| {
            (x - 0.1).powi(2) + y * y + (z - 0.12).powi(2) < (2.5 * dx).powi(2)
        });
        let g = largest_gap(&holed, dx);
        assert!(g.size > 2.0 && g.size < 3.0, "{g:?}");
        assert!((g.radius_mm - 1.0).abs() < 0.3 && (g.height_mm - 1.2).abs() < 0.3, "{g:?}");
        assert!(g.hole_fraction > 0.0);
    }

    #[test]
    fn the_profile_takes_the_outermost_centre_of_each_layer() {
        let dx = 0.04;
        let s = [0.1, 0.0, 0.01, 0.0, 0.3, 0.02, 0.2, 0.0, 0.05, 0.0, 0.0, 0.3];
        let p = profile_mm(&s, dx, 0.12);
        assert_eq!(p.len(), 3);
        assert!((p[0] - 3.0).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12 && p[2] == 0.0, "{p:?}");
    }
}
