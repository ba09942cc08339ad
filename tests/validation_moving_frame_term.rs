//! The moving-frame term of the momentum equation, `T_i = -sum_j (m_j / rho_j) v_ij (v_ij . gW)`
//! (docs/theory.md, section 2), on manufactured velocity fields: what the term itself must be, in the
//! fluid scheme's force loop (`scheme::gas`) and the solid scheme's (`scheme::solid`), with
//! the pressure and the stress zero so that the term is all the loops add.
//!
//! 1. Against the formula, evaluated here independently (its own pair loop over all particles,
//!    its own cubic spline), on a jittered lattice with random masses and densities in 1, 2 and
//!    3 dimensions: equal to round-off. This pins the sign, the weight `m_j / rho_j` (not
//!    `m_i / rho_i`, not `1 / rho_i`) and the quadratic dependence on `v_ij`.
//! 2. Against its continuum limit. With `v_ij = v(x_i) - v(x_j) = G r - H[r, r] / 2` for a
//!    quadratic field (`G = grad v` at `x_i`, `H` the constant second derivatives, `r = x_i - x_j`)
//!    and the sum read as the integral over the volumes `m_j / rho_j`, the terms even in `r`
//!    vanish against the odd `gW`, and integrating `r_b r_d r_e dW/dr_c` by parts,
//!    `int r_b r_d r_e d_c W = -M2 (d_bc d_de + d_cd d_be + d_ce d_bd)` with the kernel's second
//!    moment `M2 = int x_1^2 W`, leaves, exactly for a quadratic field,
//!
//!    `T_a = -(M2 / 2) [G_ab (lap v_b + 2 d_b div v) + 2 H_abc G_bc + lap v_a div v]`,
//!
//!    in 1D `T = -3 M2 v' v''`, and for the cubic B-spline (four boxes of width h convolved, so
//!    `M2 = h^2 / 3` in 1D) `T = -h^2 v' v''`: a linear field gives no term, and the term is of
//!    order `h^2`. On a 1D lattice with `h / dx` an integer the B-spline's lattice sums
//!    reproduce its moments up to degree 3 exactly (its Fourier transform `sinc^4` has zeros of
//!    order 4 at every lattice frequency), so there the discrete term equals the limit to
//!    round-off. In 2D and 3D the radial spline is no tensor product and the lattice rule has an
//!    error of its own. For a quadratic field on an even lattice the discrete term is exactly
//!    the contraction of the lattice's moments `sum_j V_j r_b r_d r_e d_c W_ij` with `G` and `H`,
//!    so its distance from the limit is bounded by the moments' distance from theirs, a bound
//!    computed here per particle; measured, the term stays within 0.26 (2D) and 0.08 (3D) of it
//!    at `h = 2 dx` (3.7e-3 and 2.7e-3 of its largest value), and it converges: ten and forty
//!    times closer at `h = 3 dx`.

#[path = "common/schemes.rs"]
mod schemes;

use sph_core::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2};
use sph_core::neighbours::NeighbourSearch;
use sph_core::{Matrix, Particles, Real, Vector};
use std::f64::consts::PI;

/// The cubic B-spline of Monaghan and Lattanzio (1985), written out here so that the reference
/// sums do not share the library's kernel: `(W, dW/dr)` at distance `r` in `D` dimensions.
fn spline<const D: usize>(r: Real, h: Real) -> (Real, Real) {
    let sigma = match D {
        1 => 2.0 / 3.0,
        2 => 10.0 / (7.0 * PI),
        _ => 1.0 / PI,
    };
    let q = r / h;
    let (f, df) = if q < 1.0 {
        (1.0 - 1.5 * q * q + 0.75 * q * q * q, -3.0 * q + 2.25 * q * q)
    } else if q < 2.0 {
        let t = 2.0 - q;
        (0.25 * t * t * t, -0.75 * t * t)
    } else {
        (0.0, 0.0)
    };
    (sigma / h.powi(D as i32) * f, sigma / h.powi(D as i32 + 1) * df)
}

