//! Total-Lagrangian SPH: the scheme of `simulation.formulation = "total-lagrangian"`.
//!
//! The kernel and its gradient are taken on the reference configuration `X`: each particle keeps
//! the neighbours it had there (a fixed list, rebuilt only when the reference is), so a lattice
//! under tension cannot regroup into pairs: the tensile instability of the Eulerian-kernel
//! formulations has no pairs to act on (Belytschko et al. 2000). With `V0_j = m_j / rho0_j`,
//! `g_ij = grad_X W(X_i - X_j, h_ij)` and the correction `B_i = sum_j V0_j (X_j - X_i) (x) g_ij`
//! (constant while the reference holds; exact gradients of linear fields, Bonet and Lok 1999):
//!
//! - deformation gradient `F_i = sum_j V0_j (x_j - x_i) (x) g_ij B_i^-1` and its rate
//!   `dF_i/dt = sum_j V0_j (v_j - v_i) (x) g_ij B_i^-1` (Vignjevic et al. 2006), computed as
//!   `F_i = I + (sum_j V0_j (x_j - x_i) (x) g_ij - B_i) B_i^+` with the pseudo-inverse `B^+`:
//!   the same where `B_i` is regular, and `F = I` in the reference even for a particle whose
//!   neighbours do not span the space;
//! - velocity gradient `L_i = dF_i/dt F_i^-1`, at the half step (`F` there from `x - dt/2 v`),
//!   so the strength models (Jaumann hypoelastic, J2 radial return) update the Cauchy deviator
//!   `S` from `L` as in the other formulations, with the same case keys;
//! - density `rho_i = rho0_i / det F_i` (mass conservation exactly, no continuity equation);
//! - first Piola-Kirchhoff stress `P_i = J_i sigma_i F_i^-T`, `sigma = S - (p + q) I`;
//! - momentum `dv_i/dt = (1 / rho0_i) sum_j V0_j (P_i B_i^-T + P_j B_j^-T) g_ij`, pairwise
//!   antisymmetric (linear momentum to round-off);
//! - energy: `P : dF/dt / rho0 = sigma : L / rho`, the same deviatoric power and time-centred
//!   pressure work as the other solid schemes.
//!
//! Large deformation: when a particle's Green strain `E = (F^T F - I) / 2` passes
//! `simulation.rereference_strain` (Frobenius norm), the configuration at the end of that step
//! becomes the reference before the next one (`X = x`, `rho0 = rho`, `F = I`, the list
//! rebuilt). The stress is the Cauchy stress, which a change of reference leaves as it is.
//!
//! What stays on the current configuration, through the simulation's neighbour list: contact
//! between bodies, Monaghan's viscosity (with its heating) and XSPH, as in the other
//! formulations, and the walls. Ganzenmüller's hourglass stiffness acts on the reference pairs
//! with this scheme's `F`. The other options of the updated-Lagrangian solids (artificial stress,
//! the hourglass viscosity) are refused by the case check: the first has no instability to act on
//! here, the second is a term of `L` in the Eulerian-kernel form. The gradient correction is
//! always on (`B_i` above).
//!
//! # References
//! - Vignjevic R, Reveles J R, Campbell J, SPH in a total Lagrangian formalism, *CMES* 14 (2006)
//!   181-198.
//! - Belytschko T, Guo Y, Liu W K, Xiao S P, A unified stability analysis of meshless particle
//!   methods, *Int. J. Numer. Meth. Engng.* 48 (2000) 1359-1400.
//! - Ganzenmüller G C, An hourglass control algorithm for Lagrangian smooth particle
//!   hydrodynamics, *Comput. Methods Appl. Mech. Engrg.* 286 (2015) 87-106.

use std::marker::PhantomData;

