//! The strength models against their exact answers (crates/sph-core/src/strength): the Jaumann
//! rate carries a stress with the material's rotation, `S(t) = R(t) S_0 R(t)^T`, in the sense of
//! the spin. (The uniaxial-strain curve of the radial return against the bilinear law is a unit
//! test of `strength/j2_plasticity.rs`.)
//!
//! A rigid rotation at rate `omega` about z, `v = omega (-y, x, 0)`, has the velocity gradient
//! `L = omega [[0, -1], [1, 0]]`, all spin: `D = 0`, `W = L`, and the material turns
//! anticlockwise, `R(t) = exp(W t)`. The co-rotated stress solves `dS/dt = W S - S W`, the
//! Jaumann rate with no strain. A deviator `S_0 = s diag(1, -1, 0)` turned by 45 degrees is
//! `s [[0, 1], [1, 0]]`: the sign of `S_xy` tells the sense of the rotation, which a rate of the
//! wrong sign reverses while keeping every invariant.

use sph_core::strength::{Hypoelastic, J2Plasticity, Point, Strength, Tensor};
use sph_core::variables::Local;
use sph_core::Real;

/// The deviator `S_0 = s diag(1, -1, 0)` after turning through `angle` (anticlockwise) at unit
/// rate with `model`, in `steps` steps.
fn rotate(model: &Strength, s: Real, angle: Real, steps: usize) -> Tensor {
    let mut l = Tensor::zeros();
    l[(0, 1)] = -1.0;
    l[(1, 0)] = 1.0;
    let mut stress = Tensor::zeros();
    stress[(0, 0)] = s;
    stress[(1, 1)] = -s;
    let dt = angle / steps as Real;
    let variables = model.variables();
    let mut row = vec![0.0; variables.len()];
    for _ in 0..steps {
        let mut point = Point { density: 1.0, pressure: 0.0, internal: Local::new(variables, &mut row) };
        let flow;
        (stress, flow) = model.update(&stress, &mut point, &l, dt);
        assert_eq!(flow.plastic_increment, 0.0, "a rigid rotation does not yield");
    }
    assert!(row.iter().all(|&x| x == 0.0), "a rigid rotation does not yield");
    stress
}

/// `R S_0 R^T` for the rotation by `angle` about z.
fn exact(s: Real, angle: Real) -> Tensor {
    let (c, n) = (angle.cos(), angle.sin());
    let mut t = Tensor::zeros();
    t[(0, 0)] = s * (c * c - n * n);
    t[(1, 1)] = -t[(0, 0)];
    t[(0, 1)] = 2.0 * s * c * n;
    t[(1, 0)] = t[(0, 1)];
    t
}

#[test]
fn the_jaumann_rate_turns_the_stress_with_the_material() {
    // Steel-like moduli (Mbar); the stress below yield, so the plastic model is elastic here.
    let models = [
        ("elastic", Strength::Elastic(Hypoelastic { shear_modulus: 0.8 })),
        (
            "elastic-plastic",
            Strength::Plastic(J2Plasticity {
                shear_modulus: 0.8,
                yield_stress: 0.01,
                hardening_modulus: 0.2,
            }),
        ),
    ];
    let s = 0.004;
    for (name, model) in models {
        for angle in [0.25 * std::f64::consts::PI, 1.0, 0.75 * std::f64::consts::PI] {
            let steps = 20_000;
            let turned = rotate(&model, s, angle, steps);
            let want = exact(s, angle);
            let error = (turned - want).norm() / s;
            println!(
                "{name}, {angle:.3} rad: S_xy {:+.6e} (exact {:+.6e}), error {error:.1e}",
                turned[(0, 1)],
                want[(0, 1)]
            );
            // Forward Euler turns the deviator's components at twice the spin and grows them by
            // (1 + (2 dt)^2)^(1/2) a step: after the turn, by 2 angle dt, and |S_0| = sqrt(2) s, so
            // the error is 2 sqrt(2) angle dt (measured so), held to 4 angle dt.
            assert!(
                error < 4.0 * angle * angle / steps as Real + 1e-12,
                "{name}, {angle} rad: error {error:e}"
            );
            assert!(turned[(0, 1)] * want[(0, 1)] > 0.0, "{name}: the stress turned against the material");
        }
    }
}
