//! Periodic domains (`[domain.periodic]`): a sound wave that crosses the faces many times keeps
//! the speed and amplitude of linear acoustics, in 1D and along the diagonal of a 2D box (through
//! both pairs of faces and the corners); the same wave carried by a uniform flow is the wave at
//! rest, moved with the flow (Galilean invariance through the wrap); mass, momentum and energy are
//! conserved; a uniform flow stays uniform in every formulation, gas and solid; elastic waves in
//! a periodic solid keep the longitudinal and the shear speed; and bad boxes are refused.
//!
//! The waves are run with `h = 2 dx`. At the default `h = 1.3 dx` the cubic spline's sums over a
//! lattice are off by about 2% (the continuity and momentum rates of a long wave come out 2.2%
//! too large in 1D), and a sound wave runs 2.3% slow in 1D and 5% fast in 2D, the same in an
//! open tube's interior as through the faces: a property of the kernel on a lattice, not of the
//! boundary, which these tests are about. At `h = 2 dx` the sums converge and what is left is the
//! kernel's smoothing of the wave, of relative order `(k h)^2 / 6` (the cubic spline's variance
//! is `h^2 / 3`), the speed bound below.

use sph_core::case::{Case, Shape};
use sph_core::particle_table::ParticleTable;
use sph_core::scene::{self, Initial, Solver};
use sph_core::Real;

use std::f64::consts::PI;

const GAMMA: Real = 1.4;

/// The text of a case filling the periodic box `[0, 1]^D` at `n` particles a side with one body
/// of `material` (a TOML inline table's contents) at `density` and `extra` body keys.
fn box_text(dimension: usize, n: usize, material: &str, body: &str) -> String {
    let zero = vec!["0.0"; dimension].join(", ");
    let one = vec!["1.0"; dimension].join(", ");
    let axes: String = ["x", "y", "z"][..dimension].iter().map(|a| format!("{a} = [0.0, 1.0]\n")).collect();
    format!(
        r#"
[simulation]
dimension = {dimension}
spacing = {dx}
smoothing_length_factor = 2.0
end_time = 1.0
courant = 0.5

[viscosity]
model = "none"

[[materials]]
name = "m"
{material}

[[bodies]]
name = "b"
material = "m"
shape = {{ type = "box", min = [{zero}], max = [{one}] }}
{body}

[domain.periodic]
{axes}"#,
        dx = 1.0 / n as Real,
    )
}

/// An ideal gas (gamma 1.4) at rho = 1, p = 1 filling the periodic unit box.
fn gas_box(dimension: usize, n: usize, overrides: &[&str]) -> Case {
    let text = box_text(
        dimension,
        n,
        &format!("eos = {{ type = \"ideal-gas\", gamma = {GAMMA} }}"),
        "density = 1.0\npressure = 1.0",
    );
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Case::from_toml_str(&text, &overrides).expect("a valid periodic case")
}

/// Steel (the block case's: rho 7.8, K 1.75, G 0.8077 Mbar), elastic, in the periodic unit box.
fn steel_box(n: usize, formulation: &str) -> Case {
    let text = box_text(
        2,
        n,
        "eos = { type = \"linear\", bulk_modulus = 1.75, reference_density = 7.8 }\n\
         strength = { type = \"elastic\", shear_modulus = 0.8076923076923077 }",
        "density = 7.8",
    );
    Case::from_toml_str(&text, &[format!("simulation.formulation={formulation}")]).expect("valid")
}

/// A plane wave on the lattice of `case`: each particle stays on its site, with density
/// `rho0 (1 + A s)` (its mass too, so that its volume `m / rho` stays the lattice's), velocity
/// `flow + speed A s e`, `s = sin(k . x)`, and `pressure(s)` where given (a gas's; a solid's comes
/// from its density); `deviatoric(s)` is each particle's initial deviatoric stress (solids).
struct Wave<'a> {
    k: [Real; 2],
    amplitude: Real,
    /// The density's relative amplitude (zero for a shear wave).
    compression: Real,
    speed: Real,
    e: [Real; 2],
    flow: &'a [Real],
    pressure: Option<&'a dyn Fn(Real) -> Real>,
    deviatoric: Option<&'a dyn Fn(Real) -> [[Real; 3]; 3]>,
}