use super::solid::{Core, Scratch, SolidSetup};
use super::{Kinematics, Scheme};
use crate::contact::{ContactForce, ContactPairs};
use crate::gradient_correction::spectral_norm;
use crate::hourglass::HourglassStiffness;
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourList, NeighbourSearch, PairSupport};
use crate::pair::{self, Input, PairTerm, Rates};
use crate::parallel;
use crate::particles::Particles;
use crate::settings::Settings;
use crate::state::SolidState;
use crate::strength::Tensor;
use crate::terms::MaxSpeed;
use crate::types::{block, padded, Matrix, Real, Vector};

/// The reference configuration: its pairs and what each particle keeps from it.
#[derive(Clone, Debug)]
struct Reference<const D: usize> {
    /// The pairs closer than their support `K h_ij` in the reference positions (the list has no
    /// skin: it is never updated, only rebuilt with the reference).
    search: NeighbourSearch<D>,
    /// `B_i`.
    correction: Vec<Matrix<D>>,
    /// `B_i^+`, the pseudo-inverse of `B_i` (its inverse wherever the reference neighbours span
    /// the space, as they do for every lattice particle, corners included).
    inverse: Vec<Matrix<D>>,
    /// `V0_i = m_i / rho0_i`.
    volume: Vec<Real>,
    /// How much `B_i^+` amplifies the kernel gradient (its spectral norm): the stable step
    /// shrinks by its square root. Constant while the reference holds.
    gain: Vec<Real>,
}

/// What the scheme keeps per particle between its stages.
#[derive(Clone, Debug)]
struct Deformation<const D: usize> {
    /// `F_i` at the current positions.
    f: Vec<Matrix<D>>,
    /// `P_i B_i^-T`, the stress the momentum loop reads.
    piola: Vec<Matrix<D>>,
}

/// The total-Lagrangian scheme with the current-configuration loops' terms `R` (rates) and `A`
/// (forces).
#[derive(Clone)]
pub struct TotalLagrangian<const D: usize, K, R, A> {
    core: Core<D>,
    reference: Reference<D>,
    deformation: Deformation<D>,
    rates: R,
    forces: A,
    /// Whether a term needs the current configuration's pairs (contact between bodies,
    /// Monaghan's viscosity); without one the two loops over the simulation's list are skipped,
    /// and the largest relative speed comes from the reference pairs alone.
    current: bool,
    _kernel: PhantomData<K>,
}

/// Builds the total-Lagrangian scheme for `particles`: the reference is `setup.reference` with
/// the densities `setup.state.reference_density` (the current densities where that is empty: a
/// new run).
pub fn build<const D: usize, K: Kernel>(
    mut setup: SolidSetup<D>,
    settings: &Settings,
    particles: &Particles<D>,
) -> Box<dyn Scheme<D>> {
    let n = particles.len();
    if setup.state.reference_density.len() != n {
        setup.state.reference_density = particles.thermo.iter().map(|t| t.density).collect();
    }
    if setup.reference.len() != n {
        setup.reference = particles.position.clone();
    }
    let reference =
        Reference::build::<K>(particles, &setup.reference, &setup.state.reference_density, &setup.contact);
    let (monaghan, switched) = super::monaghan_terms(settings);
    let core = Core {
        scratch: Scratch::new(n, false),
        setup,
        settings: *settings,
        kinematics: vec![Kinematics::default(); n],
        stable_dt: vec![Real::INFINITY; n],
    };
    let contact = ContactForce { distance: core.setup.contact.distance };
    let deformation =
        Deformation { f: vec![Matrix::<D>::identity(); n], piola: vec![Matrix::<D>::zeros(); n] };
    let current = core.setup.contact.any() || monaghan.is_some() || switched.is_some();
    Box::new(TotalLagrangian::<D, K, _, _> {
        core,
        reference,
        deformation,
        rates: (MaxSpeed, monaghan, switched),
        forces: (contact, monaghan, switched),
        current,
        _kernel: PhantomData,
    })
}

