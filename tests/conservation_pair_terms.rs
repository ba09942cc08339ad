//! Semi-discrete energy conservation of each pairwise force and its energy term: the heat a
//! term puts into the particles is the work its force takes out of their motion,
//! `sum_i m_i de_i/dt = -sum_i m_i v_i . a_i`, to round-off, for
//!
//! - the symmetric energy equation `1/2 sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) v_ij . gW` with the
//!   conventional momentum equation, in the fluid scheme;
//! - Monaghan's viscous heating `1/2 sum_j m_j Pi_ij v_ij . gW` with its force
//!   `-sum_j m_j Pi_ij gW`, in the fluid scheme's loops and the solid scheme's (every formulation);
//! - the hourglass viscosity's heating (its heating loop) with its force in the solid scheme.
//!
//! Each identity follows from the pair's weight being symmetric and `gW` antisymmetric, with the
//! factor 1/2 of the energy terms splitting each pair's work between its two particles. So these
//! pin the factor 1/2 (doubling a heating doubles the left side) and the pairing of every energy
//! term with its force, with no time stepping in between. The scenes are 2D, jittered, with
//! random densities and masses, in compression with shear, all particles evolving (every pair is
//! seen from both sides).

//!
//! The heating and the forces are taken from the schemes the solver builds (`scheme::gas`,
//! `scheme::solid`), so that these pin the terms in the lists a run uses.

#[path = "common/schemes.rs"]
mod schemes;

use sph_core::contact::ContactPairs;
use sph_core::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2};
use sph_core::hourglass::Hourglass;
use sph_core::kernel::CubicSpline;
use sph_core::neighbours::NeighbourSearch;
use sph_core::pair::{self, Input, Rates};
use sph_core::terms::VelocityGradient;
use sph_core::viscosity::{Monaghan, Viscosity};
use sph_core::{EnergyForm, Matrix, Particles, Real, Settings, Vector};

use schemes::{bare, heating, minus};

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

#[test]
fn the_symmetric_energy_equation_is_the_work_of_the_conventional_pressure_force() {
    let (p, search) = scene();
    let settings = Settings { energy: EnergyForm::Symmetric, ..bare() };
    let (k, a) = schemes::gas::<2, Conventional>(&p, search.list(), &settings);
    let heat = heating(&k);
    let (imbalance, scale) = balance(&p, &heat, &a);
    println!("symmetric energy: heat + work = {imbalance:.2e} of {scale:.2e}");
    assert!(scale > 0.0 && imbalance.abs() < 1e-12 * scale, "heat + work = {imbalance:e} of {scale:e}");
}

fn monaghan_in_the_gas_loops<F: Discretisation>() {
    let (p, search) = scene();
    let monaghan = Settings { viscosity: Viscosity::Monaghan(Monaghan::default()), ..bare() };
    let (k, with) = schemes::gas::<2, F>(&p, search.list(), &monaghan);
    let (_, without) = schemes::gas::<2, F>(&p, search.list(), &bare());
    let heat = heating(&k);
    let viscous = minus(&with, &without);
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

fn monaghan_in_the_solid_loops<F: Discretisation>() {
    let (p, search) = scene();
    let monaghan = Settings { viscosity: Viscosity::Monaghan(Monaghan::default()), ..bare() };
    let (k, with) = schemes::solid::<2, F>(&p, search.list(), &monaghan);
    let (_, without) = schemes::solid::<2, F>(&p, search.list(), &bare());
    let heat = heating(&k);
    let viscous = minus(&with, &without);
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

/// The velocity gradients `L_i = -(1/rho_i) sum_j w_ij v_ij (x) gW` of formulation `F`, as the
/// solid scheme takes them without the gradient correction (its hourglass terms read these).
fn velocity_gradients<F: Discretisation>(p: &Particles<2>, search: &NeighbourSearch<2>) -> Vec<Matrix<2>> {
    let mut l = vec![Matrix::<2>::zeros(); p.len()];
    let collect = |i: usize, s: Rates<2>, o: &mut Matrix<2>| *o = s.gradient / p.thermo[i].density;
    let term = VelocityGradient::<F>::default();
    pair::rates::<2, CubicSpline, _, _, _>(
        &Input::of(p, 0.0),
        search.list(),
        &ContactPairs::none(),
        &term,
        &mut l[..],
        &collect,
    );
    l
}

/// The hourglass heating and force of formulation `F`: the term's own heating loop on the
/// scheme's velocity gradients, and its force from the scheme with the term on and off.
fn hourglass<F: Discretisation>(
    p: &Particles<2>,
    search: &NeighbourSearch<2>,
    hg: Hourglass,
) -> (Vec<Real>, Vec<Vector<2>>) {
    let l = velocity_gradients::<F>(p, search);
    let mut heat = vec![0.0; p.len()];
    let input = Input { gradient: &l, ..Input::of(p, 0.0) };
    pair::heating::<2, CubicSpline, _, _>(&input, search.list(), &ContactPairs::none(), &hg, &mut heat);
    let (_, with) = schemes::solid::<2, F>(p, search.list(), &Settings { hourglass: Some(hg), ..bare() });
    let (_, without) = schemes::solid::<2, F>(p, search.list(), &bare());
    (heat, minus(&with, &without))
}

#[test]
fn the_hourglass_heating_is_the_work_of_the_hourglass_viscosity() {
    let (p, search) = scene();
    let hg = Hourglass::default();
    for (f, (heat, viscous)) in [
        (Conventional::NAME, hourglass::<Conventional>(&p, &search, hg)),
        (MovingFrameForm1::NAME, hourglass::<MovingFrameForm1>(&p, &search, hg)),
        (MovingFrameForm2::NAME, hourglass::<MovingFrameForm2>(&p, &search, hg)),
    ] {
        let (imbalance, scale) = balance(&p, &heat, &viscous);
        println!("{f}: hourglass heat + work = {imbalance:.2e} of {scale:.2e}");
        assert!(
            scale > 0.0 && imbalance.abs() < 1e-12 * scale,
            "{f}: heat + work = {imbalance:e} of {scale:e}"
        );
    }
}