impl Wave<'_> {
    fn start(&self, case: &Case) -> Box<dyn Solver> {
        let d = case.simulation.dimension;
        let lattice = scene::build(case).expect("build").state();
        let x = lattice.position().to_vec();
        let n = x.len() / d;
        let rho0 = lattice.density()[0];
        let volume = lattice.mass()[0] / rho0;
        let s: Vec<Real> =
            (0..n).map(|i| (0..d).map(|a| self.k[a] * x[i * d + a]).sum::<Real>().sin()).collect();
        let rho: Vec<Real> = s.iter().map(|s| rho0 * (1.0 + self.compression * s)).collect();
        let table = ParticleTable {
            source: "the wave".into(),
            dimension: d,
            position: x,
            velocity: Some(
                (0..n)
                    .flat_map(|i| (0..d).map(move |a| (a, i)))
                    .map(|(a, i)| self.flow[a] + self.speed * self.amplitude * s[i] * self.e[a])
                    .collect(),
            ),
            mass: Some(rho.iter().map(|r| r * volume).collect()),
            density: Some(rho),
            pressure: self.pressure.map(|p| s.iter().map(|&s| p(s)).collect()),
            ..ParticleTable::default()
        };
        let mut case = case.clone();
        case.bodies[0].shape = Shape::Arrays {};
        case.inputs.tables.insert(0, std::sync::Arc::new(table));
        let initial = Initial {
            deviatoric_stress: self
                .deviatoric
                .map(|f| s.iter().flat_map(|&s| f(s).into_iter().flatten()).collect()),
            ..Initial::default()
        };
        scene::build_with(&case, &initial).expect("build the wave")
    }

    /// The wave's amplitude and phase in the velocity along `e` (less the flow): the
    /// projection on `sin` and `cos` of `k . x` as `(R, delta)` with `u = R sin(k . x + delta)`,
    /// and the largest residual `|u_i - R sin(k . x_i + delta)|` over `R`.
    fn fit(&self, solver: &dyn Solver) -> (Real, Real, Real) {
        let state = solver.state();
        let d = state.dimension;
        let (x, v) = (state.position(), state.velocity());
        let n = state.active;
        let phase = |i: usize| (0..d).map(|q| self.k[q] * x[i * d + q]).sum::<Real>();
        let u = |i: usize| (0..d).map(|q| (v[i * d + q] - self.flow[q]) * self.e[q]).sum::<Real>();
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..n {
            a += u(i) * phase(i).sin();
            b += u(i) * phase(i).cos();
        }
        let (a, b) = (2.0 * a / n as Real, 2.0 * b / n as Real);
        let (r, delta) = ((a * a + b * b).sqrt(), b.atan2(a));
        let residual = (0..n).map(|i| (u(i) - r * (phase(i) + delta).sin()).abs()).fold(0.0, Real::max);
        (r, delta, residual / r)
    }

    /// Runs the wave for `wavelengths` of its travel (a quarter past a whole number, so that
    /// the expected field differs from the start) and measures: the speed's relative error
    /// (from the phase, which moves by `-|k| (speed + flow . k/|k|) t`), the amplitude over the
    /// initial one, the largest residual from a sine over the amplitude, and the solver.
    fn run(&self, case: &Case, wavelengths: Real) -> (Real, Real, Real, Box<dyn Solver>) {
        let d = case.simulation.dimension;
        let norm = (self.k[0] * self.k[0] + self.k[1] * self.k[1]).sqrt();
        let mut solver = self.start(case);
        let (r0, delta0, _) = self.fit(solver.as_ref());
        let t = wavelengths * 2.0 * PI / (norm * self.speed);
        solver.advance_to(t).expect("stable");
        let (r, delta, residual) = self.fit(solver.as_ref());
        let carried: Real = (0..d).map(|a| self.k[a] * self.flow[a] * t).sum();
        let expected = norm * self.speed * t + carried;
        let remainder = (delta0 - delta - expected).rem_euclid(2.0 * PI);
        let remainder = if remainder > PI { remainder - 2.0 * PI } else { remainder };
        let speed = (expected + remainder - carried) / (norm * t);
        (speed / self.speed - 1.0, r / r0, residual, solver)
    }
}

/// A gas's sound wave of relative amplitude `a` along `k` (isentropic: `pressure(s)` is
/// `1 + gamma a s`), carried by `flow`.
fn sound<'a>(k: [Real; 2], a: Real, flow: &'a [Real], pressure: &'a dyn Fn(Real) -> Real) -> Wave<'a> {
    let norm = (k[0] * k[0] + k[1] * k[1]).sqrt();
    Wave {
        k,
        amplitude: a,
        compression: a,
        speed: GAMMA.sqrt(),
        e: [k[0] / norm, k[1] / norm],
        flow,
        pressure: Some(pressure),
        deviatoric: None,
    }
}

