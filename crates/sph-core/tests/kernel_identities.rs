//! Identities every smoothing kernel must satisfy, pinned for the four kernels of
//! `sph_core::kernel` in 1, 2 and 3 dimensions: unit integral, compact support and sign,
//! antisymmetric gradient, vanishing gradient at the origin, continuity of the derivative across
//! the polynomial pieces, and agreement of `shape_derivative` with a finite difference of `shape`
//! and of the dimensional `derivative` with a finite difference of `value` in `r`.

use sph_core::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};
use sph_core::{Real, Vector};

/// Smoothing lengths at which the dimensional identities are checked; the last two are not
/// powers of two, so `r / h` is rounded.
const SMOOTHING_LENGTHS: [Real; 3] = [1.0, 0.37, 2.9];

/// Powers of two, for which `(q h) / h == q` exactly: the checks that are exact in `q` are
/// repeated in `r` at these smoothing lengths.
const DYADIC_SMOOTHING_LENGTHS: [Real; 3] = [1.0, 0.25, 4.0];

/// Number of Gauss-Legendre points per quadrature cell.
const GAUSS_POINTS: usize = 10;
/// Quadrature cells per unit of `q`; cells are aligned on the integer piece boundaries.
const CELLS_PER_UNIT_Q: usize = 4;

/// A small deterministic linear congruential generator (Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    /// A uniform number in `[0, 1)`.
    fn next_unit(&mut self) -> Real {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as Real / (1u64 << 53) as Real
    }

    /// A uniform number in `[lo, hi)`.
    fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * self.next_unit()
    }

    /// A point with coordinates uniform in `[-half_width, half_width)`.
    fn point<const D: usize>(&mut self, half_width: Real) -> Vector<D> {
        Vector::<D>::from_fn(|_, _| self.uniform(-half_width, half_width))
    }
}

/// The next representable number above a positive finite `x`.
fn next_above(x: Real) -> Real {
    f64::from_bits(x.to_bits() + 1)
}

/// The next representable number below a positive finite `x`.
fn next_below(x: Real) -> Real {
    f64::from_bits(x.to_bits() - 1)
}