impl<const D: usize> Reference<D> {
    /// The reference of positions `x0` and densities `rho0`: its pairs, volumes and `B^-1`.
    fn build<K: Kernel>(
        particles: &Particles<D>,
        x0: &[Vector<D>],
        rho0: &[Real],
        contact: &ContactPairs,
    ) -> Self {
        let h = &particles.smoothing_length;
        let largest = h.iter().cloned().fold(0.0, Real::max);
        let mut search = NeighbourSearch::new((K::SUPPORT * largest).max(Real::MIN_POSITIVE), 0.0);
        search.build_per_pair(x0, x0.len(), PairSupport { h, support_factor: K::SUPPORT, ids: &[] });
        let volume: Vec<Real> = particles.mass.iter().zip(rho0).map(|(m, rho)| m / rho).collect();
        let n = x0.len();
        let mut reference = Self {
            search,
            correction: vec![],
            inverse: vec![Matrix::<D>::zeros(); n],
            volume,
            gain: vec![1.0; n],
        };
        let mut correction = vec![Matrix::<D>::zeros(); n];
        parallel::for_each_mut(&mut correction, |i, b| {
            reference.for_pairs::<K>(particles, x0, contact, i, |j, g| {
                *b += (x0[j] - x0[i]) * g.transpose() * reference.volume[j];
            });
        });
        parallel::for_each_mut(&mut reference.inverse, |i, out| *out = pseudo_inverse(&correction[i]));
        parallel::for_each_mut(&mut reference.gain, |i, g| *g = spectral_norm(&reference.inverse[i]));
        reference.correction = correction;
        reference
    }

    /// Particle `i`'s sums over its reference pairs at positions `x` and velocities `v`:
    /// `sum_j V0_j (x_j - x_i) (x) g_ij`, `sum_j V0_j (v_j - v_i) (x) g_ij` and the largest
    /// `|v_ij|^2`.
    #[inline(always)]
    fn sums<K: Kernel>(
        &self,
        particles: &Particles<D>,
        x0: &[Vector<D>],
        contact: &ContactPairs,
        i: usize,
    ) -> (Matrix<D>, Matrix<D>, Real) {
        let (x, v) = (&particles.position, &particles.velocity);
        let (mut a, mut rate, mut speed2) = (Matrix::<D>::zeros(), Matrix::<D>::zeros(), 0.0 as Real);
        self.for_pairs::<K>(particles, x0, contact, i, |j, g| {
            let v_ji = v[j] - v[i];
            a += (x[j] - x[i]) * g.transpose() * self.volume[j];
            rate += v_ji * g.transpose() * self.volume[j];
            speed2 = speed2.max(v_ji.norm_squared());
        });
        (a, rate, speed2)
    }

    /// `F_i = I + (a - B_i) B_i^+` from the first of [`Reference::sums`].
    #[inline(always)]
    fn deformation(&self, i: usize, a: &Matrix<D>) -> Matrix<D> {
        Matrix::<D>::identity() + (a - self.correction[i]) * self.inverse[i]
    }

    /// Calls `f(j, g_ij)` for each reference pair of `i` that is one continuum (not two bodies in
    /// contact), `g_ij` the kernel gradient at the reference separation.
    #[inline(always)]
    fn for_pairs<K: Kernel>(
        &self,
        particles: &Particles<D>,
        x0: &[Vector<D>],
        contact: &ContactPairs,
        i: usize,
        mut f: impl FnMut(usize, Vector<D>),
    ) {
        let (h, body) = (&particles.smoothing_length, &particles.body);
        for &j in self.search.list().of(i) {
            let j = j as usize;
            if contact.separates(body[i], body[j]) {
                continue;
            }
            let big_x = x0[i] - x0[j];
            let r = big_x.norm();
            f(j, K::gradient::<D>(&big_x, r, 0.5 * (h[i] + h[j])));
        }
    }
}

