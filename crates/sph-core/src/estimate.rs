//! What a case will cost, from the case alone and before anything is allocated: its particles
//! (counted from the shapes), its memory (the field table's bytes per particle and the
//! neighbour lists the kernel's support makes) and its steps (the stable step behind the
//! strongest wave its initial states make). `sph check` prints these without building the
//! scene, and `sph run` refuses a case whose memory exceeds what the machine has before it
//! builds one. docs/performance.md ("What a case costs before it runs") has the estimates
//! against measured runs.
//!
//! The step estimate: a run's step is `C h / S` at its worst particle ([`crate::scheme::stable_step`]),
//! and the worst particle sits in the strongest wave, not in the initial state. So each state the
//! case's bodies make is tried: each body's own, the two star states of the Riemann problem
//! between two touching ideal-gas bodies (exact, Toro ch. 4: the shock's velocity jump, the
//! compressed smoothing length of an adaptive `h`), the impact of two solids or of a body on a
//! wall (the approach speed as the jump), and a small hot body's point blast (Sedov-Taylor: its
//! step grows as the shock weakens, so its steps are `(D + 2) / 2` times the end time over its
//! step at the end). A wave's velocity jump `du` enters the signal speed as the listed
//! neighbours' largest relative speed, `PHI du`, and as the viscosity's compression,
//! `h |div v| = KAPPA du`: the shock spreads over a few particles.
//!
//! # References
//! - Toro E F, *Riemann Solvers and Numerical Methods for Fluid Dynamics*, Springer (2009), ch. 4.
//! - Kamm J R, Timmes F X, *On efficient generation of numerically robust Sedov solutions*,
//!   LA-UR-07-2849 (2007).

use crate::case::{Case, CaseError, FormulationName, KernelName, SmoothingLengthName, ViscosityModel};
use crate::eos::{energy_for_pressure, Eos, EquationOfState};
use crate::exact::riemann::{Primitive, RiemannProblem};
use crate::exact::sedov::{Geometry, Sedov};
use crate::fields::{Field, Kind, Scope};
use crate::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};
use crate::strength::Strength;
use crate::types::Real;

/// A body's particles as counted before its scene is built.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyCount {
    /// Particles (boundary ones included).
    pub particles: u64,
    /// Whether the count is the lattice's own; otherwise the shape's measure over `dx^D`
    /// (a shape too large to count in about a second).
    pub exact: bool,
    /// The body's mass.
    pub mass: Real,
}

/// Lattice cells a count may test before it falls back on the shape's measure (about a second
/// of sphere tests).
const COUNT_LIMIT: Real = 1e8;

/// The particles of every body, counted from the shapes (and the listed bodies' tables, checked
/// as the scene's set-up checks them); a body that holds no particle is an error naming its
/// shape, as at set-up.
pub fn particles(case: &Case) -> Result<Vec<BodyCount>, CaseError> {
    let d = case.simulation.dimension;
    let mut counts = Vec::with_capacity(case.bodies.len());
    for (k, body) in case.bodies.iter().enumerate() {
        let dx = body.spacing.unwrap_or(case.simulation.spacing);
        let key = format!("bodies[{k}].shape");
        if body.shape.is_list() {
            let Some(table) = case.inputs.tables.get(&k) else {
                counts.push(BodyCount { particles: 0, exact: false, mass: 0.0 });
                continue;
            };
            table.check(d).map_err(|m| CaseError::at(&key, m))?;
            let n = table.len();
            let rho = |i: usize| table.density.as_ref().map_or(body.density, |r| r[i]);
            let mass = (0..n)
                .map(|i| match (&table.mass, &table.volume) {
                    (Some(m), _) => m[i],
                    (None, Some(v)) => v[i] * rho(i),
                    (None, None) => rho(i) * dx.powi(d as i32),
                })
                .sum();
            counts.push(BodyCount { particles: n as u64, exact: true, mass });
            continue;
        }
        let mesh = case.inputs.meshes.get(&k).map(|m| &**m);
        let counted = match d {
            1 => crate::geometry::count_sites::<1>(&body.shape, dx, mesh, COUNT_LIMIT),
            2 => crate::geometry::count_sites::<2>(&body.shape, dx, mesh, COUNT_LIMIT),
            _ => crate::geometry::count_sites::<3>(&body.shape, dx, mesh, COUNT_LIMIT),
        };
        let (n, exact) = match counted {
            Some(n) => (n, true),
            None => {
                let measure = crate::geometry::measure(&body.shape, mesh, d).unwrap_or(0.0);
                ((measure / dx.powi(d as i32)).round() as u64, false)
            }
        };
        // A mesh that was not read (a case built in Rust without `sph_io::inputs::load`) is
        // the scene's error to report, with its own message.
        let unread = matches!(body.shape, crate::case::Shape::Mesh { .. }) && mesh.is_none();
        if n == 0 && !unread {
            return Err(CaseError::at(
                key,
                format!("holds no particle at spacing {dx}: make it larger or the spacing smaller"),
            ));
        }
        // A symmetry plane through the body keeps the sites above it, the others being their
        // mirror images: the fraction of the body's extent above it.
        let mut kept = n as Real;
        let mut exact = exact;
        if let Some((lo, hi)) = crate::geometry::bounds(&body.shape, mesh) {
            for plane in &case.domain.symmetry {
                let (a, at) = (plane.axis.index(), plane.at);
                if a < d && lo[a] < at && at < hi[a] {
                    kept *= (hi[a] - at) / (hi[a] - lo[a]);
                    exact = false;
                }
            }
        }
        let n = kept.round() as u64;
        let mass = n as Real * body.density * dx.powi(d as i32);
        counts.push(BodyCount { particles: n, exact, mass });
    }
    Ok(counts)
}

