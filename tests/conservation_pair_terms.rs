//! Semi-discrete energy conservation of each pairwise force and its energy term: the heat a
//! term puts into the particles is the work its force takes out of their motion,
//! `sum_i m_i de_i/dt = -sum_i m_i v_i . a_i`, to round-off, for
//!
//! - the symmetric energy equation `1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) v_ij . gW` with the
//!   conventional momentum equation (`rates::kinematics` and `rates::accelerations`);
//! - Monaghan's viscous heating `1/2 sum_j m_j Pi_ij v_ij . gW` with its force
//!   `-sum_j m_j Pi_ij gW`, in the gas loops (every formulation) and the solid ones
//!   (`rates::solid_kinematics`, `rates::solid_accelerations`);
//! - the hourglass viscosity's heating (`rates::hourglass_heating`) with its force.
//!
//! Each identity follows from the pair's weight being symmetric and `gW` antisymmetric, with the
//! factor 1/2 of the energy terms splitting each pair's work between its two particles. So these
//! pin the factor 1/2 (doubling a heating doubles the left side) and the pairing of every energy
//! term with its force, with no time stepping in between. The scenes are 2D, jittered, with
//! random densities and masses, in compression with shear, all particles evolving (every pair is
//! seen from both sides).

use sph_core::contact::ContactPairs;
use sph_core::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2};
use sph_core::hourglass::Hourglass;
use sph_core::kernel::CubicSpline;
use sph_core::neighbours::{NeighbourList, NeighbourSearch};
use sph_core::rates::{
    accelerations, hourglass_heating, kinematics, solid_accelerations, solid_kinematics, Kinematics,
};
use sph_core::viscosity::Monaghan;
use sph_core::{Matrix, Particles, Real, Vector};

const N: usize = 16;
const DX: Real = 0.1;

fn lcg(seed: &mut u64) -> Real {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as Real / (1u64 << 53) as Real
}

/// `N x N` particles jittered by 0.3 dx, in compression with shear and a wiggle (so that most
/// pairs approach and Monaghan's viscosity acts), with random densities, masses, pressures and
/// sound speeds.
fn scene() -> (Particles<2>, NeighbourSearch<2>) {
    let mut seed = 3;
    let mut p = Particles::<2>::default();
    for k in 0..N * N {
        let x = Vector::<2>::new(
            ((k % N) as Real + 0.3 * (lcg(&mut seed) - 0.5)) * DX,
            ((k / N) as Real + 0.3 * (lcg(&mut seed) - 0.5)) * DX,
        );
        let v =
            Vector::<2>::new(-x[0] + 0.4 * x[1] + 0.1 * (7.0 * x[1]).sin(), -0.8 * x[1] + 0.2 * x[0] * x[0]);
        let rho = 1.0 + lcg(&mut seed);
        let mass = rho * DX * DX * (0.7 + 0.6 * lcg(&mut seed));
        p.push(x, v, mass, rho, 1.0, 1.3 * DX, 0, 0);
        p.thermo[k].pressure = 1.0 + 2.0 * lcg(&mut seed);
        p.thermo[k].sound_speed = 1.0 + lcg(&mut seed);
    }
    p.active = N * N;
    let mut search = NeighbourSearch::<2>::new(2.0 * 1.3 * DX, 0.0);
    search.build(&p.position, p.active);
    (p, search)
}

/// `(sum_i m_i heat_i + sum_i m_i v_i . a_i, sum_i m_i |heat_i|)`.
fn balance(p: &Particles<2>, heat: &[Real], a: &[Vector<2>]) -> (Real, Real) {
    let heating: Real = (0..p.active).map(|i| p.mass[i] * heat[i]).sum();
    let work: Real = (0..p.active).map(|i| p.mass[i] * p.velocity[i].dot(&a[i])).sum();
    let scale: Real = (0..p.active).map(|i| p.mass[i] * heat[i].abs()).sum();
    (heating + work, scale)
}

fn gas_accelerations<F: Discretisation, const MONAGHAN: bool>(
    p: &Particles<2>,
    list: &NeighbourList,
    m: &Monaghan,
) -> Vec<Vector<2>> {
    let mut a = vec![Vector::<2>::zeros(); p.active];
    accelerations::<2, CubicSpline, F, MONAGHAN>(p, list, m, &mut a);
    a
}

fn gas_heating<F: Discretisation, const SYMMETRIC: bool, const MONAGHAN: bool>(
    p: &Particles<2>,
    list: &NeighbourList,
    m: &Monaghan,
) -> Vec<Real> {
    let mut k = vec![Kinematics::default(); p.active];
    kinematics::<2, CubicSpline, F, SYMMETRIC, MONAGHAN>(p, list, 0.0, m, &mut k);
    k.iter().map(|k| k.pair_energy_rate).collect()
}

#[test]
fn the_symmetric_energy_equation_is_the_work_of_the_conventional_pressure_force() {
    let (p, search) = scene();
    let m = Monaghan::default();
    let heat = gas_heating::<Conventional, true, false>(&p, search.list(), &m);
    let a = gas_accelerations::<Conventional, false>(&p, search.list(), &m);
    let (imbalance, scale) = balance(&p, &heat, &a);
    println!("symmetric energy: heat + work = {imbalance:.2e} of {scale:.2e}");
    assert!(scale > 0.0 && imbalance.abs() < 1e-12 * scale, "heat + work = {imbalance:e} of {scale:e}");
}