/// Singular values of `B` below this are taken as zero by [`pseudo_inverse`]: `B` is the
/// identity for a full support and its smallest singular value about 0.3 at a lattice corner
/// (cubic spline, h = 1.3 dx to 2 dx), so only a direction with no reference neighbours at all
/// falls below it.
const SINGULAR_VALUE_FLOOR: Real = 1e-3;

/// The Moore-Penrose pseudo-inverse of `b` (through its 3 x 3 padding with ones).
fn pseudo_inverse<const D: usize>(b: &Matrix<D>) -> Matrix<D> {
    block(&padded(b).pseudo_inverse(SINGULAR_VALUE_FLOOR).unwrap_or_else(|_| nalgebra::Matrix3::zeros()))
}

/// `J sigma F^-T` ([`crate::strength::first_piola`]) for the `D x D` block of the Cauchy stress
/// `sigma` (3 x 3): plane and uniaxial strain keep `F_zz = 1`, so the block is all the momentum
/// equation reads; `sigma`'s block itself where `F` is singular.
#[inline]
fn first_piola<const D: usize>(sigma: &Tensor, f: &Matrix<D>) -> Matrix<D> {
    block(&crate::strength::first_piola(sigma, &padded(f)).unwrap_or(*sigma))
}

/// The largest Frobenius norm of the Green strain `(F^T F - I) / 2` over `f`.
fn largest_green_strain<const D: usize>(f: &[Matrix<D>]) -> Real {
    parallel::max_of(f.len(), |i| ((f[i].transpose() * f[i] - Matrix::<D>::identity()) * 0.5).norm())
}

impl<const D: usize, K: Kernel, R: PairTerm<D>, A: PairTerm<D>> TotalLagrangian<D, K, R, A> {
    /// `F_i` at the current positions of every particle (into the scheme's arrays).
    fn deformation_gradients(&mut self, particles: &Particles<D>) {
        let (x0, contact) = (&self.core.setup.reference, &self.core.setup.contact);
        let reference = &self.reference;
        parallel::for_each_mut(&mut self.deformation.f, |i, out| {
            *out = reference.deformation(i, &reference.sums::<K>(particles, x0, contact, i).0);
        });
    }

    /// Ganzenmüller's hourglass stiffness on the reference pairs, with this scheme's `F`, into
    /// the scratch the solid core adds and accounts for.
    fn hourglass_stiffness(&mut self, particles: &Particles<D>) {
        let Some(model) = self.core.settings.hourglass_stiffness else { return };
        let (x0, contact) = (&self.core.setup.reference, &self.core.setup.contact);
        let (reference, f) = (&self.reference, &self.deformation.f);
        let (x, h, th) = (&particles.position, &particles.smoothing_length, &particles.thermo);
        let out = &mut self.core.scratch.hourglass_acceleration[..particles.active];
        parallel::for_each_mut(out, |i, o| {
            let ti = th[i];
            let mut force = Vector::<D>::zeros();
            for &j in reference.search.list().of(i) {
                let j = j as usize;
                if contact.separates(particles.body[i], particles.body[j]) {
                    continue;
                }
                let tj = th[j];
                let big_x = x0[i] - x0[j];
                let r2 = big_x.norm_squared();
                let modulus = HourglassStiffness::modulus(&ti, &tj);
                let weight =
                    reference.volume[i] * reference.volume[j] * K::value::<D>(r2.sqrt(), 0.5 * (h[i] + h[j]))
                        / r2;
                force += model.force(&(x[i] - x[j]), &big_x, &f[i], &f[j], modulus) * weight;
            }
            *o = force / particles.mass[i];
        });
    }

    /// Makes the current configuration the reference where some particle's Green strain has
    /// passed the threshold.
    fn renew_reference_if_strained(&mut self, particles: &Particles<D>) {
        let limit = self.core.settings.rereference_strain;
        if !(largest_green_strain(&self.deformation.f) > limit) {
            return;
        }
        let setup = &mut self.core.setup;
        setup.reference.clone_from(&particles.position);
        setup.state.reference_density.clear();
        setup.state.reference_density.extend(particles.thermo.iter().map(|t| t.density));
        self.reference = Reference::build::<K>(
            particles,
            &setup.reference,
            &setup.state.reference_density,
            &setup.contact,
        );
        self.deformation.f.fill(Matrix::<D>::identity());
    }
}