/// Nodes and weights of the `n`-point Gauss-Legendre rule on `[-1, 1]`, by Newton iteration on
/// the Legendre polynomial `P_n`.
fn gauss_legendre(n: usize) -> Vec<(Real, Real)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as Real + 0.75) / (n as Real + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as Real;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                dp = n as Real * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Measure of the sphere of radius `r` in `D` dimensions: 2, `2 pi r`, `4 pi r^2`.
fn sphere_measure<const D: usize>(r: Real) -> Real {
    match D {
        1 => 2.0,
        2 => 2.0 * std::f64::consts::PI * r,
        3 => 4.0 * std::f64::consts::PI * r * r,
        _ => unreachable!("dimension {D}"),
    }
}

/// `int W dV` over `D`-dimensional space, as a radial integral over `[0, SUPPORT h]` by
/// composite Gauss-Legendre quadrature on cells aligned with the integer piece boundaries.
fn integral<K: Kernel, const D: usize>(h: Real) -> Real {
    assert_eq!(K::SUPPORT.fract(), 0.0, "{}: support is not an integer", K::NAME);
    let rule = gauss_legendre(GAUSS_POINTS);
    let cells = K::SUPPORT as usize * CELLS_PER_UNIT_Q;
    let half = 0.5 * h / CELLS_PER_UNIT_Q as Real;
    (0..cells)
        .map(|cell| {
            let mid = (2 * cell + 1) as Real * half;
            rule.iter()
                .map(|&(x, w)| {
                    let r = mid + half * x;
                    w * half * sphere_measure::<D>(r) * K::value::<D>(r, h)
                })
                .sum::<Real>()
        })
        .sum()
}

fn assert_unit_integral<K: Kernel, const D: usize>() {
    for h in SMOOTHING_LENGTHS {
        let integral = integral::<K, D>(h);
        assert!((integral - 1.0).abs() < 1e-10, "{} in {D}D, h = {h}: integral = {integral:.16}", K::NAME);
    }
}

/// Points `q` strictly inside `(0, SUPPORT)`, including the neighbours of every piece boundary.
fn interior_points<K: Kernel>() -> Vec<Real> {
    let mut q: Vec<Real> = (1..1000).map(|i| K::SUPPORT * i as Real / 1000.0).collect();
    for b in 1..=K::SUPPORT as usize {
        let b = b as Real;
        q.push(next_below(b));
        if b < K::SUPPORT {
            q.push(b);
            q.push(next_above(b));
        }
    }
    q.push(1e-300);
    q
}

/// Points `q >= SUPPORT`.
fn exterior_points<K: Kernel>() -> Vec<Real> {
    let s = K::SUPPORT;
    vec![s, next_above(s), s + 1e-12, 1.5 * s, 10.0 * s, 1e300, Real::INFINITY]
}

fn assert_compact_support<K: Kernel, const D: usize>() {
    for q in exterior_points::<K>() {
        assert_eq!(K::shape(q), 0.0, "{}: shape({q}) is not zero", K::NAME);
        assert_eq!(K::shape_derivative(q), 0.0, "{}: shape_derivative({q}) is not zero", K::NAME);
        for h in DYADIC_SMOOTHING_LENGTHS {
            let r = q * h;
            assert_eq!(K::value::<D>(r, h), 0.0, "{} in {D}D: W({r}, {h})", K::NAME);
            assert_eq!(K::derivative::<D>(r, h), 0.0, "{} in {D}D: dW/dr({r}, {h})", K::NAME);
        }
    }
}

/// For a smoothing length that is not a power of two, `r = SUPPORT h` rounded may give
/// `r / h` one ulp below `SUPPORT`; the value and derivative there must then be negligible.
fn assert_negligible_at_rounded_support<K: Kernel, const D: usize>() {
    for h in SMOOTHING_LENGTHS {
        let r = K::SUPPORT * h;
        let w = K::value::<D>(r, h);
        let dw = K::derivative::<D>(r, h);
        assert!(w.abs() <= 1e-30 * K::value::<D>(0.0, h), "{} in {D}D: W({r}, {h}) = {w}", K::NAME);
        assert!(
            dw.abs() <= 1e-30 * K::normalisation(D) / h.powi(D as i32 + 1),
            "{} in {D}D: dW/dr({r}, {h}) = {dw}",
            K::NAME
        );
    }
}

fn assert_positive_and_decreasing_inside<K: Kernel, const D: usize>() {
    for h in DYADIC_SMOOTHING_LENGTHS {
        assert!(K::value::<D>(0.0, h) > 0.0, "{} in {D}D: W(0, {h}) <= 0", K::NAME);
        assert_eq!(K::derivative::<D>(0.0, h), 0.0, "{} in {D}D: dW/dr(0, {h})", K::NAME);
        for q in interior_points::<K>() {
            let r = q * h;
            let w = K::value::<D>(r, h);
            let dw = K::derivative::<D>(r, h);
            assert!(w > 0.0, "{} in {D}D: W({r}, {h}) = {w} is not positive", K::NAME);
            assert!(dw <= 0.0, "{} in {D}D: dW/dr({r}, {h}) = {dw} is positive", K::NAME);
        }
    }
}

fn assert_gradient_antisymmetric<K: Kernel, const D: usize>() {
    let mut lcg = Lcg(0x5eed_0000 + D as u64);
    let mut inside = 0;
    for h in SMOOTHING_LENGTHS {
        for _ in 0..2000 {
            let x_i = lcg.point::<D>(K::SUPPORT * h);
            let x_j = lcg.point::<D>(K::SUPPORT * h);
            let (x_ij, x_ji) = (x_i - x_j, x_j - x_i);
            let (r_ij, r_ji) = (x_ij.norm(), x_ji.norm());
            let grad_ij = K::gradient::<D>(&x_ij, r_ij, h);
            let grad_ji = K::gradient::<D>(&x_ji, r_ji, h);
            assert_eq!(grad_ij, -grad_ji, "{} in {D}D: x_ij = {x_ij:?}, h = {h}", K::NAME);
            assert!(grad_ij.dot(&x_ij) <= 0.0, "{} in {D}D: gradient points away from x_j", K::NAME);
            if r_ij < K::SUPPORT * h {
                inside += 1;
                assert!(grad_ij.norm() > 0.0, "{} in {D}D: zero gradient inside", K::NAME);
            }
        }
    }
    assert!(inside > 500, "{} in {D}D: only {inside} pairs inside the support", K::NAME);
}

fn assert_zero_gradient_at_origin<K: Kernel, const D: usize>() {
    assert_eq!(K::shape_derivative(0.0), 0.0, "{}: shape_derivative(0)", K::NAME);
    for h in SMOOTHING_LENGTHS {
        assert_eq!(
            K::gradient::<D>(&Vector::<D>::zeros(), 0.0, h),
            Vector::<D>::zeros(),
            "{} in {D}D: gradient at r = 0, h = {h}",
            K::NAME
        );
        let tiny = Vector::<D>::from_element(1e-12 * h);
        let grad = K::gradient::<D>(&tiny, tiny.norm(), h);
        let scale = K::normalisation(D) / h.powi(D as i32 + 1);
        assert!(
            grad.norm() < 1e-9 * scale,
            "{} in {D}D: gradient at r = {} is {grad:?}",
            K::NAME,
            tiny.norm()
        );
    }
}

fn assert_continuous_at_piece_boundaries<K: Kernel>() {
    for b in 1..=K::SUPPORT as usize {
        let b = b as Real;
        let (left, right) = (next_below(b), next_above(b));
        for (name, f) in [("shape", K::shape as fn(Real) -> Real), ("shape_derivative", K::shape_derivative)]
        {
            for (x, y) in [(f(left), f(b)), (f(left), f(right)), (f(b), f(right))] {
                assert!((x - y).abs() < 1e-12, "{}: {name} jumps at q = {b}: {x} vs {y}", K::NAME);
            }
        }
    }
}

fn assert_derivative_matches_finite_difference<K: Kernel>() {
    let delta = 2e-6;
    let mut lcg = Lcg(0xf00d);
    let regular = (1..2000).map(|i| (K::SUPPORT + 0.5) * i as Real / 2000.0);
    let random: Vec<Real> = (0..2000).map(|_| lcg.uniform(0.0, K::SUPPORT + 0.5)).collect();
    for q in regular.chain(random).chain([0.0, 1e-7]) {
        let fd = (K::shape(q + delta) - K::shape(q - delta)) / (2.0 * delta);
        let exact = K::shape_derivative(q);
        assert!(
            (fd - exact).abs() < 1e-7,
            "{}: at q = {q} shape_derivative = {exact}, finite difference = {fd}",
            K::NAME
        );
    }
}

/// `dW/dr` (`derivative`) is the derivative of `W` (`value`) in `r`, at the smoothing lengths of
/// [`SMOOTHING_LENGTHS`]: this pins the power of `h` in each (the shape's own derivative is
/// checked in `q` above). Central differences with a step of 1e-6 h, whose truncation and
/// round-off errors are about 1e-11 and 1e-10 of `W(0) / h`; held to 1e-6 of it (a wrong power of
/// `h` is off by a factor of `h`).
fn assert_derivative_is_the_derivative_of_the_value<K: Kernel, const D: usize>() {
    for h in SMOOTHING_LENGTHS {
        let scale = K::value::<D>(0.0, h) / h;
        let delta = 1e-6 * h;
        for i in 1..200 {
            let r = (K::SUPPORT - 0.01) * h * i as Real / 200.0;
            let fd = (K::value::<D>(r + delta, h) - K::value::<D>(r - delta, h)) / (2.0 * delta);
            let exact = K::derivative::<D>(r, h);
            assert!(
                (fd - exact).abs() < 1e-6 * scale,
                "{} in {D}D, h = {h}: at r = {r} derivative = {exact}, finite difference = {fd}",
                K::NAME
            );
        }
    }
}

macro_rules! kernel_identities {
    ($($module:ident => $kernel:ty),* $(,)?) => {$(
        mod $module {
            use super::*;

            type K = $kernel;

            #[test]
            fn integral_is_one_in_1d_2d_3d_at_several_smoothing_lengths() {
                assert_unit_integral::<K, 1>();
                assert_unit_integral::<K, 2>();
                assert_unit_integral::<K, 3>();
            }

            #[test]
            fn value_and_derivative_are_exactly_zero_at_and_beyond_the_support() {
                assert_compact_support::<K, 1>();
                assert_compact_support::<K, 2>();
                assert_compact_support::<K, 3>();
            }

            #[test]
            fn value_and_derivative_are_negligible_at_the_rounded_support_radius() {
                assert_negligible_at_rounded_support::<K, 1>();
                assert_negligible_at_rounded_support::<K, 2>();
                assert_negligible_at_rounded_support::<K, 3>();
            }

            #[test]
            fn value_is_positive_and_derivative_non_positive_inside_the_support() {
                assert_positive_and_decreasing_inside::<K, 1>();
                assert_positive_and_decreasing_inside::<K, 2>();
                assert_positive_and_decreasing_inside::<K, 3>();
            }

            #[test]
            fn gradient_is_antisymmetric_in_the_pair_separation() {
                assert_gradient_antisymmetric::<K, 1>();
                assert_gradient_antisymmetric::<K, 2>();
                assert_gradient_antisymmetric::<K, 3>();
            }

            #[test]
            fn gradient_vanishes_at_zero_separation() {
                assert_zero_gradient_at_origin::<K, 1>();
                assert_zero_gradient_at_origin::<K, 2>();
                assert_zero_gradient_at_origin::<K, 3>();
            }

            #[test]
            fn derivative_is_the_derivative_of_the_value_in_1d_2d_3d() {
                assert_derivative_is_the_derivative_of_the_value::<K, 1>();
                assert_derivative_is_the_derivative_of_the_value::<K, 2>();
                assert_derivative_is_the_derivative_of_the_value::<K, 3>();
            }

            #[test]
            fn shape_and_derivative_are_continuous_at_piece_boundaries() {
                assert_continuous_at_piece_boundaries::<K>();
            }

            #[test]
            fn shape_derivative_matches_central_finite_difference() {
                assert_derivative_matches_finite_difference::<K>();
            }

            #[test]
            #[should_panic(expected = "dimension must be 1, 2 or 3")]
            fn normalisation_panics_in_zero_dimensions() {
                K::normalisation(0);
            }

            #[test]
            #[should_panic(expected = "dimension must be 1, 2 or 3")]
            fn normalisation_panics_in_four_dimensions() {
                K::normalisation(4);
            }
        }
    )*};
}

kernel_identities! {
    cubic_spline => CubicSpline,
    quintic_spline => QuinticSpline,
    wendland_c2 => WendlandC2,
    wendland_c4 => WendlandC4,
}

#[test]
fn kernel_names_match_case_file_spelling() {
    assert_eq!(CubicSpline::NAME, "cubic-spline");
    assert_eq!(QuinticSpline::NAME, "quintic-spline");
    assert_eq!(WendlandC2::NAME, "wendland-c2");
    assert_eq!(WendlandC4::NAME, "wendland-c4");
}

#[test]
fn supports_are_two_h_for_cubic_and_wendland_and_three_h_for_quintic() {
    assert_eq!(CubicSpline::SUPPORT, 2.0);
    assert_eq!(QuinticSpline::SUPPORT, 3.0);
    assert_eq!(WendlandC2::SUPPORT, 2.0);
    assert_eq!(WendlandC4::SUPPORT, 2.0);
}
