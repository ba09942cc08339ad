//! The two pair loops of a step, gather-style: iteration `i` sums over its neighbours and
//! writes only particle `i`'s rates.
//!
//! 1. [`kinematics`]: the velocity divergence in the formulation's own discrete form (hence the
//!    continuity equation), the largest relative speed to a neighbour (for the stable step), and
//!    the pairwise energy terms (the symmetric energy equation, Monaghan's viscous heating).
//!    It is evaluated at the half step: velocities `v^{n+1/2}` and separations
//!    `x_ij^{n+1/2} = x_ij^{n+1} - dt/2 v_ij^{n+1/2}`, so that the strain rate is time-centred as in
//!    explicit finite elements.
//! 2. [`accelerations`]: the momentum equation at `x^{n+1}` with the updated pressures.
//!
//! Options that change the arithmetic (energy form, pairwise viscosity) are const generics,
//! chosen once per call by [`kinematics_dispatch`] and [`accelerations_dispatch`]; nothing
//! branches on them per pair.

use crate::artificial_stress::ArtificialStress;
use crate::contact::ContactPairs;
use crate::formulation::Discretisation;
use crate::hourglass::{Hourglass, HourglassStiffness};
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::parallel;
use crate::particles::{Particles, Thermo};
use crate::types::{Matrix, Real, Vector};
use crate::viscosity::Monaghan;

/// What the first pair loop finds for one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// The continuity rate `d rho_i / dt = sum_j w_ij v_ij . gW` (so `div v_i = -rate / rho_i`).
    pub density_rate: Real,
    /// The largest `|v_ij|` over the neighbours within the kernel support.
    pub max_relative_speed: Real,
    /// Energy rate from pair terms: the symmetric energy equation's
    /// `1/2 sum_j m_j (P_i / rho_i^2 + P_j / rho_j^2) v_ij . gW` when chosen, plus Monaghan
    /// viscous heating `1/2 sum_j m_j Pi_ij v_ij . gW` when that viscosity is on.
    pub pair_energy_rate: Real,
    /// How much the gradient correction amplifies the kernel gradient: the spectral norm of
    /// `C_i` (about 1 in the interior, 2 on a face, 3.5 at a corner of a 2D lattice; 1 without
    /// the correction). The stable step shrinks by its square root: without that the free plate
    /// of `cases/stability_plate.toml` at Courant 0.8 blows up within 22 us; with it, it holds
    /// 300 us with an energy drift of 5e-4 (dividing by the whole factor costs 3.5 times the
    /// steps for a drift of 3e-4).
    pub gradient_gain: Real,
}

/// The first pair loop (see the module documentation), choosing the monomorphised variant.
pub fn kinematics_dispatch<const D: usize, K: Kernel, F: Discretisation>(
    particles: &Particles<D>,
    list: &NeighbourList,
    half_dt: Real,
    symmetric_energy: bool,
    monaghan: Option<&Monaghan>,
    out: &mut [Kinematics],
) {
    let m = monaghan.copied().unwrap_or_default();
    match (symmetric_energy, monaghan.is_some()) {
        (false, false) => kinematics::<D, K, F, false, false>(particles, list, half_dt, &m, out),
        (false, true) => kinematics::<D, K, F, false, true>(particles, list, half_dt, &m, out),
        (true, false) => kinematics::<D, K, F, true, false>(particles, list, half_dt, &m, out),
        (true, true) => kinematics::<D, K, F, true, true>(particles, list, half_dt, &m, out),
    }
}

/// Monaghan's `Pi_ij` of a pair from `v_ij . x_ij`, `r^2`, the mean smoothing length and the
/// two particles' states (mean sound speed and density).
#[inline(always)]
fn pair_pi(monaghan: &Monaghan, vx: Real, r2: Real, h_ij: Real, ti: &Thermo, tj: &Thermo) -> Real {
    monaghan.pi(vx, r2, h_ij, 0.5 * (ti.sound_speed + tj.sound_speed), 0.5 * (ti.density + tj.density))
}