impl<const D: usize, K: Kernel, R: PairTerm<D>, A: PairTerm<D>> Scheme<D> for TotalLagrangian<D, K, R, A> {
    fn boxed_clone(&self) -> Box<dyn Scheme<D>> {
        Box::new(self.clone())
    }

    /// The particles stay where they are: the loops run over the reference configuration's
    /// pairs, whose order as built stays local however the body deforms (and the reference
    /// list would have to be renumbered with them).
    fn permute(&mut self, _order: &[usize]) -> bool {
        false
    }

    fn evolving(&self) -> usize {
        self.core.kinematics.len()
    }

    fn before_kick(&mut self, particles: &Particles<D>, kick: Real) {
        self.core.before_kick(particles, kick);
        // Here rather than at the end of the last step, so that a restart folder written after
        // that step holds the reference its accelerations were computed on.
        self.renew_reference_if_strained(particles);
    }

    fn chained_loops(&self) -> usize {
        self.core.chained_loops()
    }

    fn drift(&mut self, particles: &Particles<D>, list: &NeighbourList, out: &mut [Vector<D>]) -> bool {
        let Some(xsph) = &self.core.settings.xsph else { return false };
        pair::drift::<D, K, _, _>(&Input::of(particles, 0.0), list, &self.core.setup.contact, xsph, out);
        true
    }

    fn rates(&mut self, particles: &Particles<D>, list: &NeighbourList, half_dt: Real, _h_cap: &[Real]) {
        // The current configuration's terms: the largest relative speed, viscous heating.
        let input = Input::of(particles, half_dt);
        let core = &mut self.core;
        let collect = |_: usize, s: Rates<D>, k: &mut Kinematics| {
            *k = Kinematics {
                density_rate: 0.0,
                max_relative_speed: s.max_speed2.sqrt(),
                pair_energy_rate: s.energy,
                pressure_work: 0.0,
                hoop_work: 0.0,
                gradient_gain: 1.0,
            };
        };
        if self.current {
            let (contact, rows) = (&core.setup.contact, &mut core.kinematics[..]);
            pair::rates::<D, K, _, _, _>(&input, list, contact, &self.rates, rows, &collect);
        } else {
            core.kinematics.fill(Kinematics::default());
        }
        // The reference pairs: F at x^{n+1} and at the half step, dF/dt, L, and rho0 / det F.
        let (x0, contact) = (&core.setup.reference, &core.setup.contact);
        let rho0 = &core.setup.state.reference_density;
        let reference = &self.reference;
        let th = &particles.thermo;
        parallel::for_each_mut3(
            &mut core.kinematics[..],
            &mut core.scratch.gradient[..],
            &mut self.deformation.f[..],
            |i, k, l, f| {
                let (a, rate, speed2) = reference.sums::<K>(particles, x0, contact, i);
                *f = reference.deformation(i, &a);
                let f_dot = rate * reference.inverse[i];
                let f_half = *f - f_dot * half_dt;
                *l = f_half.try_inverse().map_or(f_dot, |inverse| f_dot * inverse);
                let rho = th[i].density;
                k.density_rate = if half_dt > 0.0 {
                    (rho0[i] / padded(f).determinant() - rho) / (2.0 * half_dt)
                } else {
                    -rho * l.trace()
                };
                k.max_relative_speed = k.max_relative_speed.max(speed2.sqrt());
                k.gradient_gain = reference.gain[i];
            },
        );
    }

    fn kinematics(&self) -> &[Kinematics] {
        &self.core.kinematics
    }

    fn update(&mut self, particles: &mut Particles<D>, dt: Real, h_cap: &[Real]) -> Real {
        let factor = self.rates.signal_factor() + self.forces.signal_factor();
        self.core.update(particles, dt, factor, h_cap)
    }