fn isentropic(s: Real) -> Real {
    1.0 + GAMMA * 1e-3 * s
}

fn isentropic_small(s: Real) -> Real {
    1.0 + GAMMA * 1e-4 * s
}

/// How far a simple wave of relative amplitude `a` has steepened after `wavelengths` of travel:
/// `x / x_s`, `x_s = 1 / (k a (gamma + 1) / 2)` the distance at which it would shock. Its
/// second harmonic has grown to half of this (Fubini's solution, to first order).
fn steepening(a: Real, wavelengths: Real) -> Real {
    2.0 * PI * wavelengths * a * (GAMMA + 1.0) / 2.0
}

/// The cubic spline's smoothing error of a wave of wave number `k`, `(k h)^2 / 6`.
fn smoothing_error(k: Real, h: Real) -> Real {
    (k * h).powi(2) / 6.0
}

/// 1D, 200 particles, a wavelength the box, A = 1e-4: after 5.25 wavelengths of travel (five
/// crossings of the faces) the wave's speed is within the kernel's smoothing error
/// `(k h)^2 / 6 = 6.6e-4` of `c = sqrt(gamma p / rho)` and its amplitude within 1% (inviscid:
/// the leapfrog does not dissipate, and steepening passes (x / 2 x_s)^2 = 4e-6 of the
/// fundamental to its harmonics); no particle, at the faces or inside, is off the sine by more
/// than the steepening x / x_s = 4e-3 of the amplitude (twice the second harmonic it makes). An
/// open tube's ends accelerate 10^4 times faster than the wave: a face that lost its neighbours
/// would show at once.
#[test]
fn a_sound_wave_crosses_the_faces_at_the_speed_of_sound_in_1d() {
    let case = gas_box(1, 200, &[]);
    let (k, h) = (2.0 * PI, 2.0 / 200.0);
    let (speed, amplitude, residual, _) = sound([k, 0.0], 1e-4, &[0.0], &isentropic_small).run(&case, 5.25);
    eprintln!("1D: speed error {speed:e}, amplitude {amplitude}, largest residual {residual:e}");
    assert!(speed.abs() < smoothing_error(k, h), "speed error {speed:e}");
    assert!((amplitude - 1.0).abs() < 0.01, "amplitude ratio {amplitude}");
    assert!(residual < steepening(1e-4, 5.25), "largest residual {residual:e} of the amplitude");
}

/// 2D, 64 x 64 particles, the wave along the diagonal (k = 2 pi (1, 1): it crosses both pairs of
/// faces and passes the corners) for 3.25 wavelengths: speed within `(k h)^2 / 6 = 1.3%`,
/// amplitude within 5% (the lattice is not isotropic: a diagonal wave's sums are the kernel's
/// over a lattice sqrt(2) coarser along the wave, whose smoothing error, 2.5%, bounds what it
/// may lose to dispersion; twice that); at A = 1e-3 no particle is off the sine by more than the
/// steepening x / x_s = 2.5% of the amplitude.
#[test]
fn a_diagonal_sound_wave_crosses_both_faces_and_the_corners_in_2d() {
    let case = gas_box(2, 64, &[]);
    let (k, h) = (2.0 * PI * 2.0_f64.sqrt(), 2.0 / 64.0);
    let (speed, amplitude, residual, _) =
        sound([2.0 * PI, 2.0 * PI], 1e-3, &[0.0, 0.0], &isentropic).run(&case, 3.25);
    eprintln!("2D diagonal: speed error {speed:e}, amplitude {amplitude}, largest residual {residual:e}");
    assert!(speed.abs() < smoothing_error(k, h), "speed error {speed:e}");
    assert!((amplitude - 1.0).abs() < 0.05, "amplitude ratio {amplitude}");
    assert!(residual < steepening(1e-3, 3.25), "largest residual {residual:e} of the amplitude");
}