/// The first pair loop for particles `0..out.len()`.
pub fn kinematics<
    const D: usize,
    K: Kernel,
    F: Discretisation,
    const SYMMETRIC_ENERGY: bool,
    const MONAGHAN: bool,
>(
    particles: &Particles<D>,
    list: &NeighbourList,
    half_dt: Real,
    monaghan: &Monaghan,
    out: &mut [Kinematics],
) {
    let x = &particles.position;
    let v = &particles.velocity;
    let m = &particles.mass;
    let h = &particles.smoothing_length;
    let th = &particles.thermo;
    parallel::for_each_mut(out, |i, o| {
        let (xi, vi, hi, ti) = (x[i], v[i], h[i], th[i]);
        let rho_i = ti.density;
        let pi_over_rho2 = ti.total_pressure() / (rho_i * rho_i);
        let mut density_rate = 0.0;
        let mut max_speed2: Real = 0.0;
        let mut energy = 0.0;
        for &j in list.of(i) {
            let j = j as usize;
            let tj = th[j];
            let v_ij = vi - v[j];
            let x_ij = (xi - x[j]) - v_ij * half_dt;
            let h_ij = 0.5 * (hi + h[j]);
            let r2 = x_ij.norm_squared();
            if r2 >= (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij) {
                continue;
            }
            let r = r2.sqrt();
            let g = K::gradient::<D>(&x_ij, r, h_ij);
            let vg = v_ij.dot(&g);
            density_rate += F::gradient_weight(m[j], rho_i, tj.density) * vg;
            max_speed2 = max_speed2.max(v_ij.norm_squared());
            if SYMMETRIC_ENERGY {
                let pj_over_rho2 = tj.total_pressure() / (tj.density * tj.density);
                energy += 0.5 * m[j] * (pi_over_rho2 + pj_over_rho2) * vg;
            }
            if MONAGHAN {
                let pi = pair_pi(monaghan, v_ij.dot(&x_ij), r2, h_ij, &ti, &tj);
                energy += 0.5 * m[j] * pi * vg;
            }
        }
        *o = Kinematics {
            density_rate,
            max_relative_speed: max_speed2.sqrt(),
            pair_energy_rate: energy,
            gradient_gain: 1.0,
        };
    });
}

/// The second pair loop (accelerations), choosing the monomorphised variant.
pub fn accelerations_dispatch<const D: usize, K: Kernel, F: Discretisation>(
    particles: &Particles<D>,
    list: &NeighbourList,
    monaghan: Option<&Monaghan>,
    out: &mut [Vector<D>],
) {
    match monaghan {
        None => accelerations::<D, K, F, false>(particles, list, &Monaghan::default(), out),
        Some(m) => accelerations::<D, K, F, true>(particles, list, m, out),
    }
}

/// The momentum equation for particles `0..out.len()`, with the stress `sigma = -(p + q) I` of a
/// fluid: `dv_i/dt = -sum_j m_j (a_ij P_i + b_ij P_j) gW`, the moving-frame term where the
/// formulation has it, and Monaghan's `-sum_j m_j Pi_ij gW` where that viscosity is on.
pub fn accelerations<const D: usize, K: Kernel, F: Discretisation, const MONAGHAN: bool>(
    particles: &Particles<D>,
    list: &NeighbourList,
    monaghan: &Monaghan,
    out: &mut [Vector<D>],
) {
    let x = &particles.position;
    let v = &particles.velocity;
    let m = &particles.mass;
    let h = &particles.smoothing_length;
    let th = &particles.thermo;
    parallel::for_each_mut(out, |i, o| {
        let (xi, vi, hi, ti) = (x[i], v[i], h[i], th[i]);
        let rho_i = ti.density;
        let p_i = ti.total_pressure();
        let mut a = Vector::<D>::zeros();
        for &j in list.of(i) {
            let j = j as usize;
            let tj = th[j];
            let x_ij = xi - x[j];
            let h_ij = 0.5 * (hi + h[j]);
            let r2 = x_ij.norm_squared();
            if r2 >= (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij) {
                continue;
            }
            let r = r2.sqrt();
            let g = K::gradient::<D>(&x_ij, r, h_ij);
            let (wa, wb) = F::stress_weights(rho_i, tj.density);
            let mut coefficient = -m[j] * (wa * p_i + wb * tj.total_pressure());
            if MONAGHAN {
                let v_ij = vi - v[j];
                coefficient -= m[j] * pair_pi(monaghan, v_ij.dot(&x_ij), r2, h_ij, &ti, &tj);
            }
            a += g * coefficient;
            if F::MOVING_FRAME_TERM {
                let v_ij = vi - v[j];
                a -= v_ij * (m[j] / tj.density * v_ij.dot(&g));
            }
        }
        *o = a;
    });
}

