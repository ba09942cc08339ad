//! The reference configuration of a solid: the initial positions `X`, the pairs that are
//! neighbours in it, and the deformation gradient `F` from it to the current positions. The
//! hourglass stiffness ([`crate::hourglass::HourglassStiffness`]) measures each pair's departure
//! from `F`; a total-Lagrangian scheme would build its whole kinematics on it.

use crate::contact::ContactPairs;
use crate::gradient_correction::regular_inverse;
use crate::hourglass::HourglassStiffness;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::parallel;
use crate::particles::Particles;
use crate::types::{Matrix, Real, Vector};

/// A separation as the pair loops see it: the nearest image where the space is periodic.
#[inline(always)]
fn separation<const D: usize>(particles: &Particles<D>, d: Vector<D>) -> Vector<D> {
    match &particles.periodic {
        None => d,
        Some(b) => b.image(d),
    }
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
        let big_x = separation(particles, reference[i] - reference[j]);
        let h_ij = 0.5 * (h[i] + h[j]);
        let (r2, reach2) = (big_x.norm_squared(), (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij));
        if r2 == 0.0
            || r2 >= reach2
            || separation(particles, x[i] - x[j]).norm_squared() >= reach2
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
/// `for_reference_pairs`; exact for every affine map. Where the reference sum is nearly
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
            a += separation(particles, x[j] - x[i]) * g.transpose() * v_j;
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
            let modulus = HourglassStiffness::modulus(&ti, &tj);
            let weight = v_i * m[j] / tj.density * K::value::<D>(r2.sqrt(), h_ij) / r2;
            let x_ij = separation(particles, x[i] - x[j]);
            force += model.force(&x_ij, &big_x, &gradient[i], &gradient[j], modulus) * weight;
        });
        *o = force / m[i];
    });
}