/// How many copies of the field table's per-particle state a run holds at its peak: the state
/// itself, the schemes' working arrays of the same order (rates, kinematics, stable steps,
/// scratch tensors) and the output's copy of a snapshot (State and the restart's rows). Fitted
/// to the peak resident sets of 1D, 2D and 3D gas and solid runs (docs/performance.md).
pub const STATE_COPIES: Real = 2.5;

/// Bytes a listed neighbour costs: a `u32` index, twice over (the list's vector grows by
/// doubling, and a rebuild fills the new list beside the old one's buffers).
pub const BYTES_PER_NEIGHBOUR: Real = 8.0;

/// The process before any particle: the binary, the thread pools' stacks, the allocator.
pub const BASELINE_BYTES: Real = 16e6;

/// What a case's particles and lists will take, before they are allocated.
#[derive(Clone, Debug, PartialEq)]
pub struct Memory {
    /// Particles, boundary ones included.
    pub particles: u64,
    /// The expected neighbours of a particle in the interior: the lattice sites within the
    /// kernel's support plus the neighbour list's skin.
    pub neighbours: Real,
    /// Neighbour lists kept: the neighbour list, and the reference pairs of a total-Lagrangian
    /// scheme or of the hourglass stiffness.
    pub lists: usize,
    /// Bytes of a particle's fields (every field of the field table the scene has).
    pub fields: Real,
    /// Bytes a particle costs in all: [`STATE_COPIES`] of its fields and its neighbours.
    pub per_particle: Real,
    /// Bytes of the whole run, [`BASELINE_BYTES`] included.
    pub total: Real,
}

/// The kernel's support radius over `h`.
pub fn support(kernel: KernelName) -> Real {
    match kernel {
        KernelName::CubicSpline => CubicSpline::SUPPORT,
        KernelName::QuinticSpline => QuinticSpline::SUPPORT,
        KernelName::WendlandC2 => WendlandC2::SUPPORT,
        KernelName::WendlandC4 => WendlandC4::SUPPORT,
    }
}

/// The lattice sites (of spacing 1) within `radius` of one, itself excluded: `2 r` in 1D,
/// `pi r^2` in 2D, `4/3 pi r^3` in 3D.
pub fn neighbours_within(dimension: usize, radius: Real) -> Real {
    use std::f64::consts::PI;
    match dimension {
        1 => 2.0 * radius,
        2 => PI * radius * radius,
        _ => 4.0 / 3.0 * PI * radius.powi(3),
    }
}