/// The second moment `M2 = int x_1^2 W d^D x = (1/D) int |x|^2 W` of [`spline`], by Simpson's
/// rule on the radius, 200 panels on each polynomial piece (in 1D it gives h^2 / 3 to 1e-12).
fn second_moment<const D: usize>(h: Real) -> Real {
    let surface = match D {
        1 => 2.0,
        2 => 2.0 * PI,
        _ => 4.0 * PI,
    };
    let f = |r: Real| r * r * spline::<D>(r, h).0 * surface * r.powi(D as i32 - 1);
    let mut total = 0.0;
    for (a, b) in [(0.0, h), (h, 2.0 * h)] {
        let n = 200;
        let step = (b - a) / n as Real;
        for k in 0..n {
            let (x0, x1) = (a + k as Real * step, a + (k + 1) as Real * step);
            total += step / 6.0 * (f(x0) + 4.0 * f(0.5 * (x0 + x1)) + f(x1));
        }
    }
    total / D as Real
}

/// A quadratic velocity field `v_a = c_a + G_ab x_b + H_abc x_b x_c / 2`, `H` symmetric in `b, c`.
#[derive(Clone, Copy)]
struct Quadratic<const D: usize> {
    c: Vector<D>,
    g: Matrix<D>,
    /// `h[a][(b, c)]`.
    h: [Matrix<D>; D],
}

impl<const D: usize> Quadratic<D> {
    /// A fixed, general field: every coefficient different, `H` symmetric.
    fn general() -> Self {
        let c = Vector::<D>::from_fn(|a, _| 0.3 - 0.2 * a as Real);
        let g =
            Matrix::<D>::from_fn(|a, b| 0.7 * (a as Real + 1.0) - 0.45 * (b as Real) + 0.2 * (a * b) as Real);
        let h = std::array::from_fn(|a| {
            Matrix::<D>::from_fn(|b, c| {
                let (b, c) = (b.min(c) as Real, b.max(c) as Real);
                1.1 - 0.6 * a as Real + 0.8 * b - 0.35 * c + 0.25 * b * c
            })
        });
        Self { c, g, h }
    }

    fn at(&self, x: &Vector<D>) -> Vector<D> {
        Vector::<D>::from_fn(|a, _| {
            self.c[a] + (self.g.row(a) * x)[0] + 0.5 * (x.transpose() * self.h[a] * x)[0]
        })
    }

    /// `grad v` at `x`: `G_ab + H_abc x_c`.
    fn gradient(&self, x: &Vector<D>) -> Matrix<D> {
        Matrix::<D>::from_fn(|a, b| self.g[(a, b)] + (self.h[a].row(b) * x)[0])
    }

    /// The continuum limit of the term at `x` (module documentation), for second moment `m2`.
    fn limit(&self, x: &Vector<D>, m2: Real) -> Vector<D> {
        let g = self.gradient(x);
        let hh = |a: usize, b: usize, c: usize| self.h[a][(b, c)];
        let laplacian = |a: usize| (0..D).map(|b| hh(a, b, b)).sum::<Real>();
        let grad_div = |b: usize| (0..D).map(|c| hh(c, c, b)).sum::<Real>();
        let div = g.trace();
        Vector::<D>::from_fn(|a, _| {
            let mut s = laplacian(a) * div;
            for b in 0..D {
                s += g[(a, b)] * (laplacian(b) + 2.0 * grad_div(b));
                for c in 0..D {
                    s += 2.0 * hh(a, b, c) * g[(b, c)];
                }
            }
            -0.5 * m2 * s
        })
    }
}

fn lcg(seed: &mut u64) -> Real {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as Real / (1u64 << 53) as Real
}