/// The diagonal wave carried by a uniform flow U = (0.8, -0.5) c through the faces, against the
/// wave at rest: each particle's density and velocity less U are the resting run's, to round-off
/// (the stable step depends on relative speeds only, so both take the same steps; what differs
/// is the rounding of positions a flow has carried across the box and wrapped, ~1e-16 of the
/// box per step over ~150 steps, which moves the field by its gradient, ~k A: bound 1e-9 of the
/// wave's amplitude).
#[test]
fn a_wave_carried_by_a_uniform_flow_is_the_wave_at_rest_moved_with_it() {
    let case = gas_box(2, 32, &[]);
    let c = GAMMA.sqrt();
    let flow = [0.8 * c, -0.5 * c];
    let (_, _, _, rest) = sound([2.0 * PI, 2.0 * PI], 1e-3, &[0.0, 0.0], &isentropic).run(&case, 2.25);
    let (_, _, _, moving) = sound([2.0 * PI, 2.0 * PI], 1e-3, &flow, &isentropic).run(&case, 2.25);
    assert_eq!(rest.steps(), moving.steps());
    let (a, b) = (rest.state(), moving.state());
    let (mut density, mut velocity): (Real, Real) = (0.0, 0.0);
    for i in 0..a.active {
        density = density.max((a.density()[i] - b.density()[i]).abs());
        for (q, u) in flow.iter().enumerate() {
            velocity = velocity.max((a.velocity()[2 * i + q] - (b.velocity()[2 * i + q] - u)).abs());
        }
    }
    eprintln!("Galilean: largest density difference {density:e}, velocity {velocity:e}");
    // The flow has carried every particle across the box (0.8 c t = 1.3 periods along x).
    assert!(flow[0] * moving.time() > 1.0);
    assert!(density < 1e-9 * 1e-3, "density {density:e}");
    assert!(velocity < 1e-9 * 1e-3 * c, "velocity {velocity:e}");
}

/// Mass, momentum and total energy of the 2D diagonal wave (64 steps a wavelength, 2 time
/// units): mass exactly (it does not change); momentum to round-off (every pair force is
/// antisymmetric, and a periodic box has no boundary to push on: bound 1e-12 of the momentum
/// scale sum m |v|). The total energy is not conserved to round-off by the time integration: a
/// travelling wave gains energy at a rate proportional to the step (about 0.2 of its kinetic
/// energy per unit time at courant 0.5 in 1D, with either energy equation; a standing wave in a
/// closed tube does not, its pressure and divergence being in quadrature), which is the
/// integrator's, not the faces'. What the faces could add, a flux of energy through them, would
/// not scale with the step: so the drift at courant 0.4 is twice that at 0.2, within 10%
/// (a first-order drift plus the leapfrog's second-order oscillation).
#[test]
fn mass_momentum_and_energy_are_conserved_in_a_periodic_box() {
    let drift = |courant: &str| {
        let case =
            gas_box(2, 32, &["simulation.energy=\"symmetric\"", &format!("simulation.courant={courant}")]);
        let wave = sound([2.0 * PI, 2.0 * PI], 1e-3, &[0.0, 0.0], &isentropic);
        let mut solver = wave.start(&case);
        let d0 = solver.diagnostics();
        let st = solver.state();
        let scale: Real = (0..st.active)
            .map(|i| st.mass()[i] * (st.velocity()[2 * i].powi(2) + st.velocity()[2 * i + 1].powi(2)).sqrt())
            .sum();
        solver.advance_to(2.0).expect("stable");
        let d1 = solver.diagnostics();
        let momentum = (0..2).map(|q| (d1.momentum[q] - d0.momentum[q]).abs()).fold(0.0, Real::max);
        let energy = (d1.total_energy() - d0.total_energy()) / d0.kinetic_energy;
        eprintln!(
            "courant {courant}, {} steps: mass {:e}, momentum {momentum:e} of {scale:e}, energy {energy:e} of the initial kinetic",
            solver.steps(),
            d1.mass - d0.mass,
        );
        assert_eq!(d1.mass, d0.mass);
        assert!(momentum < 1e-12 * scale, "momentum drift {momentum:e}");
        energy
    };
    let (coarse, fine) = (drift("0.4"), drift("0.2"));
    assert!((coarse / fine - 2.0).abs() < 0.2, "energy drift {coarse:e} at courant 0.4, {fine:e} at 0.2");
}