/// Bytes a particle's fields take: every field of the field table ([`crate::fields`]) the scene
/// has, at its layout's width in the case's dimension, and the variables its models declare.
pub fn field_bytes(case: &Case) -> Real {
    let d = case.simulation.dimension;
    let strength: Vec<Strength> = crate::scene::strengths(case);
    let solid = strength.iter().any(|s| *s != Strength::None);
    let switch = case.viscosity.switch != crate::case::ViscositySwitchName::None;
    let total_lagrangian = case.simulation.formulation == FormulationName::TotalLagrangian;
    let declared = crate::simulation::initial_variables(&[], &[], &strength, &crate::scene::failures(case));
    let mut bytes = 8.0 * declared.variables().len() as Real;
    for field in Field::ALL {
        let spec = field.spec();
        let has = match spec.scope {
            Scope::All => true,
            Scope::Solid => solid,
            Scope::ViscositySwitch => switch,
            Scope::TotalLagrangian => total_lagrangian,
            Scope::Declared => false, // counted above, from the models' own declarations
        };
        if has {
            let size = match spec.kind {
                Kind::Real => 8.0,
                Kind::Integer => 4.0,
            };
            bytes += size * spec.layout.width(d) as Real;
        }
    }
    bytes
}

/// The memory a case will take with the particles `counts` (from [`particles`]).
pub fn memory(case: &Case, counts: &[BodyCount]) -> Memory {
    let s = &case.simulation;
    let skin = s.neighbour_skin.unwrap_or(crate::settings::Settings::default().skin_fraction);
    let radius = support(s.kernel) * s.smoothing_length_factor * (1.0 + skin);
    let neighbours = neighbours_within(s.dimension, radius);
    let reference = s.formulation == FormulationName::TotalLagrangian || s.hourglass_stiffness > 0.0;
    let lists = 1 + usize::from(reference);
    let fields = field_bytes(case);
    let per_particle = STATE_COPIES * fields + lists as Real * (BYTES_PER_NEIGHBOUR * neighbours + 8.0);
    let particles: u64 = counts.iter().map(|c| c.particles).sum();
    let total = BASELINE_BYTES + particles as Real * per_particle;
    Memory { particles, neighbours, lists, fields, per_particle, total }
}

/// The fraction `PHI` of a wave's velocity jump that the listed neighbours' largest relative
/// speed sees (the jump spreads over a few particles), fitted on the shipped shock tubes.
pub const PHI: Real = 0.6;

/// The viscosity's compression in a wave, `h |div v| = KAPPA du`, fitted likewise.
pub const KAPPA: Real = 0.25;

/// The estimated steps of a case and what sets them.
#[derive(Clone, Debug, PartialEq)]
pub struct Steps {
    /// The estimated steps to the end time (or to `max_steps`).
    pub steps: u64,
    /// The stable step of the initial state (what the first step takes).
    pub initial_dt: Real,
    /// The step the run settles at (the smallest of the states tried; at the end time for a
    /// blast).
    pub dt: Real,
    /// What sets it, for a person: `the shock into body `right` from body `left``.
    pub limit: String,
    /// Where a gas body has a free surface: the steps without its expansion into vacuum and
    /// with the gas at its edge at the escape speed `2 c / (gamma - 1)` (the estimate is their
    /// geometric mean), and the body.
    pub range: Option<(u64, u64, String)>,
}

/// One state a case's flow passes through: its smoothing length, sound speed and the velocity
/// jump across it.
struct Flow {
    h: Real,
    c: Real,
    jump: Real,
}

/// A body's initial state.
struct Start {
    rho: Real,
    e: Real,
    p: Real,
    c: Real,
    h: Real,
    dx: Real,
    velocity: Vec<Real>,
    bounds: Option<(Vec<Real>, Vec<Real>)>,
    gamma: Option<Real>,
    solid: bool,
}

/// The signal speed of a state under the case's viscosity ([`crate::scheme::stable_step`]'s).
fn signal(case: &Case, f: &Flow) -> Real {
    let v = &case.viscosity;
    let relative = PHI * f.jump;
    match v.model {
        ViscosityModel::VonNeumannRichtmyer => {
            let q = if f.jump > 0.0 { v.linear * f.c + v.quadratic * KAPPA * f.jump } else { 0.0 };
            q + (q * q + f.c * f.c).sqrt() + relative
        }
        ViscosityModel::Monaghan => f.c + relative + 1.2 * (v.alpha * f.c + v.beta * relative),
        ViscosityModel::None => f.c + relative,
    }
}