    fn forces(
        &mut self,
        particles: &Particles<D>,
        list: &NeighbourList,
        half_dt: Real,
        out: &mut [Vector<D>],
    ) {
        // P_i B_i^-T from the stress at x^{n+1} and the F the rates found there.
        let (th, state) = (&particles.thermo, &self.core.setup.state);
        let (f, inverse) = (&self.deformation.f, &self.reference.inverse);
        parallel::for_each_mut(&mut self.deformation.piola, |i, t| {
            let sigma = state.acting_deviatoric(i) - Tensor::identity() * th[i].total_pressure();
            *t = first_piola(&sigma, &f[i]) * inverse[i].transpose();
        });
        // The current configuration's terms (contact, viscosity) ...
        if self.current {
            let input = Input::of(particles, half_dt);
            pair::forces::<D, K, _, _>(&input, list, &self.core.setup.contact, &self.forces, out);
        } else {
            out.fill(Vector::<D>::zeros());
        }
        // ... and the stress divergence on the reference pairs.
        let (x0, contact) = (&self.core.setup.reference, &self.core.setup.contact);
        let rho0 = &self.core.setup.state.reference_density;
        let (reference, piola) = (&self.reference, &self.deformation.piola);
        parallel::for_each_mut(out, |i, a| {
            let mut sum = Vector::<D>::zeros();
            reference.for_pairs::<K>(particles, x0, contact, i, |j, g| {
                sum += (piola[i] + piola[j]) * g * reference.volume[j];
            });
            *a += sum / rho0[i];
        });
        if self.core.settings.hourglass_stiffness.is_some() {
            self.hourglass_stiffness(particles);
            self.core.add_hourglass_stiffness(out);
        }
    }

    fn start_step(&mut self, particles: &Particles<D>) -> Real {
        let factor = self.rates.signal_factor() + self.forces.signal_factor();
        self.core.start_step(particles, factor)
    }

    fn stable_steps(&self) -> &[Real] {
        &self.core.stable_dt
    }

    fn resumed(&mut self, particles: &Particles<D>, _list: &NeighbourList) {
        // F and the hourglass stiffness's part of a^n depend on positions only.
        self.deformation_gradients(particles);
        self.hourglass_stiffness(particles);
    }

    fn solid(&self) -> Option<&SolidState> {
        Some(&self.core.setup.state)
    }

    fn solid_mut(&mut self) -> Option<(&mut SolidState, &mut [Vector<D>])> {
        let setup = &mut self.core.setup;
        Some((&mut setup.state, &mut setup.reference))
    }

    fn reference(&self) -> &[Vector<D>] {
        &self.core.setup.reference
    }

    fn contact(&self) -> Option<&ContactPairs> {
        Some(&self.core.setup.contact)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `P = J sigma F^-T` on the `D x D` block: a 2D stretch `F = diag(2, 1)` gives `J = 2`,
    /// `P_xx = sigma_xx` and `P_yy = 2 sigma_yy`.
    #[test]
    fn the_first_piola_stress_of_a_plane_stretch() {
        let f = Matrix::<2>::new(2.0, 0.0, 0.0, 1.0);
        let sigma = Tensor::from_diagonal(&nalgebra::Vector3::new(3.0, 5.0, 7.0));
        let p = first_piola(&sigma, &f);
        assert_eq!((p[(0, 0)], p[(1, 1)], p[(0, 1)]), (3.0, 10.0, 0.0));
    }

    /// The Green strain of a 10% stretch is `(1.1^2 - 1) / 2 = 0.105`.
    #[test]
    fn the_green_strain_of_a_stretch() {
        let f = vec![Matrix::<2>::identity(), Matrix::<2>::new(1.1, 0.0, 0.0, 1.0)];
        assert!((largest_green_strain(&f) - 0.105).abs() < 1e-12);
    }
}