fn monaghan_in_the_gas_loops<F: Discretisation>() {
    let (p, search) = scene();
    let m = Monaghan::default();
    let heat = gas_heating::<F, false, true>(&p, search.list(), &m);
    let with = gas_accelerations::<F, true>(&p, search.list(), &m);
    let without = gas_accelerations::<F, false>(&p, search.list(), &m);
    let viscous: Vec<Vector<2>> = with.iter().zip(&without).map(|(a, b)| a - b).collect();
    let (imbalance, scale) = balance(&p, &heat, &viscous);
    let total: Real = (0..p.active).map(|i| p.mass[i] * heat[i]).sum();
    println!("{}: Monaghan heating {total:.4e}, heat + work = {imbalance:.2e}", F::NAME);
    // Dissipation: Pi_ij >= 0 for approaching pairs, so the total heating is positive.
    assert!(total > 0.1 * scale, "{}: the viscosity does not heat ({total:e})", F::NAME);
    assert!(imbalance.abs() < 1e-12 * scale, "{}: heat + work = {imbalance:e} of {scale:e}", F::NAME);
}

#[test]
fn monaghan_heating_in_the_gas_loop_is_the_work_of_its_force() {
    monaghan_in_the_gas_loops::<Conventional>();
    monaghan_in_the_gas_loops::<MovingFrameForm1>();
    monaghan_in_the_gas_loops::<MovingFrameForm2>();
}

/// The solid loops' accelerations with zero stress and the given options.
fn solid_force<F: Discretisation>(
    p: &Particles<2>,
    list: &NeighbourList,
    monaghan: Option<&Monaghan>,
    hourglass: Option<(&Hourglass, &[Matrix<2>], Real)>,
) -> Vec<Vector<2>> {
    let stress = vec![Matrix::<2>::zeros(); p.len()];
    let mut a = vec![Vector::<2>::zeros(); p.active];
    solid_accelerations::<2, CubicSpline, F>(
        p,
        &stress,
        list,
        &ContactPairs::none(),
        None,
        monaghan,
        hourglass,
        &mut a,
    );
    a
}

/// `rates::solid_kinematics` of `p`: the pair energy rates and the velocity gradients.
fn solid_rates<F: Discretisation>(
    p: &Particles<2>,
    list: &NeighbourList,
    monaghan: Option<&Monaghan>,
) -> (Vec<Real>, Vec<Matrix<2>>) {
    let n = p.len();
    let mut k = vec![Kinematics::default(); n];
    let (mut l, mut c) = (vec![Matrix::<2>::zeros(); n], vec![Matrix::<2>::identity(); n]);
    solid_kinematics::<2, CubicSpline, F>(
        p,
        list,
        0.0,
        &ContactPairs::none(),
        monaghan,
        false,
        &mut k,
        &mut l,
        &mut c,
    );
    (k.iter().map(|k| k.pair_energy_rate).collect(), l)
}

fn monaghan_in_the_solid_loops<F: Discretisation>() {
    let (p, search) = scene();
    let m = Monaghan::default();
    let (heat, _) = solid_rates::<F>(&p, search.list(), Some(&m));
    let with = solid_force::<F>(&p, search.list(), Some(&m), None);
    let without = solid_force::<F>(&p, search.list(), None, None);
    let viscous: Vec<Vector<2>> = with.iter().zip(&without).map(|(a, b)| a - b).collect();
    let (imbalance, scale) = balance(&p, &heat, &viscous);
    let total: Real = (0..p.active).map(|i| p.mass[i] * heat[i]).sum();
    println!("{}, solid: Monaghan heating {total:.4e}, heat + work = {imbalance:.2e}", F::NAME);
    assert!(total > 0.1 * scale, "{}: the viscosity does not heat ({total:e})", F::NAME);
    assert!(imbalance.abs() < 1e-12 * scale, "{}: heat + work = {imbalance:e} of {scale:e}", F::NAME);
}

#[test]
fn monaghan_heating_in_the_solid_loop_is_the_work_of_its_force() {
    monaghan_in_the_solid_loops::<Conventional>();
    monaghan_in_the_solid_loops::<MovingFrameForm1>();
    monaghan_in_the_solid_loops::<MovingFrameForm2>();
}

#[test]
fn the_hourglass_heating_is_the_work_of_the_hourglass_viscosity() {
    let (p, search) = scene();
    let list = search.list();
    // The velocity gradients of the step, as the solver passes them; the identity holds for any.
    let (_, l) = solid_rates::<Conventional>(&p, list, None);
    let hg = Hourglass::default();
    let mut heat = vec![0.0; p.len()];
    hourglass_heating::<2, CubicSpline>(&p, list, 0.0, &ContactPairs::none(), &hg, &l, &mut heat);
    for f in [Conventional::NAME, MovingFrameForm1::NAME] {
        let (with, without) = if f == Conventional::NAME {
            (
                solid_force::<Conventional>(&p, list, None, Some((&hg, &l, 0.0))),
                solid_force::<Conventional>(&p, list, None, None),
            )
        } else {
            (
                solid_force::<MovingFrameForm1>(&p, list, None, Some((&hg, &l, 0.0))),
                solid_force::<MovingFrameForm1>(&p, list, None, None),
            )
        };
        let viscous: Vec<Vector<2>> = with.iter().zip(&without).map(|(a, b)| a - b).collect();
        let (imbalance, scale) = balance(&p, &heat, &viscous);
        println!("{f}: hourglass heat + work = {imbalance:.2e} of {scale:.2e}");
        assert!(
            scale > 0.0 && imbalance.abs() < 1e-12 * scale,
            "{f}: heat + work = {imbalance:e} of {scale:e}"
        );
    }
}