/// `n^D` particles on a lattice of spacing `dx` centred on the origin, displaced by up to
/// `jitter` dx, with `h = eta dx`, velocities from `field`, zero pressure, and either the volume
/// `dx^D` (`random = false`: density 1 + 0.5 sin(x_1), mass rho dx^D) or random masses and
/// densities (`random = true`) that make `m_j / rho_j` vary by a factor of about four.
fn lattice<const D: usize>(
    n: usize,
    dx: Real,
    eta: Real,
    jitter: Real,
    random: bool,
    field: &Quadratic<D>,
) -> Particles<D> {
    let mut seed = 11;
    let mut p = Particles::<D>::default();
    let half = 0.5 * (n - 1) as Real;
    for k in 0..n.pow(D as u32) {
        let x = Vector::<D>::from_fn(|a, _| {
            let index = (k / n.pow(a as u32)) % n;
            (index as Real - half + jitter * (2.0 * lcg(&mut seed) - 1.0)) * dx
        });
        let (mass, rho) = if random {
            let rho = 1.0 + 1.5 * lcg(&mut seed);
            (rho * dx.powi(D as i32) * (0.6 + 0.8 * lcg(&mut seed)), rho)
        } else {
            let rho = 1.0 + 0.5 * x[0].sin();
            (rho * dx.powi(D as i32), rho)
        };
        p.push(x, field.at(&x), mass, rho, 0.0, eta * dx, 0, 0);
    }
    p.active = p.len();
    p
}

/// The moving-frame term of each particle of `p`, summed here over all pairs (no neighbour
/// list, this file's own kernel).
fn reference_term<const D: usize>(p: &Particles<D>) -> Vec<Vector<D>> {
    (0..p.active)
        .map(|i| {
            let mut t = Vector::<D>::zeros();
            for j in 0..p.len() {
                let x_ij = p.position[i] - p.position[j];
                let r = x_ij.norm();
                let h = 0.5 * (p.smoothing_length[i] + p.smoothing_length[j]);
                if j == i || r >= 2.0 * h {
                    continue;
                }
                let gw = x_ij * (spline::<D>(r, h).1 / r);
                let v_ij = p.velocity[i] - p.velocity[j];
                t -= v_ij * (p.mass[j] / p.thermo[j].density * v_ij.dot(&gw));
            }
            t
        })
        .collect()
}

/// The accelerations of the gas loop and of the solid loop (pressure and stress zero: only the
/// moving-frame term is left) for formulation `F`.
fn pair_loops<const D: usize, F: Discretisation>(p: &Particles<D>) -> (Vec<Vector<D>>, Vec<Vector<D>>) {
    let support = 2.0 * p.smoothing_length.iter().cloned().fold(0.0, Real::max);
    let mut search = NeighbourSearch::<D>::new(support, 0.1 * support);
    search.build(&p.position, p.active);
    let (_, gas) = schemes::gas::<D, F>(p, search.list(), &schemes::bare());
    let (_, solid) = schemes::solid::<D, F>(p, search.list(), &schemes::bare());
    (gas, solid)
}

/// Particles whose whole support lies inside the lattice.
fn interior<const D: usize>(p: &Particles<D>, reach: Real) -> Vec<usize> {
    let edge = p.position.iter().map(|x| x.amax()).fold(0.0, Real::max);
    (0..p.active).filter(|&i| p.position[i].amax() + reach < edge).collect()
}

/// The largest `|a_i - b_i|` over `which`, relative to the largest `|b_i|`.
fn relative_error<const D: usize>(a: &[Vector<D>], b: &[Vector<D>], which: &[usize]) -> Real {
    let scale = which.iter().map(|&i| b[i].norm()).fold(0.0, Real::max);
    which.iter().map(|&i| (a[i] - b[i]).norm()).fold(0.0, Real::max) / scale
}