/// `cases/periodic_flow.toml`: a uniform flow through a box periodic along x and y, each particle
/// wrapped twice along x; in every formulation (gas) and in a solid, density and velocity stay
/// uniform to round-off (a periodic lattice in uniform motion has v_ij = 0 exactly and forces
/// that cancel pair by pair to the rounding of x_ij, ~1e-16: bound 1e-12) and the lattice moves
/// as one (every particle at its start plus U t, to 1e-9 of the box).
#[test]
fn a_uniform_flow_stays_uniform_through_the_wrap_in_every_formulation() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/periodic_flow.toml"))
        .expect("cases/periodic_flow.toml");
    let solid = [
        "materials.0.eos={ type = \"linear\", bulk_modulus = 1.75, reference_density = 1.0 }",
        "materials.0.strength={ type = \"elastic\", shear_modulus = 0.8 }",
        "simulation.end_time=2.5",
    ];
    let runs: [(&str, &[&str]); 5] = [
        ("conventional", &[]),
        ("moving-frame-form1", &[]),
        ("moving-frame-form2", &[]),
        ("conventional", &solid),
        ("moving-frame-form2", &solid),
    ];
    for (formulation, extra) in runs {
        let mut o = vec![format!("simulation.formulation={formulation}")];
        o.extend(extra.iter().map(|s| s.to_string()));
        let mut case = Case::from_toml_str(&text, &o).expect("valid");
        if !extra.is_empty() {
            case.bodies[0].pressure = None; // a linear solid's pressure comes from its density
        }
        let mut solver = scene::build(&case).expect("build");
        let x0 = solver.state().position().to_vec();
        let t = case.simulation.end_time;
        solver.advance_to(t).expect("stable");
        let st = solver.state();
        let u = [0.5, 0.25];
        let rho = st.density().iter().map(|r| (r - 1.0).abs()).fold(0.0, Real::max);
        let v = (0..2 * st.active).map(|k| (st.velocity()[k] - u[k % 2]).abs()).fold(0.0, Real::max);
        let x = (0..2 * st.active)
            .map(|k| {
                let d = st.position()[k] - (x0[k] + u[k % 2] * t);
                (d - d.round()).abs()
            })
            .fold(0.0, Real::max);
        let inside = st.position().iter().all(|&p| (0.0..1.0).contains(&p));
        eprintln!(
            "{formulation} {extra:?}: {} steps, density {rho:e}, velocity {v:e}, position {x:e}",
            solver.steps()
        );
        assert!(inside, "{formulation}: positions wrapped into the box");
        assert!(rho < 1e-12 && v < 1e-12, "{formulation} {extra:?}: density {rho:e}, velocity {v:e}");
        assert!(x < 1e-9, "{formulation} {extra:?}: position {x:e}");
    }
}

/// Elastic waves in a periodic steel plate (2D plane strain, 50 x 50 particles) along x for 2.25
/// wavelengths, in the conventional and moving-frame form 2 solid schemes: a longitudinal wave at
/// `c_L = sqrt((K + 4G/3) / rho)` (uniaxial strain: `S_xx = -4/3 G A s`, `S_yy = S_zz = 2/3 G A
/// s`) and a shear wave at `c_S = sqrt(G / rho)` (`S_xy = -G A s`, the shear stress through the
/// faces). The speed is the kernel's: an SPH gradient of a plane wave is the kernel's Fourier
/// transform times the exact one, which for the cubic spline (the B-spline M4 of knot spacing h)
/// is `sinc(k h / 2)^4`, so the wave runs `1 - sinc(k h / 2)^4 = 1.05%` slow; measured within
/// 1e-3 of that (the lattice sums at h = 2 dx differ from the kernel's integrals by a few 1e-4,
/// the 1D gas wave's error, and the leapfrog adds (omega dt)^2 / 24 < 1e-4). Amplitude within 2%
/// (elastic, no viscosity).
#[test]
fn elastic_waves_in_a_periodic_solid_keep_their_speeds() {
    let (rho, k_bulk, g) = (7.8, 1.75, 0.8076923076923077);
    let a: Real = 1e-4;
    let c_l = ((k_bulk + 4.0 * g / 3.0) / rho as Real).sqrt();
    let c_s = (g / rho as Real).sqrt();
    let longitudinal = move |s: Real| {
        let (xx, yy) = (-4.0 / 3.0 * g * a * s, 2.0 / 3.0 * g * a * s);
        [[xx, 0.0, 0.0], [0.0, yy, 0.0], [0.0, 0.0, yy]]
    };
    let shear = move |s: Real| {
        let xy = -g * a * s;
        [[0.0, xy, 0.0], [xy, 0.0, 0.0], [0.0, 0.0, 0.0]]
    };
    let (k, h) = (2.0 * PI, 2.0 / 50.0);
    for formulation in ["conventional", "moving-frame-form2"] {
        let case = steel_box(50, formulation);
        for (name, speed, compression, e, deviatoric) in [
            ("longitudinal", c_l, a, [1.0, 0.0], &longitudinal as &dyn Fn(Real) -> [[Real; 3]; 3]),
            ("shear", c_s, 0.0, [0.0, 1.0], &shear),
        ] {
            let wave = Wave {
                k: [k, 0.0],
                amplitude: a,
                compression,
                speed,
                e,
                flow: &[0.0, 0.0],
                pressure: None,
                deviatoric: Some(deviatoric),
            };
            let (error, amplitude, residual, solver) = wave.run(&case, 2.25);
            eprintln!(
                "{formulation} {name}: speed error {error:e}, amplitude {amplitude}, residual {residual:e}, {} steps",
                solver.steps()
            );
            let x = 0.5 * k * h;
            let predicted = (x.sin() / x).powi(4) - 1.0;
            assert!(
                (error - predicted).abs() < 1e-3,
                "{formulation} {name}: speed error {error:e}, predicted {predicted:e}"
            );
            assert!((amplitude - 1.0).abs() < 0.02, "{formulation} {name}: amplitude {amplitude}");
        }
    }
}