/// The stable step of a state: what [`crate::scheme::stable_step`] gives, over the hourglass
/// stiffness's factor and the square root of the gradient correction's gain on a body's edge.
fn stable(case: &Case, f: &Flow) -> Real {
    let stiffness = if case.simulation.hourglass_stiffness > 0.0 {
        (1.0 + case.simulation.hourglass_stiffness).sqrt()
    } else {
        1.0
    };
    let s = signal(case, f);
    if s > 0.0 {
        case.simulation.courant * f.h / s / (stiffness * edge_gain(case).sqrt())
    } else {
        Real::INFINITY
    }
}

/// The gradient correction's gain (the spectral norm of Bonet and Lok's `C = B^-1`) on the edge
/// of a lattice body, where two free faces meet: a solid scene with the correction shortens
/// its step by the square root of its particles' largest gain ([`crate::scheme`]'s
/// `Kinematics::gradient_gain`), and its worst corrected particles sit on or next to its edges
/// (a corner's `B` is near-singular, below [`crate::gradient_correction::MIN_CORRECTION_DET`]
/// at `h = 2 dx`, and left uncorrected). 1 without the correction.
pub fn edge_gain(case: &Case) -> Real {
    let solid = case.materials.iter().any(|m| m.strength.is_some());
    if !solid || case.simulation.gradient_correction == crate::case::GradientCorrectionName::None {
        return 1.0;
    }
    let eta = case.simulation.smoothing_length_factor;
    fn of<const D: usize>(kernel: KernelName, eta: Real) -> Real {
        match kernel {
            KernelName::CubicSpline => gain::<D, CubicSpline>(eta),
            KernelName::QuinticSpline => gain::<D, QuinticSpline>(eta),
            KernelName::WendlandC2 => gain::<D, WendlandC2>(eta),
            KernelName::WendlandC4 => gain::<D, WendlandC4>(eta),
        }
    }
    match case.simulation.dimension {
        1 => of::<1>(case.simulation.kernel, eta),
        2 => of::<2>(case.simulation.kernel, eta),
        _ => of::<3>(case.simulation.kernel, eta),
    }
}

/// [`edge_gain`] on the lattice of spacing 1 with `h = eta`: the particle on the edge of the
/// sites with `k_0 >= 0` and `k_1 >= 0` (in 1D the end of `k_0 >= 0`),
/// `B = -sum_j V_j x_ij (grad W_ij)^T`.
fn gain<const D: usize, K: Kernel>(eta: Real) -> Real {
    use crate::types::{Matrix, Vector};
    let reach = (K::SUPPORT * eta).ceil() as i64;
    let width = (2 * reach + 1) as usize;
    let mut b = Matrix::<D>::zeros();
    for index in 0..width.pow(D as u32) {
        let mut rest = index;
        let x_j = Vector::<D>::from_fn(|_, _| {
            let k = (rest % width) as i64 - reach;
            rest /= width;
            k as Real
        });
        if x_j[0] < 0.0 || (D >= 2 && x_j[1.min(D - 1)] < 0.0) {
            continue;
        }
        let x_ij = -x_j;
        let r = x_ij.norm();
        b -= x_ij * K::gradient::<D>(&x_ij, r, eta).transpose();
    }
    // Inverted whatever its determinant: the particles just inside the edge, corrected, have
    // about its gain.
    match b.try_inverse() {
        Some(c) => crate::gradient_correction::spectral_norm(&c.transpose()).max(1.0),
        None => 1.0,
    }
}