/// The first pair loop of a solid scene: the velocity gradient in the formulation's own form,
/// `L_i = -(1/rho_i) sum_j w_ij v_ij (x) gW` (at the half step, as [`kinematics`]), its trace
/// giving the continuity rate. Pairs of bodies in contact do not couple.
///
/// With `corrected`, the kernel gradient is corrected after Bonet and Lok (1999): with
/// `B_i = -(1/rho_i) sum_j w_ij x_ij (x) gW`, which is the identity for a full kernel support, the
/// corrected gradient is `C_i gW` with `C_i = B_i^-T`, so that `L_i B_i^-1` is exact for every
/// linear velocity field, at free surfaces too. `C_i` goes to `correction[i]` for the momentum
/// equation, which must use it too for the scheme to stay energy-consistent (see
/// [`solid_accelerations`]). Where `B_i` is near-singular (det below [`MIN_CORRECTION_DET`]: a
/// particle with few neighbours) `C_i` stays the identity.
///
/// # References
/// - Bonet J, Lok T-S L, Variational and momentum preservation aspects of Smooth Particle
///   Hydrodynamic formulations, *Comput. Methods Appl. Mech. Engrg.* 180 (1999) 97-115.
/// - Randles P W, Libersky L D, Smoothed particle hydrodynamics: some recent improvements and
///   applications, *Comput. Methods Appl. Mech. Engrg.* 139 (1996) 375-408.
#[allow(clippy::too_many_arguments)]
pub fn solid_kinematics<const D: usize, K: Kernel, F: Discretisation>(
    particles: &Particles<D>,
    list: &NeighbourList,
    half_dt: Real,
    contact: &ContactPairs,
    monaghan: Option<&Monaghan>,
    corrected: bool,
    out: &mut [Kinematics],
    gradient: &mut [Matrix<D>],
    correction: &mut [Matrix<D>],
) {
    let (p, l, c, o, g, k) = (particles, list, contact, out, gradient, correction);
    let mg = monaghan.copied().unwrap_or_default();
    match (monaghan.is_some(), corrected) {
        (false, false) => solid_kinematics_with::<D, K, F, false, false>(p, l, half_dt, c, &mg, o, g, k),
        (false, true) => solid_kinematics_with::<D, K, F, false, true>(p, l, half_dt, c, &mg, o, g, k),
        (true, false) => solid_kinematics_with::<D, K, F, true, false>(p, l, half_dt, c, &mg, o, g, k),
        (true, true) => solid_kinematics_with::<D, K, F, true, true>(p, l, half_dt, c, &mg, o, g, k),
    }
}

/// Below this determinant the correction matrix `B_i` of [`solid_kinematics`] is not inverted.
/// A lattice particle has 1 in the interior, about 0.5 on a face, 0.25 on an edge and 0.13 at a
/// corner (cubic spline, h = 1.3 dx to 2 dx).
pub const MIN_CORRECTION_DET: Real = 0.05;

