//! The formulations' pair sums on a disordered 2D particle set: the signs checked physically,
//! the form-2 identity, Galilean invariance of the rates, and what each conserves.

use sph_core::eos::{Eos, IdealGas};
use sph_core::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2};
use sph_core::kernel::CubicSpline;
use sph_core::neighbours::NeighbourSearch;
use sph_core::scheme::{gas, Kinematics};
use sph_core::Settings;
use sph_core::{Particles, Real, Vector};

const N: usize = 24;
const DX: Real = 0.1;

fn lcg(seed: &mut u64) -> Real {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as Real / (1u64 << 53) as Real
}

/// An `N x N` lattice jittered by `jitter` dx, all particles active, with densities varying by `contrast`, and
/// velocities and pressures from the given fields.
fn particles(
    contrast: Real,
    jitter: Real,
    velocity: impl Fn(&Vector<2>) -> Vector<2>,
    pressure: impl Fn(&Vector<2>) -> Real,
) -> Particles<2> {
    let mut seed = 7;
    let mut p = Particles::<2>::default();
    for k in 0..N * N {
        let x = Vector::<2>::new(
            ((k % N) as Real + jitter * (lcg(&mut seed) - 0.5)) * DX,
            ((k / N) as Real + jitter * (lcg(&mut seed) - 0.5)) * DX,
        );
        let rho = 1.0 + contrast * lcg(&mut seed);
        p.push(x, velocity(&x), rho * DX * DX, rho, 1.0, 1.3 * DX, 0, 0);
        p.thermo[k].pressure = pressure(&x);
        p.thermo[k].sound_speed = 1.0;
    }
    p.active = N * N;
    p
}

fn rates<F: Discretisation>(p: &Particles<2>) -> (Vec<Kinematics>, Vec<Vector<2>>) {
    let mut search = NeighbourSearch::<2>::new(2.0 * 1.3 * DX, 0.0);
    search.build(&p.position, p.active);
    // The fluid scheme's own pair loops (the default settings add no pair term).
    let materials = vec![Eos::IdealGas(IdealGas { gamma: 1.4 })];
    let mut scheme = gas::build::<2, CubicSpline, F>(materials, &Settings::default(), p.active);
    scheme.rates(p, search.list(), 0.0, &[]);
    let mut a = vec![Vector::<2>::zeros(); p.active];
    scheme.forces(p, search.list(), 0.0, &mut a);
    (scheme.kinematics().to_vec(), a)
}

/// Particles at least two kernel radii from the edge of the set.
fn interior(p: &Particles<2>) -> impl Iterator<Item = usize> + '_ {
    let (lo, hi) = (3.0 * DX, (N as Real - 4.0) * DX);
    (0..p.active).filter(move |&i| p.position[i].iter().all(|&c| c > lo && c < hi))
}

fn each_formulation(mut f: impl FnMut(&str, fn(&Particles<2>) -> (Vec<Kinematics>, Vec<Vector<2>>))) {
    f(Conventional::NAME, rates::<Conventional>);
    f(MovingFrameForm1::NAME, rates::<MovingFrameForm1>);
    f(MovingFrameForm2::NAME, rates::<MovingFrameForm2>);
}

#[test]
fn compression_raises_density_and_expansion_lowers_it() {
    each_formulation(|name, rates| {
        let converging = particles(0.1, 0.3, |x| -x, |_| 1.0);
        let (k, _) = rates(&converging);
        // div v = -2 in 2D: d rho/dt = 2 rho.
        for i in interior(&converging) {
            let rho = converging.thermo[i].density;
            assert!(k[i].density_rate > 0.0, "{name}: compression lowered the density of {i}");
            assert!(
                (k[i].density_rate / (2.0 * rho) - 1.0).abs() < 0.2,
                "{name}: {} vs {}",
                k[i].density_rate,
                2.0 * rho
            );
        }
        let diverging = particles(0.1, 0.3, |x| *x, |_| 1.0);
        let (k, _) = rates(&diverging);
        assert!(interior(&diverging).all(|i| k[i].density_rate < 0.0), "{name}: expansion raised a density");
    });
}

#[test]
fn pressure_pushes_from_high_to_low() {
    each_formulation(|name, rates| {
        // p = 1 + 3 x on an even lattice: the acceleration is -3 / rho along x.
        let p = particles(0.0, 0.0, |_| Vector::<2>::zeros(), |x| 1.0 + 3.0 * x[0]);
        let (_, a) = rates(&p);
        for i in interior(&p) {
            assert!(a[i][0] < 0.0, "{name}: particle {i} accelerates up the pressure gradient");
            assert!((a[i][0] / -3.0 - 1.0).abs() < 0.05, "{name}: a_x = {} for grad p = 3", a[i][0]);
        }
    });
}