/// The initial state of every body.
fn starts(case: &Case) -> Vec<Start> {
    let d = case.simulation.dimension;
    let eta = case.simulation.smoothing_length_factor;
    case.bodies
        .iter()
        .enumerate()
        .map(|(k, body)| {
            let material = case.materials.iter().find(|m| m.name == body.material);
            let eos: Option<Eos> = material.map(|m| m.eos);
            let shear = material.and_then(|m| m.strength).map_or(0.0, |s| s.shear_modulus());
            let state = |rho: Real, e: Option<Real>, p: Option<Real>| {
                let e = match (e, p, &eos) {
                    (Some(e), _, _) => e,
                    (None, Some(p), Some(eos)) => energy_for_pressure(eos, rho, p).unwrap_or(0.0).max(0.0),
                    _ => 0.0,
                };
                let p = eos.map_or(0.0, |eos| eos.pressure(rho, e));
                let c =
                    eos.map_or(0.0, |eos| crate::scheme::with_shear(eos.sound_speed(rho, e, p), shear, rho));
                (rho, e, p, c)
            };
            let given = state(body.density, body.internal_energy, body.pressure);
            // A particle file's own densities, energies and pressures where it has them: the
            // state of its fastest sound sets the step.
            let (rho, e, p, c) = match case.inputs.tables.get(&k) {
                Some(t) if t.density.is_some() || t.internal_energy.is_some() || t.pressure.is_some() => {
                    let column = |c: &Option<Vec<Real>>, i: usize| c.as_ref().map(|c| c[i]);
                    (0..t.len())
                        .map(|i| {
                            let rho = column(&t.density, i).unwrap_or(body.density);
                            let e = column(&t.internal_energy, i).or(body.internal_energy);
                            let p = if e.is_some() { None } else { column(&t.pressure, i).or(body.pressure) };
                            state(rho, e, p)
                        })
                        .max_by(|a, b| a.3.total_cmp(&b.3))
                        .unwrap_or(given)
                }
                _ => given,
            };
            let dx = body.spacing.unwrap_or(case.simulation.spacing);
            let bounds = match case.inputs.tables.get(&k) {
                Some(t) => {
                    let (mut lo, mut hi) = (vec![Real::INFINITY; d], vec![Real::NEG_INFINITY; d]);
                    for x in t.position.chunks_exact(d) {
                        for a in 0..d {
                            (lo[a], hi[a]) = (lo[a].min(x[a]), hi[a].max(x[a]));
                        }
                    }
                    Some((lo, hi))
                }
                None => crate::geometry::bounds(&body.shape, case.inputs.meshes.get(&k).map(|m| &**m)),
            };
            let gamma = match eos {
                Some(Eos::IdealGas(g)) if shear == 0.0 => Some(g.gamma),
                _ => None,
            };
            let velocity = body.velocity.clone().unwrap_or_else(|| vec![0.0; d]);
            Start { rho, e, p, c, h: eta * dx, dx, velocity, bounds, gamma, solid: shear > 0.0 }
        })
        .collect()
}

/// The smoothing length at density `rho` of a body that started at `rho0` with `h0`.
fn adapted(case: &Case, h0: Real, rho0: Real, rho: Real) -> Real {
    match case.simulation.smoothing_length {
        SmoothingLengthName::Constant => h0,
        SmoothingLengthName::Adaptive => h0 * (rho0 / rho).powf(1.0 / case.simulation.dimension as Real),
    }
}

/// The small hot body whose energy makes a point blast, if the case has one: an evolving ideal
/// gas body of under a hundredth of the bodies' extent holding over a hundred times the others'
/// internal energy.
fn blast(case: &Case, starts: &[Start], counts: &[BodyCount]) -> Option<usize> {
    let measure =
        |k: usize| counts[k].particles as Real * starts[k].dx.powi(case.simulation.dimension as i32);
    let energy = |k: usize| counts[k].mass * starts[k].e;
    let total_measure: Real = (0..starts.len()).map(measure).sum();
    let total_energy: Real = (0..starts.len()).map(energy).sum();
    (0..starts.len()).find(|&k| {
        let rest = total_energy - energy(k);
        !case.bodies[k].boundary
            && starts[k].gamma.is_some()
            && measure(k) < 0.01 * total_measure
            && energy(k) > 100.0 * rest
    })
}