/// `b^-1` where `det b` exceeds [`MIN_CORRECTION_DET`], through the 3 x 3 matrix `diag(b, I)`
/// (which has the same determinant and inverts block by block).
fn regular_inverse<const D: usize>(b: &Matrix<D>) -> Option<Matrix<D>> {
    let mut padded = nalgebra::Matrix3::<Real>::identity();
    padded.fixed_view_mut::<D, D>(0, 0).copy_from(b);
    if !(padded.determinant() > MIN_CORRECTION_DET) {
        return None;
    }
    let inverse = padded.try_inverse()?;
    Some(inverse.fixed_view::<D, D>(0, 0).into_owned())
}

/// [`solid_kinematics`] with the work of Monaghan's viscosity, `sum_j m_j Pi_ij v_ij . gW / 2`
/// (`MONAGHAN`), and the gradient correction (`CORRECTED`) compiled in or out.
#[allow(clippy::too_many_arguments)]
fn solid_kinematics_with<
    const D: usize,
    K: Kernel,
    F: Discretisation,
    const MONAGHAN: bool,
    const CORRECTED: bool,
>(
    particles: &Particles<D>,
    list: &NeighbourList,
    half_dt: Real,
    contact: &ContactPairs,
    monaghan: &Monaghan,
    out: &mut [Kinematics],
    gradient: &mut [Matrix<D>],
    correction: &mut [Matrix<D>],
) {
    let x = &particles.position;
    let v = &particles.velocity;
    let m = &particles.mass;
    let h = &particles.smoothing_length;
    let th = &particles.thermo;
    let body = &particles.body;
    let correction = &mut correction[..out.len()];
    parallel::for_each_mut3(out, gradient, correction, |i, o, l_out, c_out| {
        let (xi, vi, hi, ti) = (x[i], v[i], h[i], th[i]);
        let rho_i = ti.density;
        let mut l = Matrix::<D>::zeros();
        let mut b = Matrix::<D>::zeros();
        let mut max_speed2: Real = 0.0;
        let mut energy = 0.0;
        for &j in list.of(i) {
            let j = j as usize;
            let v_ij = vi - v[j];
            let x_ij = (xi - x[j]) - v_ij * half_dt;
            let h_ij = 0.5 * (hi + h[j]);
            let r2 = x_ij.norm_squared();
            if r2 >= (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij) {
                continue;
            }
            max_speed2 = max_speed2.max(v_ij.norm_squared());
            if contact.separates(body[i], body[j]) {
                continue;
            }
            let g = K::gradient::<D>(&x_ij, r2.sqrt(), h_ij);
            let w = F::gradient_weight(m[j], rho_i, th[j].density);
            l -= v_ij * g.transpose() * w;
            if CORRECTED {
                b -= x_ij * g.transpose() * w;
            }
            if MONAGHAN {
                let tj = th[j];
                let pi = pair_pi(monaghan, v_ij.dot(&x_ij), r2, h_ij, &ti, &tj);
                energy += 0.5 * m[j] * pi * v_ij.dot(&g);
            }
        }
        l /= rho_i;
        if CORRECTED {
            b /= rho_i;
            *c_out = Matrix::<D>::identity();
            if let Some(inverse) = regular_inverse(&b) {
                l *= inverse;
                *c_out = inverse.transpose();
            }
        }
        let gain = if CORRECTED { spectral_norm(c_out) } else { 1.0 };
        *l_out = l;
        *o = Kinematics {
            density_rate: -rho_i * l.trace(),
            max_relative_speed: max_speed2.sqrt(),
            pair_energy_rate: energy,
            gradient_gain: gain,
        };
    });
}

/// The spectral norm of `c` (its largest singular value; 1 for the identity), through the
/// eigenvalues of the 3 x 3 matrix `diag(c^T c, 1)`.
fn spectral_norm<const D: usize>(c: &Matrix<D>) -> Real {
    let mut padded = nalgebra::Matrix3::<Real>::identity();
    padded.fixed_view_mut::<D, D>(0, 0).copy_from(&(c.transpose() * c));
    padded.symmetric_eigenvalues().iter().cloned().fold(0.0, Real::max).sqrt()
}