fn against_the_formula<const D: usize>(n: usize) {
    let field = Quadratic::<D>::general();
    let p = lattice::<D>(n, 0.1, 1.3, 0.3, true, &field);
    let reference = reference_term(&p);
    let all: Vec<usize> = (0..p.active).collect();
    for (name, (gas, solid)) in [
        (MovingFrameForm1::NAME, pair_loops::<D, MovingFrameForm1>(&p)),
        (MovingFrameForm2::NAME, pair_loops::<D, MovingFrameForm2>(&p)),
    ] {
        let (e_gas, e_solid) =
            (relative_error(&gas, &reference, &all), relative_error(&solid, &reference, &all));
        println!("{D}D, {name}: gas loop {e_gas:.1e}, solid loop {e_solid:.1e} from the formula");
        // Round-off: the same sum in another order, with another spelling of the kernel.
        assert!(e_gas < 1e-12, "{D}D, {name}: the gas loop's moving-frame term is off by {e_gas:e}");
        assert!(e_solid < 1e-12, "{D}D, {name}: the solid loop's moving-frame term is off by {e_solid:e}");
    }
    // Conventional SPH has no such term: with no pressure and no stress, no acceleration.
    let (gas, solid) = pair_loops::<D, Conventional>(&p);
    assert!(gas.iter().chain(&solid).all(|a| a.norm() == 0.0), "{D}D: conventional SPH moved a particle");
}

#[test]
fn the_moving_frame_term_is_the_formula_in_1d_2d_and_3d() {
    against_the_formula::<1>(40);
    against_the_formula::<2>(16);
    against_the_formula::<3>(8);
}

#[test]
fn in_1d_the_term_is_minus_h_squared_v_prime_v_second() {
    // v = 0.3 + 0.7 x + 1.1 x^2 / 2 at h = 2 dx (the Sod case's ratio): exact to round-off.
    let field = Quadratic::<1>::general();
    let (dx, eta) = (0.01, 2.0);
    let h = eta * dx;
    let m2 = second_moment::<1>(h);
    assert!((m2 / (h * h / 3.0) - 1.0).abs() < 1e-12, "the cubic B-spline's variance is h^2/3, not {m2}");
    let p = lattice::<1>(81, dx, eta, 0.0, false, &field);
    let inside = interior(&p, 2.0 * h);
    let limit: Vec<Vector<1>> = (0..p.active)
        .map(|i| {
            let x = p.position[i];
            let exact = -h * h * field.gradient(&x)[(0, 0)] * field.h[0][(0, 0)];
            assert!((field.limit(&x, m2)[0] / exact - 1.0).abs() < 1e-12);
            Vector::<1>::new(exact)
        })
        .collect();
    for (name, (gas, solid)) in [
        (MovingFrameForm1::NAME, pair_loops::<1, MovingFrameForm1>(&p)),
        (MovingFrameForm2::NAME, pair_loops::<1, MovingFrameForm2>(&p)),
    ] {
        let (e_gas, e_solid) =
            (relative_error(&gas, &limit, &inside), relative_error(&solid, &limit, &inside));
        println!("1D, {name}: gas loop {e_gas:.1e}, solid loop {e_solid:.1e} from -h^2 v' v''");
        assert!(e_gas < 1e-10 && e_solid < 1e-10, "{name}: {e_gas:e}, {e_solid:e}");
    }
    // A linear field (H = 0) has no term: the term is the curvature's.
    let linear = Quadratic { h: [Matrix::<1>::zeros()], ..field };
    let p = lattice::<1>(81, dx, eta, 0.0, false, &linear);
    let (gas, _) = pair_loops::<1, MovingFrameForm1>(&p);
    let scale = limit.iter().map(|t| t.norm()).fold(0.0, Real::max);
    assert!(inside.iter().all(|&i| gas[i].norm() < 1e-10 * scale), "a linear field drives the term");
}

/// The continuum moments `I_bdec = int r_b r_d r_e d_c W = -M2 (d_bc d_de + d_cd d_be + d_ce d_bd)`
/// and the lattice's own, `sum_j V_j r_b r_d r_e d_c W_ij` at particle `i`: the largest
/// difference of a component.
fn moment_error<const D: usize>(p: &Particles<D>, i: usize, h: Real, m2: Real) -> Real {
    let delta = |a: usize, b: usize| if a == b { 1.0 } else { 0.0 };
    let mut worst: Real = 0.0;
    for b in 0..D {
        for d in 0..D {
            for e in 0..D {
                for c in 0..D {
                    let lattice: Real = (0..p.len())
                        .filter(|&j| j != i)
                        .map(|j| {
                            let r = p.position[i] - p.position[j];
                            let dw = spline::<D>(r.norm(), h).1 / r.norm();
                            p.mass[j] / p.thermo[j].density * r[b] * r[d] * r[e] * r[c] * dw
                        })
                        .sum();
                    let continuum = -m2
                        * (delta(c, b) * delta(d, e) + delta(c, d) * delta(b, e) + delta(c, e) * delta(b, d));
                    worst = worst.max((lattice - continuum).abs());
                }
            }
        }
    }
    worst
}