/// The steps of the waves a body drives into a wall or into itself, each with what sets it: a
/// body moving into a wall (its approach speed as the jump), and an ideal gas flowing into a
/// point, an axis or a plane (a radial inflow, Noh's implosion: the shocked gas at rest, heated
/// to e = v^2 / 2 and compressed to the plateau's density, the inflow's speed as the jump).
fn inflows(case: &Case, starts: &[Start], evolving: &dyn Fn(usize) -> bool) -> Vec<(Real, String)> {
    let d = case.simulation.dimension;
    let name = |k: usize| &case.bodies[k].name;
    let mut found = Vec::new();
    for (w, wall) in case.walls.iter().enumerate() {
        let norm = wall.normal.iter().map(|n| n * n).sum::<Real>().sqrt();
        for (k, st) in starts.iter().enumerate().filter(|(k, _)| evolving(*k)) {
            let approach = -st.velocity.iter().zip(&wall.normal).map(|(v, n)| v * n).sum::<Real>() / norm;
            if approach > 0.0 {
                let dt = stable(case, &Flow { h: st.h, c: st.c, jump: approach });
                found.push((dt, format!("the impact of body `{}` on walls[{w}]", name(k))));
            }
        }
    }
    for (k, st) in starts.iter().enumerate().filter(|(k, _)| evolving(*k)) {
        let (Some(gamma), Some(inflow)) = (st.gamma, case.bodies[k].radial_velocity.as_ref()) else {
            continue;
        };
        if inflow.speed >= 0.0 {
            continue;
        }
        let v = -inflow.speed;
        let noh = crate::exact::noh::Noh { dimension: d, gamma, density: st.rho, speed: v };
        let e = st.e + 0.5 * v * v;
        let h = adapted(case, st.h, st.rho, noh.plateau_density());
        let dt = stable(case, &Flow { h, c: (gamma * (gamma - 1.0) * e).sqrt(), jump: v });
        found.push((dt, format!("the implosion of body `{}` (Noh's shocked gas)", name(k))));
    }
    found
}