/// The momentum equation of a solid scene, `dv_i/dt = sum_j m_j (a_ij T_i + b_ij T_j) gW` with
/// `T_i = sigma_i C_i` from `stress` (`sigma = -(p + q) I + S`, `S` the in-plane block of the
/// 3 x 3 deviator; `C_i` the gradient correction of [`solid_kinematics`], the identity without
/// it), the moving-frame term where the formulation has it, and the contact force between
/// bodies in contact. With the correction this is the momentum equation whose work is exactly
/// `sum_i m_i/rho_i sigma_i : L_i` of the corrected `L` for symmetric stress weights (Bonet and
/// Lok 1999), and it still conserves linear momentum pairwise.
///
/// With `hourglass = Some((model, L, half_dt))` it adds the hourglass viscosity of
/// [`crate::hourglass`] on the velocity gradients `L` of the step, its rate taken at the
/// separation `x_ij - v_ij half_dt` at which `L` was computed (its heating is
/// [`hourglass_heating`]).
#[allow(clippy::too_many_arguments)]
pub fn solid_accelerations<const D: usize, K: Kernel, F: Discretisation>(
    particles: &Particles<D>,
    stress: &[Matrix<D>],
    list: &NeighbourList,
    contact: &ContactPairs,
    artificial: Option<(&ArtificialStress, &[Matrix<D>])>,
    monaghan: Option<&Monaghan>,
    hourglass: Option<(&Hourglass, &[Matrix<D>], Real)>,
    out: &mut [Vector<D>],
) {
    let no_stress = (&ArtificialStress::default(), &[][..]);
    let no_hourglass = (&Hourglass::default(), &[][..], 0.0);
    let (p, s, l, c) = (particles, stress, list, contact);
    let (a, hg) = (artificial.unwrap_or(no_stress), hourglass.unwrap_or(no_hourglass));
    let mg = monaghan.copied().unwrap_or_default();
    macro_rules! with {
        ($t:literal, $m:literal, $h:literal) => {
            solid_accelerations_with::<D, K, F, $t, $m, $h>(p, s, l, c, a, &mg, hg, out)
        };
    }
    match (artificial.is_some(), monaghan.is_some(), hourglass.is_some()) {
        (false, false, false) => with!(false, false, false),
        (false, true, false) => with!(false, true, false),
        (true, false, false) => with!(true, false, false),
        (true, true, false) => with!(true, true, false),
        (false, false, true) => with!(false, false, true),
        (false, true, true) => with!(false, true, true),
        (true, false, true) => with!(true, false, true),
        (true, true, true) => with!(true, true, true),
    }
}

/// [`solid_accelerations`] with the artificial stress `sum_j m_j (R_i + R_j) f_ij^n gW`
/// (`TENSILE`), Monaghan's viscosity `-sum_j m_j Pi_ij gW` (`MONAGHAN`) and the hourglass
/// viscosity (`HOURGLASS`) compiled in or out.
#[allow(clippy::too_many_arguments)]
fn solid_accelerations_with<
    const D: usize,
    K: Kernel,
    F: Discretisation,
    const TENSILE: bool,
    const MONAGHAN: bool,
    const HOURGLASS: bool,