/// Bad boxes are refused with the key to change: a period that is not a whole number of
/// spacings, a body outside the box, an axis the case does not have, faces out of order, a
/// period within twice the search radius, and the total-Lagrangian formulation.
#[test]
fn bad_periodic_boxes_are_refused_naming_the_key() {
    let build = |o: &[&str]| {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/periodic_flow.toml"))
            .expect("case");
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        Case::from_toml_str(&text, &o).and_then(|c| scene::build(&c).map(|_| ()))
    };
    let refused = |o: &[&str], key: &str, says: &str| {
        let e = build(o).expect_err("refused");
        assert_eq!(e.key.as_deref(), Some(key), "{o:?}: {e}");
        assert!(e.message.contains(says), "{o:?}: {e}");
    };
    assert!(build(&[]).is_ok());
    refused(&["simulation.spacing=0.03"], "domain.periodic.x", "does not tile");
    refused(&["domain.periodic.y=[0.0, 0.9]"], "domain.periodic.y", "outside the periodic box");
    refused(&["domain.periodic.z=[0.0, 1.0]"], "domain.periodic.z", "axis");
    refused(&["domain.periodic.x=[1.0, 0.0]"], "domain.periodic.x", "min < max");
    refused(
        &["simulation.spacing=0.125", "simulation.smoothing_length_factor=2.0"],
        "domain.periodic.x",
        "twice the neighbour search radius",
    );
    refused(
        &[
            "simulation.formulation=\"total-lagrangian\"",
            "materials.0.strength={ type = \"elastic\", shear_modulus = 0.8 }",
        ],
        "domain.periodic",
        "total-Lagrangian",
    );
    // A box larger than the bodies, with no body at one face, is vacuum across it: allowed.
    assert!(build(&["domain.periodic.y=[0.0, 1.5]"]).is_ok());
}

/// A periodic run continued from its restart state repeats the uninterrupted one bit for bit
/// (the restart carries the wrapped positions; the box comes from the case), on a jittered
/// lattice whose particles cross the faces.
#[test]
fn a_periodic_run_restarts_bit_for_bit() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/periodic_flow.toml"))
        .expect("case");
    let case =
        Case::from_toml_str(&text, &["bodies.0.jitter=0.1".into(), "bodies.0.seed=3".into()]).expect("valid");
    let mut whole = scene::build(&case).expect("build");
    whole.advance_to(0.5).expect("stable");
    let mut resumed = scene::resume(&case, &whole.restart()).expect("resume");
    whole.advance_to(1.5).expect("stable");
    resumed.advance_to(1.5).expect("stable");
    let (a, b) = (whole.state(), resumed.state());
    assert_eq!(whole.steps(), resumed.steps());
    assert!(a.position() == b.position() && a.velocity() == b.velocity() && a.density() == b.density());
    let moved = a.density().iter().map(|r| (r - 1.0).abs()).fold(0.0, Real::max);
    assert!(moved > 1e-6, "the jittered lattice evolves: {moved:e}");
}