#[test]
fn a_uniform_velocity_gives_zero_rates() {
    each_formulation(|name, rates| {
        let p = particles(0.5, 0.3, |_| Vector::<2>::new(3.0, -2.0), |_| 1.0);
        let (k, a) = rates(&p);
        let still = particles(0.5, 0.3, |_| Vector::<2>::zeros(), |_| 1.0);
        let (_, a0) = rates(&still);
        for i in 0..p.active {
            assert!(
                k[i].density_rate.abs() < 1e-12,
                "{name}: density rate {} in uniform motion",
                k[i].density_rate
            );
            assert!((a[i] - a0[i]).norm() < 1e-12, "{name}: uniform motion changed the force on {i}");
        }
    });
}

#[test]
fn form2_is_twice_form1_minus_conventional() {
    let p = particles(
        1.5,
        0.3,
        |x| Vector::<2>::new((3.0 * x[1]).sin(), x[0] * x[0] - 0.5 * x[1]),
        |x| 1.0 + x[0] * x[1],
    );
    let (kc, _) = rates::<Conventional>(&p);
    let (k1, _) = rates::<MovingFrameForm1>(&p);
    let (k2, _) = rates::<MovingFrameForm2>(&p);
    let scale = kc.iter().map(|k| k.density_rate.abs()).fold(0.0, Real::max);
    for i in 0..p.active {
        let identity = 2.0 * k1[i].density_rate - kc[i].density_rate;
        assert!((k2[i].density_rate - identity).abs() < 1e-12 * scale, "particle {i}");
    }
    // And the three really differ where densities vary.
    assert!(kc.iter().zip(&k1).any(|(c, f)| (c.density_rate - f.density_rate).abs() > 1e-3 * scale));
}

fn total_momentum_rate(p: &Particles<2>, a: &[Vector<2>]) -> (Real, Real) {
    let sum: Vector<2> = (0..p.active).map(|i| a[i] * p.mass[i]).sum();
    let scale: Real = (0..p.active).map(|i| (a[i] * p.mass[i]).norm()).sum();
    (sum.norm(), scale)
}

#[test]
fn conventional_and_moving_frame_stress_parts_conserve_momentum_the_extra_term_does_not() {
    let velocity = |x: &Vector<2>| Vector::<2>::new((5.0 * x[1]).sin(), (4.0 * x[0]).cos());
    let pressure = |x: &Vector<2>| 1.0 + x[0] * x[1];
    // Pressure only (no relative velocity): all three are pairwise antisymmetric.
    let still = particles(1.5, 0.3, |_| Vector::<2>::zeros(), pressure);
    each_formulation(|name, rates| {
        let (_, a) = rates(&still);
        let (sum, scale) = total_momentum_rate(&still, &a);
        assert!(sum < 1e-13 * scale, "{name}: stress part leaks momentum {sum:e} of {scale:e}");
    });
    // With relative motion and varying density, the moving-frame term leaks, conventional not.
    let moving = particles(1.5, 0.3, velocity, pressure);
    let (_, a) = rates::<Conventional>(&moving);
    let (sum, scale) = total_momentum_rate(&moving, &a);
    assert!(sum < 1e-13 * scale, "conventional leaks momentum {sum:e}");
    for (name, a) in
        [("form 1", rates::<MovingFrameForm1>(&moving).1), ("form 2", rates::<MovingFrameForm2>(&moving).1)]
    {
        let (sum, scale) = total_momentum_rate(&moving, &a);
        println!("{name}: momentum rate {sum:.3e} of {scale:.3e}");
        assert!(sum > 1e-8 * scale, "{name}: the moving-frame term should not conserve momentum here");
    }
    // Equal densities: the extra term is antisymmetric again.
    let uniform = particles(0.0, 0.3, velocity, pressure);
    for (name, a) in
        [("form 1", rates::<MovingFrameForm1>(&uniform).1), ("form 2", rates::<MovingFrameForm2>(&uniform).1)]
    {
        let (sum, scale) = total_momentum_rate(&uniform, &a);
        assert!(sum < 1e-13 * scale, "{name}: leaks momentum {sum:e} at uniform density");
    }
}

#[test]
fn the_moving_frame_term_damps_approach_and_amplifies_separation() {
    // Two particles, j at rest, i moving towards (then away from) j: the extra term's
    // acceleration on i opposes (then follows) its motion. Zero pressure isolates the term.
    for (vx, damps) in [(-1.0, true), (1.0, false)] {
        let mut p = Particles::<2>::default();
        p.push(Vector::<2>::new(0.1, 0.0), Vector::<2>::new(vx, 0.0), 0.01, 1.0, 0.0, 0.1, 0, 0);
        p.push(Vector::<2>::new(0.0, 0.0), Vector::<2>::zeros(), 0.01, 1.0, 0.0, 0.1, 0, 0);
        p.active = 2;
        let (_, a) = rates::<MovingFrameForm1>(&p);
        let (_, a_conventional) = rates::<Conventional>(&p);
        assert_eq!(a_conventional[0], Vector::<2>::zeros());
        assert_eq!(a[0][0] * vx < 0.0, damps, "v = {vx}: a = {}", a[0][0]);
    }
}
