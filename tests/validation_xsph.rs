//! The XSPH drift velocity correction (Monaghan 1989, `simulation.xsph`): it conserves
//! momentum pair by pair, leaves a uniform flow exactly as it is, pulls a particle's drift toward
//! its neighbours' velocity, is linear in its coefficient, and on Sod's tube is a term the run
//! really uses, with the errors it is known for.

use sph_core::kernel::CubicSpline;
use sph_core::neighbours::NeighbourSearch;
use sph_core::pair::{self, Continuum, Input};
use sph_core::terms::Xsph;
use sph_core::{Particles, Real, Vector};

mod common;

const DX: Real = 0.05;
const N: usize = 20;

/// A 2D lattice of N x N particles with densities varying around 1 and velocities `v(x)`.
fn lattice(v: impl Fn(Vector<2>) -> Vector<2>) -> Particles<2> {
    let mut p = Particles::<2>::default();
    for k in 0..N * N {
        let x = Vector::<2>::new((k % N) as Real * DX, (k / N) as Real * DX);
        let rho = 1.0 + 0.1 * (3.0 * x[0] - 2.0 * x[1]).sin();
        p.push(x, v(x), DX * DX * rho, rho, 1.0, 1.3 * DX, 0, 0);
    }
    p.active = N * N;
    p
}

/// The drift corrections of every particle with coefficient `eps`.
fn drift(p: &Particles<2>, eps: Real) -> Vec<Vector<2>> {
    let mut search = NeighbourSearch::<2>::new(2.0 * 1.3 * DX, 0.0);
    search.build(&p.position, p.active);
    let mut out = vec![Vector::<2>::zeros(); p.active];
    pair::drift::<2, CubicSpline, _, _>(
        &Input::of(p, 0.0),
        search.list(),
        &Continuum,
        &Xsph { epsilon: eps },
        &mut out,
    );
    out
}

#[test]
fn it_conserves_momentum_and_leaves_a_uniform_flow_alone() {
    let swirl =
        |x: Vector<2>| Vector::<2>::new((7.0 * x[0] + 3.0 * x[1]).sin(), (5.0 * x[0] - 2.0 * x[1]).cos());
    let p = lattice(swirl);
    let dv = drift(&p, 0.5);
    // The pair weight m_i m_j / rho_ij is symmetric: sum_i m_i dv_i vanishes to round-off.
    let sum: Vector<2> = (0..N * N).map(|i| dv[i] * p.mass[i]).sum();
    let scale: Real = (0..N * N).map(|i| dv[i].norm() * p.mass[i]).sum();
    assert!(scale > 0.0 && sum.norm() < 1e-14 * scale, "{sum:?} of {scale:e}");
    // Linear in eps, and no correction at eps = 0.
    let twice = drift(&p, 1.0);
    assert!((0..N * N).all(|i| (twice[i] - dv[i] * 2.0).norm() <= 1e-14 * dv[i].norm().max(1e-300)));
    assert!(drift(&p, 0.0).iter().all(|d| *d == Vector::<2>::zeros()));
    // A uniform velocity has v_ij = 0 for every pair: exactly no correction (Galilean invariance).
    let uniform = lattice(|_| Vector::<2>::new(5.0, -3.0));
    assert!(drift(&uniform, 0.5).iter().all(|d| *d == Vector::<2>::zeros()));
}

#[test]
fn a_particle_drifts_toward_its_neighbours_velocity() {
    // One particle moves through still neighbours: its drift slows, by less than eps times its
    // speed (the weights sum to the Shepard sum without the particle's own share, below 1); its
    // neighbours drift along with it.
    let centre = N / 2 * N + N / 2;
    let c = Vector::<2>::new((N / 2) as Real * DX, (N / 2) as Real * DX);
    let p =
        lattice(|x| if (x - c).norm() < 1e-9 { Vector::<2>::new(1.0, 0.0) } else { Vector::<2>::zeros() });
    assert_eq!(p.velocity[centre], Vector::<2>::new(1.0, 0.0));
    let dv = drift(&p, 0.5);
    assert!(dv[centre][0] < 0.0 && dv[centre][0] > -0.5, "{:?}", dv[centre]);
    assert!(dv[centre][1].abs() < 1e-15);
    for j in [centre - 1, centre + 1, centre - N, centre + N] {
        assert!(dv[j][0] > 0.0, "neighbour {j}: {:?}", dv[j]);
    }
}

#[test]
fn the_case_key_is_checked() {
    let error =
        sph_core::case::Case::from_toml_str(&common::sod_text(), &["simulation.xsph=1.5".to_string()])
            .expect_err("eps above 1");
    assert!(error.to_string().contains("simulation.xsph"), "{error}");
}

/// Sod's tube with XSPH `eps`: the L1 errors of density, velocity and pressure over 0.1 < x <
/// 0.9, and the momentum at the end.
fn sod(eps: Real) -> ([Real; 3], Real) {
    let run =
        common::run_sod("conventional", 100, 0.125, &[&format!("simulation.xsph={eps}")]).expect("stable");
    (run.l1, run.momentum)
}

/// Measured (100 particles, t = 0.2, eps = 0.5): L1 (rho, u, p) from (2.07e-2, 6.16e-2,
/// 3.35e-2) to (1.74e-2, 5.88e-2, 2.71e-2), ratios 0.84, 0.95 and 0.81: the smoothed drift
/// orders the particles behind the shock and at the contact. The bound is the measured
/// direction with the smallest margin (velocity, 5%): no L1 error grows. The momentum, which
/// the walls change, moves by a relative 1.4e-8 (the walls meet particles a little elsewhere):
/// the correction itself carries none.
#[test]
fn on_sod_it_is_a_term_the_run_uses() {
    let (l1_off, momentum_off) = sod(0.0);
    let (l1_on, momentum_on) = sod(0.5);
    println!("L1 (rho, u, p) {l1_off:.4?} -> {l1_on:.4?}; momentum {momentum_off:e} -> {momentum_on:e}");
    assert!((0..3).all(|k| l1_on[k] < l1_off[k]), "{l1_off:?} -> {l1_on:?}");
    assert!(((momentum_on - momentum_off) / momentum_off).abs() < 1e-6, "{momentum_off} -> {momentum_on}");
}