/// The estimated steps of `case` with the particles `counts` (from [`particles`]).
pub fn steps(case: &Case, counts: &[BodyCount]) -> Steps {
    let s = &case.simulation;
    let d = s.dimension;
    let starts = starts(case);
    let evolving = |k: usize| !case.bodies[k].boundary && counts[k].particles > 0;
    let hot = blast(case, &starts, counts);
    let mut initial_dt = Real::INFINITY;
    let mut dt = Real::INFINITY;
    let mut limit = String::from("the initial sound speed");
    let mut consider = |dt_state: Real, what: &dyn Fn() -> String, dt: &mut Real| {
        if dt_state < *dt {
            *dt = dt_state;
            limit = what();
        }
    };
    for (k, b) in starts.iter().enumerate().filter(|(k, _)| evolving(*k)) {
        let spread = velocity_spread(case, k, b);
        let dt_body = stable(case, &Flow { h: b.h, c: b.c, jump: spread });
        initial_dt = initial_dt.min(dt_body);
        if Some(k) != hot {
            consider(dt_body, &|| format!("the initial state of body `{}`", case.bodies[k].name), &mut dt);
        }
    }
    let name = |k: usize| &case.bodies[k].name;
    // Two bodies that touch, or meet before the end time.
    for a in 0..starts.len() {
        for b in a + 1..starts.len() {
            if !(evolving(a) || evolving(b)) || Some(a) == hot || Some(b) == hot {
                continue;
            }
            let Some((axis, lower)) = contact(case, &starts[a], &starts[b]) else { continue };
            let (l, r) = if lower { (a, b) } else { (b, a) };
            let (left, right) = (&starts[l], &starts[r]);
            let (ul, ur) = (left.velocity[axis], right.velocity[axis]);
            match (left.gamma, right.gamma) {
                (Some(g), Some(g2)) if (g - g2).abs() <= 1e-12 * g => {
                    let problem = RiemannProblem {
                        left: Primitive::new(left.rho, ul, left.p),
                        right: Primitive::new(right.rho, ur, right.p),
                        gamma: g,
                        x0: 0.0,
                    };
                    let Ok(solution) = problem.solve() else { continue };
                    let star = solution.star();
                    for (side, rho_star, u) in [(l, star.density_left, ul), (r, star.density_right, ur)] {
                        if !evolving(side) || !(rho_star > 0.0) {
                            continue;
                        }
                        let st = &starts[side];
                        let jump = if star.pressure > st.p { (u - star.velocity).abs() } else { 0.0 };
                        let flow = Flow {
                            h: adapted(case, st.h, st.rho, rho_star),
                            c: (g * star.pressure / rho_star).sqrt(),
                            jump,
                        };
                        let what = || {
                            let wave = if jump > 0.0 { "shock" } else { "rarefaction" };
                            format!(
                                "the {wave} into body `{}` from body `{}`",
                                name(side),
                                name(l + r - side)
                            )
                        };
                        consider(stable(case, &flow), &what, &mut dt);
                    }
                }
                _ => {
                    let approach = ul - ur;
                    let transverse: Real = (0..d)
                        .filter(|&x| x != axis)
                        .map(|x| (left.velocity[x] - right.velocity[x]).powi(2))
                        .sum::<Real>()
                        .sqrt();
                    let jump = approach.max(0.0) + if left.solid || right.solid { transverse } else { 0.0 };
                    if jump <= 0.0 {
                        continue;
                    }
                    for side in [l, r].into_iter().filter(|&k| evolving(k)) {
                        let st = &starts[side];
                        let what = || format!("the impact of bodies `{}` and `{}`", name(l), name(r));
                        consider(stable(case, &Flow { h: st.h, c: st.c, jump }), &what, &mut dt);
                    }
                }
            }
        }
    }
    for (dt_state, what) in inflows(case, &starts, &evolving) {
        consider(dt_state, &|| what.clone(), &mut dt);
    }
    let times = case.output_times();
    let landed = |dt: Real| -> Real {
        let mut previous = 0.0;
        times
            .iter()
            .map(|&t| {
                let n = ((t - previous) / dt * (1.0 - 1e-9)).ceil().max(1.0);
                previous = t;
                n
            })
            .sum()
    };
    let mut steps = if dt.is_finite() { landed(dt) } else { times.len() as Real };
    // A gas body with a free surface: its edge expands into vacuum, towards the escape speed.
    let mut range = None;
    let free = (0..starts.len())
        .filter(|&k| evolving(k) && Some(k) != hot && free_surface(case, &starts, k))
        .filter_map(|k| {
            let st = &starts[k];
            let escape = 2.0 * st.c / (st.gamma? - 1.0);
            Some((k, stable(case, &Flow { h: st.h, c: st.c, jump: escape })))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((k, dt_free)) = free.filter(|&(_, t)| t < dt) {
        let (lo, hi) = (steps, landed(dt_free));
        range = Some((lo as u64, hi as u64, name(k).clone()));
        steps = (lo * hi).sqrt().round();
    }
    if let Some(k) = hot.and_then(|k| blast_step(case, &starts, counts, k).map(|dt| (k, dt))) {
        let (k, dt_end) = k;
        // dt grows as t^(D / (D + 2)) behind a Sedov shock: the integral of 1 / dt to T is
        // (D + 2) / 2 times T / dt(T).
        let blast_steps = (d as Real + 2.0) / 2.0 * s.end_time / dt_end + times.len() as Real;
        if blast_steps > steps {
            steps = blast_steps;
            dt = dt_end;
            limit = format!("the blast of body `{}` (a Sedov-Taylor shock, at the end time)", name(k));
        }
    }
    if let Some(max) = s.max_steps {
        steps = steps.min(max as Real);
    }
    if let (Some(max), Some(r)) = (s.max_steps, range.as_mut()) {
        (r.0, r.1) = (r.0.min(max), r.1.min(max));
    }
    Steps { steps: steps.min(u64::MAX as Real) as u64, initial_dt, dt, limit, range }
}

/// Whether the box of body `k` (an ideal gas under pressure) has a face that nothing covers: no
/// other body, wall, periodic face or symmetry plane within one kernel support of it.
fn free_surface(case: &Case, starts: &[Start], k: usize) -> bool {
    let st = &starts[k];
    let (Some(_), Some((lo, hi))) = (st.gamma, &st.bounds) else { return false };
    if !(st.p > 0.0) {
        return false;
    }
    let d = case.simulation.dimension;
    let reach = support(case.simulation.kernel) * st.h;
    let periodic = case.domain.periodic.axes();
    let covered = |a: usize, face: Real, outward: Real| {
        if periodic[a].is_some() {
            return true;
        }
        let plane = case.domain.symmetry.iter().any(|p| p.axis.index() == a && (p.at - face).abs() <= reach);
        let wall = case.walls.iter().any(|w| {
            let norm = w.normal.iter().map(|n| n * n).sum::<Real>().sqrt();
            (w.normal[a] / norm).abs() > 0.99 && (w.point[a] - face).abs() <= reach
        });
        let body = starts.iter().enumerate().any(|(j, other)| {
            let Some((olo, ohi)) = &other.bounds else { return false };
            j != k
                && (0..d).all(|x| {
                    if x == a {
                        // The other body reaches past the face, on its outer side.
                        let (near, far) = if outward > 0.0 { (olo[x], ohi[x]) } else { (-ohi[x], -olo[x]) };
                        let f = face * outward;
                        near <= f + reach && far > f
                    } else {
                        olo[x] < hi[x] && lo[x] < ohi[x]
                    }
                })
        });
        plane || wall || body
    };
    (0..d).any(|a| !covered(a, lo[a], -1.0) || !covered(a, hi[a], 1.0))
}

/// The velocity spread of a body's own velocity field over its extent: its angular velocity
/// times its half-diagonal, or its velocity gradient's largest entry times its extent.
fn velocity_spread(case: &Case, k: usize, st: &Start) -> Real {
    let body = &case.bodies[k];
    let Some((lo, hi)) = &st.bounds else { return 0.0 };
    let extent = lo.iter().zip(hi).map(|(a, b)| (b - a) * (b - a)).sum::<Real>().sqrt();
    let rotation = body.angular_velocity.map_or(0.0, |w| w.abs() * extent * 0.5);
    let gradient = body
        .velocity_gradient
        .as_ref()
        .map_or(0.0, |g| g.iter().flatten().fold(0.0, |m: Real, v| m.max(v.abs())) * extent);
    // The spread between neighbours, not across the body: a wave of it reaches a particle only
    // as the field's difference over the support.
    (rotation + gradient) * (st.h / extent.max(st.h))
}

/// Whether bodies `a` and `b` touch (their boxes within one kernel support), or close their gap
/// before the end time: the axis along which they meet, and whether `a` is below `b` on it.
fn contact(case: &Case, a: &Start, b: &Start) -> Option<(usize, bool)> {
    let ((alo, ahi), (blo, bhi)) = (a.bounds.as_ref()?, b.bounds.as_ref()?);
    let reach = support(case.simulation.kernel) * a.h.max(b.h);
    let d = case.simulation.dimension;
    let gap = |x: usize| (blo[x] - ahi[x]).max(alo[x] - bhi[x]);
    let axis = (0..d).max_by(|&x, &y| gap(x).total_cmp(&gap(y)))?;
    let lower = alo[axis] + ahi[axis] <= blo[axis] + bhi[axis];
    let closing =
        if lower { a.velocity[axis] - b.velocity[axis] } else { b.velocity[axis] - a.velocity[axis] };
    let meets = |x: usize| {
        gap(x) <= reach || (x == axis && gap(x) <= reach + closing.max(0.0) * case.simulation.end_time)
    };
    (0..d).all(meets).then_some((axis, lower))
}

/// The stable step at the end time behind the Sedov-Taylor shock of body `k`'s energy in the
/// gas around it.
fn blast_step(case: &Case, starts: &[Start], counts: &[BodyCount], k: usize) -> Option<Real> {
    let d = case.simulation.dimension;
    let gamma = starts[k].gamma?;
    let energy = counts[k].mass * starts[k].e;
    let around: Vec<usize> = (0..starts.len()).filter(|&j| j != k && !case.bodies[j].boundary).collect();
    let rho = around.iter().map(|&j| starts[j].rho).sum::<Real>() / around.len().max(1) as Real;
    let h0 = around.iter().map(|&j| starts[j].h).fold(Real::INFINITY, Real::min);
    let sedov = Sedov::new(Geometry::of_dimension(d)?, gamma, energy, rho).ok()?;
    let speed = sedov.shock_speed(case.simulation.end_time);
    let rho2 = rho * (gamma + 1.0) / (gamma - 1.0);
    let u2 = 2.0 * speed / (gamma + 1.0);
    let p2 = 2.0 * rho * speed * speed / (gamma + 1.0);
    let flow = Flow { h: adapted(case, h0, rho, rho2), c: (gamma * p2 / rho2).sqrt(), jump: u2 };
    Some(stable(case, &flow))
}