>(
    particles: &Particles<D>,
    stress: &[Matrix<D>],
    list: &NeighbourList,
    contact: &ContactPairs,
    (model, r_art): (&ArtificialStress, &[Matrix<D>]),
    monaghan: &Monaghan,
    (hourglass, gradient, half_dt): (&Hourglass, &[Matrix<D>], Real),
    out: &mut [Vector<D>],
) {
    let x = &particles.position;
    let v = &particles.velocity;
    let m = &particles.mass;
    let h = &particles.smoothing_length;
    let th = &particles.thermo;
    let body = &particles.body;
    parallel::for_each_mut(out, |i, o| {
        let (xi, vi, hi, ti) = (x[i], v[i], h[i], th[i]);
        let rho_i = ti.density;
        let sigma_i = stress[i];
        let mut a = Vector::<D>::zeros();
        for &j in list.of(i) {
            let j = j as usize;
            let tj = th[j];
            let x_ij = xi - x[j];
            let h_ij = 0.5 * (hi + h[j]);
            let r2 = x_ij.norm_squared();
            if r2 >= (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij) {
                continue;
            }
            let r = r2.sqrt();
            let g = K::gradient::<D>(&x_ij, r, h_ij);
            if contact.separates(body[i], body[j]) {
                let rho = 0.5 * (rho_i + tj.density);
                let p = contact.pressure(r, rho, 0.5 * (ti.sound_speed + tj.sound_speed));
                a -= g * (m[j] * p * (1.0 / (rho_i * rho_i) + 1.0 / (tj.density * tj.density)));
                continue;
            }
            let (wa, wb) = F::stress_weights(rho_i, tj.density);
            a += (sigma_i * wa + stress[j] * wb) * g * m[j];
            if TENSILE {
                let f = model.factor(K::value::<D>(r, h_ij), K::value::<D>(model.spacing, h_ij));
                a += (r_art[i] + r_art[j]) * g * (m[j] * f);
            }
            if MONAGHAN {
                let pi = pair_pi(monaghan, (vi - v[j]).dot(&x_ij), r2, h_ij, &ti, &tj);
                a -= g * (m[j] * pi);
            }
            if HOURGLASS {
                let v_ij = vi - v[j];
                let x_mid = x_ij - v_ij * half_dt;
                let c = 0.5 * (ti.sound_speed + tj.sound_speed);
                let rho = 0.5 * (rho_i + tj.density);
                let pi = hourglass.pi(&v_ij, &x_mid, &gradient[i], &gradient[j], h_ij, c, rho);
                a -= g * (m[j] * pi);
            }
            if F::MOVING_FRAME_TERM {
                let v_ij = vi - v[j];
                a -= v_ij * (m[j] / tj.density * v_ij.dot(&g));
            }
        }
        *o = a;
    });
}

/// The heating of the hourglass viscosity, `de_i/dt = 1/2 sum_j m_j Pi_ij v_ij . gW`, at the
/// half step where `gradient` (the `L` of [`solid_kinematics`]) was computed, for every
/// particle of `out` (boundary particles included: what their neighbours lose to them is
/// theirs). It is the work the viscosity of [`solid_accelerations`] takes from the motion, so
/// the total energy is conserved, as with Monaghan's viscosity.
pub fn hourglass_heating<const D: usize, K: Kernel>(
    particles: &Particles<D>,
    list: &NeighbourList,
    half_dt: Real,
    contact: &ContactPairs,
    hourglass: &Hourglass,
    gradient: &[Matrix<D>],
    out: &mut [Real],
) {
    let x = &particles.position;
    let v = &particles.velocity;
    let m = &particles.mass;
    let h = &particles.smoothing_length;
    let th = &particles.thermo;
    let body = &particles.body;
    parallel::for_each_mut(out, |i, o| {
        let (xi, vi, hi, ti) = (x[i], v[i], h[i], th[i]);
        let mut power = 0.0;
        for &j in list.of(i) {
            let j = j as usize;
            let v_ij = vi - v[j];
            let x_ij = (xi - x[j]) - v_ij * half_dt;
            let h_ij = 0.5 * (hi + h[j]);
            let r2 = x_ij.norm_squared();
            if r2 >= (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij) || contact.separates(body[i], body[j]) {
                continue;
            }
            let g = K::gradient::<D>(&x_ij, r2.sqrt(), h_ij);
            let c = 0.5 * (ti.sound_speed + th[j].sound_speed);
            let rho = 0.5 * (ti.density + th[j].density);
            let pi = hourglass.pi(&v_ij, &x_ij, &gradient[i], &gradient[j], h_ij, c, rho);
            power += 0.5 * m[j] * pi * v_ij.dot(&g);
        }
        *o = power;
    });
}