/// The term against its continuum limit on an even lattice with `h = eta dx`: the largest
/// `|T_i - T(x_i)|` over the interior particles relative to the largest `|T(x_i)|`, and the same
/// relative to the bound the lattice's moment error gives (see the test).
fn against_the_limit<const D: usize>(n: usize, eta: Real) -> (Real, Real) {
    let field = Quadratic::<D>::general();
    let dx = 0.1;
    let h = eta * dx;
    let m2 = second_moment::<D>(h);
    let p = lattice::<D>(n, dx, eta, 0.0, false, &field);
    let inside = interior(&p, 2.0 * h);
    assert!(inside.len() >= 8usize.pow(D as u32 - 1), "{D}D: {} interior particles", inside.len());
    let limit: Vec<Vector<D>> = p.position.iter().map(|x| field.limit(x, m2)).collect();
    let (gas, solid) = pair_loops::<D, MovingFrameForm1>(&p);
    let (mut worst, mut worst_of_bound): (Real, Real) = (0.0, 0.0);
    let norm1 = |values: &mut dyn Iterator<Item = Real>| values.map(Real::abs).sum::<Real>();
    for &i in &inside {
        let g = field.gradient(&p.position[i]);
        let sum_g = norm1(&mut g.iter().cloned());
        let sum_h = norm1(&mut field.h.iter().flat_map(|m| m.iter().cloned()));
        let di = moment_error(&p, i, h, m2);
        for a in 0..D {
            let row_g = norm1(&mut g.row(a).iter().cloned());
            let slab_h = norm1(&mut field.h[a].iter().cloned());
            let bound = 0.5 * di * (row_g * sum_h + slab_h * sum_g);
            for t in [&gas[i], &solid[i]] {
                let e = (t[a] - limit[i][a]).abs();
                worst = worst.max(e);
                worst_of_bound = worst_of_bound.max(e / (bound + 1e-12 * limit[i].norm()));
            }
        }
    }
    let scale = inside.iter().map(|&i| limit[i].norm()).fold(0.0, Real::max);
    let moments = moment_error(&p, inside[0], h, m2) / (3.0 * m2);
    println!(
        "{D}D, h = {eta} dx: the term is {:.2e} from its continuum limit (of its largest value), {:.2} of the \
         bound from the lattice's moments, which are {moments:.1e} off ({} interior particles)",
        worst / scale,
        worst_of_bound,
        inside.len()
    );
    (worst / scale, worst_of_bound)
}

#[test]
fn in_2d_and_3d_the_term_tends_to_its_continuum_limit() {
    // The lattice sum of a quadratic field is exactly the contraction of the lattice's moments
    // `sum_j V_j r_b r_d r_e d_c W` with G and H (the even terms cancel on an even lattice), so
    // the term's distance from the limit is bounded by the moments' distance from theirs:
    // `|dT_a| <= max|dI| (sum_b |G_ab| sum |H| + sum_bc |H_abc| sum |G|) / 2`.
    let coarse = [against_the_limit::<2>(24, 2.0), against_the_limit::<3>(14, 2.0)];
    let fine = [against_the_limit::<2>(30, 3.0), against_the_limit::<3>(18, 3.0)];
    for ((coarse, bound_coarse), (fine, bound_fine)) in coarse.into_iter().zip(fine) {
        assert!(
            bound_coarse <= 1.0 && bound_fine <= 1.0,
            "beyond the moments' bound: {bound_coarse}, {bound_fine}"
        );
        // And it tends to the limit as the support holds more particles.
        assert!(fine < 0.5 * coarse, "h = 3 dx: {fine:e}, h = 2 dx: {coarse:e}");
    }
}