/// Calls `f(j, X_ij, |X_ij|^2, h_ij)` for the pairs of particle `i` in the list whose reference
/// and current separations are both inside the kernel's support and that are not in contact:
/// the same pairs whatever the list's skin holds, so that a restarted run repeats the
/// uninterrupted one.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn for_reference_pairs<const D: usize, K: Kernel>(
    particles: &Particles<D>,
    reference: &[Vector<D>],
    list: &NeighbourList,
    contact: &ContactPairs,
    i: usize,
    mut f: impl FnMut(usize, Vector<D>, Real, Real),
) {
    let (x, h, body) = (&particles.position, &particles.smoothing_length, &particles.body);
    for &j in list.of(i) {
        let j = j as usize;
        let big_x = reference[i] - reference[j];
        let h_ij = 0.5 * (h[i] + h[j]);
        let (r2, reach2) = (big_x.norm_squared(), (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij));
        if r2 == 0.0
            || r2 >= reach2
            || (x[i] - x[j]).norm_squared() >= reach2
            || contact.separates(body[i], body[j])
        {
            continue;
        }
        f(j, big_x, r2, h_ij);
    }
}

/// The corrected deformation gradient `F_i = (sum_j V_j x_ji (x) g_ij) (sum_j V_j X_ji (x) g_ij)^-1`
/// from the reference positions `reference` (`X`) to the current ones, with `g_ij` the kernel
/// gradient at the reference separation and `V_j = m_j / rho_j`, over the pairs of
/// [`for_reference_pairs`]; exact for every affine map. Where the reference sum is nearly
/// singular the uncorrected sum is kept.
pub fn deformation_gradient<const D: usize, K: Kernel>(
    particles: &Particles<D>,
    reference: &[Vector<D>],
    list: &NeighbourList,
    contact: &ContactPairs,
    out: &mut [Matrix<D>],
) {
    let (x, m, th) = (&particles.position, &particles.mass, &particles.thermo);
    parallel::for_each_mut(out, |i, o| {
        let mut a = Matrix::<D>::zeros();
        let mut b = Matrix::<D>::zeros();
        for_reference_pairs::<D, K>(particles, reference, list, contact, i, |j, big_x, r2, h_ij| {
            let g = K::gradient::<D>(&big_x, r2.sqrt(), h_ij);
            let v_j = m[j] / th[j].density;
            a += (x[j] - x[i]) * g.transpose() * v_j;
            b -= big_x * g.transpose() * v_j;
        });
        *o = regular_inverse(&b).map_or(a, |inverse| a * inverse);
    });
}

/// The accelerations of the hourglass stiffness of [`crate::hourglass`] for the particles of
/// `out`, from the deformation gradients `gradient` of [`deformation_gradient`]: `a_i = (1/m_i)
/// sum_j f_ij V_i V_j W(X_ij) / |X_ij|^2` over the same pairs.
pub fn hourglass_stiffness<const D: usize, K: Kernel>(
    particles: &Particles<D>,
    reference: &[Vector<D>],
    gradient: &[Matrix<D>],
    list: &NeighbourList,
    contact: &ContactPairs,
    model: &HourglassStiffness,
    out: &mut [Vector<D>],
) {
    let (x, m, th) = (&particles.position, &particles.mass, &particles.thermo);
    parallel::for_each_mut(out, |i, o| {
        let ti = th[i];
        let v_i = m[i] / ti.density;
        let mut force = Vector::<D>::zeros();
        for_reference_pairs::<D, K>(particles, reference, list, contact, i, |j, big_x, r2, h_ij| {
            let tj = th[j];
            let modulus = 0.5 * (ti.density * ti.sound_speed.powi(2) + tj.density * tj.sound_speed.powi(2));
            let weight = v_i * m[j] / tj.density * K::value::<D>(r2.sqrt(), h_ij) / r2;
            force += model.force(&(x[i] - x[j]), &big_x, &gradient[i], &gradient[j], modulus) * weight;
        });
        *o = force / m[i];
    });
}
