//! Axisymmetric (RZ) SPH: the 2D section `(r, z) = (x, y)` of a body of revolution about the y
//! axis, each particle a ring of mass `m = 2 pi r rho A` (`A` its section's area).
//!
//! The equations are those of the planar SPH of the ring density `eta = 2 pi r rho` (Brookshaw
//! 1985; the form of García-Senz, Relaño, Cabezón and Bravo 2009, eqs. 6-10, and of Omang,
//! Børve and Trulsen 2006). With `eta`, the continuity equation in cylindrical coordinates,
//! `d rho/dt = -rho (dv_r/dr + v_r/r + dv_z/dz)`, becomes the planar one,
//! `d eta/dt = -eta div_rz v`, and `r` times the momentum equation becomes
//! `eta dv/dt = div_rz (2 pi r sigma) - 2 pi sigma_tt e_r` (`sigma_tt` the hoop stress). In the
//! conventional formulation's pair form:
//!
//! - continuity: `d rho_i/dt = rho_i sum_j A_j v_ij . gW - rho_i v_r,i / r_i`, with
//!   `A_j = m_j / eta_j` (so the planar conventional sum, plus the hoop divergence `v_r / r`);
//! - velocity gradient of a solid: `L_i = -sum_j A_j v_ij (x) gW` in the (r, z) block and
//!   `L_tt = v_r,i / r_i` (the hoop strain rate, the 3 x 3 tensors' third axis);
//! - momentum: `dv_i/dt = sum_j m_j (s_j Sigma_i / eta_i^2 + Sigma_j / eta_j^2) . gW
//!   - sigma_tt,i / (rho_i r_i) e_r`, `Sigma = 2 pi r sigma` (for a gas `sigma = -(p + q) I`);
//! - energy, compatible with the momentum equation: `de_i/dt = -(1/eta_i^2) Sigma_i :
//!   sum_j s_j m_j v_ij (x) gW + sigma_tt,i v_r,i / (rho_i r_i)`; for a gas
//!   `de_i/dt = (P_i / rho_i^2) (sum_j s_j m_j v_ij . gW / (2 pi r_i) - rho_i v_r,i / r_i)`.
//!
//! Summed over particle pairs, `m_i dv_i/dt` is antisymmetric (`m_i m_j` times `gW`): axial
//! momentum is kept exactly, and the kinetic energy the pairs and the hoop force take is what
//! the energy equation gives back, pair by pair.
//!
//! The axis is the mirror `x = 0` ([`crate::boundary::symmetry`]): a particle near it meets the
//! mirror images of its neighbours, velocity `(-v_r, v_z)`, the shear stress reversed. `eta` is
//! odd in `r` (`2 pi r rho`, `rho` even), so an image counts with the sign `s_j = -1` where it
//! weighs particle `i`'s own stress (and in the energy's matching sum): the image is then the
//! odd, linear continuation of `eta` through the axis, which makes `sum_j s_j m_j gW` the
//! gradient of `eta = 2 pi r rho` there too, and a uniform pressure exerts no force near the
//! axis (the planar part `-(P_i / eta_i^2) grad eta = -p/(rho r) e_r` balances the hoop term).
//! With `s_j = +1` (the image a plain mirror, `eta` even) that gradient is smoothed to zero at
//! the axis and the hoop force `p / (rho r)` there is unbalanced, the axis error García-Senz et
//! al. correct with their own factors. The price of the sign: the pairs of a particle with its
//! neighbours' images keep the energy only to the order of the scheme, not pair by pair
//! (measured in tests/validation_axisymmetric.rs). `A_j = m_j / eta_j` is the same for a
//! particle and its image, so the continuity equation needs no sign.
//!
//! The terms read `eta` and `2 pi r P` from the pair loop's [`Input::thermo`], which the scheme
//! fills with [`ring_view`] at the loop's time, and add what the module's equations sum; the
//! scheme adds the per-particle hoop parts ([`finish_gas_rates`] for a gas; the solid scheme
//! its hoop stress force).
//!
//! # References
//! - Brookshaw L, A method of calculating radiative heat diffusion in particle simulations,
//!   *Proc. Astron. Soc. Aust.* 6 (1985) 207-210.
//! - García-Senz D, Relaño A, Cabezón R M, Bravo E, Axisymmetric smoothed particle
//!   hydrodynamics with self-gravity, *Mon. Not. R. Astron. Soc.* 392 (2009) 346-360.
//! - Omang M, Børve S, Trulsen J, SPH in spherical and cylindrical coordinates, *J. Comput.
//!   Phys.* 213 (2006) 391-412.
//! - Petschek A G, Libersky L D, Cylindrical smoothed particle hydrodynamics, *J. Comput. Phys.*
//!   109 (1993) 76-83.

use std::f64::consts::TAU;

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};
use crate::particles::Thermo;
use crate::types::{Real, Vector};

/// `s_j`: -1 for the image of `j` across the axis (mirrored along x), +1 otherwise.
#[inline(always)]
fn axis_sign<const D: usize>(pair: &Pair<D>) -> Real {
    if pair.mirror & 1 != 0 {
        -1.0
    } else {
        1.0
    }
}

/// `s_j m_j rho_i / rho_j` of a pair, from the ring densities and the radii `r_i`, `r_j > 0`
/// at the loop's time: `s_j eta_i A_j r_j / r_i` with `A_j = m_j / eta_j`.
#[inline(always)]
fn signed_density_ratio_mass<const D: usize>(
    input: &Input<'_, D>,
    own: &Own<D>,
    pair: &Pair<D>,
    r_i: Real,
    r_j: Real,
) -> Real {
    axis_sign(pair) * own.thermo.density * input.m[pair.j] / input.thermo[pair.j].density * r_j / r_i
}

/// The continuity sum `sum_j A_j v_ij . gW` (in `density_rate`), the compatible energy's
/// `sum_j s_j m_j v_ij . gW` (in `pressure_work`) and its hoop part `-sum_j s_j (m_j / rho_j)
/// v_r,i gW_r` (in `hoop_work`) of a gas; [`finish_gas_rates`] makes them the rates.
#[derive(Clone, Copy, Debug, Default)]
pub struct RingDivergence;

impl<const D: usize> PairTerm<D> for RingDivergence {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        let (i, j) = (own.i, pair.j);
        let m = input.m[j];
        let vg = pair.v_ij.dot(&pair.g);
        sum.density_rate += m / input.thermo[j].density * vg;
        sum.pressure_work += axis_sign(pair) * m * vg;
        // `s_j m_j / rho_j = s_j 2 pi r_j A_j`.
        let r_j = radius(&input.x[j], &input.v[j], input.half_dt);
        sum.hoop_work -=
            axis_sign(pair) * TAU * r_j * m / input.thermo[j].density * input.v[i][0] * pair.g[0];
    }
}

/// A gas's momentum equation, `-sum_j m_j (s_j Pi_i / eta_i^2 + Pi_j / eta_j^2) gW` (`Pi = 2 pi
/// r (p + q)`) with the hoop force `(P_i / (rho_i r_i)) G_i e_r`, `G_i = sum_j A_j s_j r_j gW_r`,
/// in one sum: `-sum_j (Pi_i / eta_i^2) s_j m_j (gW - (rho_i / rho_j) gW_r e_r) + m_j (Pi_j /
/// eta_j^2) gW`.
#[derive(Clone, Copy, Debug, Default)]
pub struct RingPressureForce;

impl<const D: usize> PairTerm<D> for RingPressureForce {
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        let (ti, tj) = (own.thermo, input.thermo[pair.j]);
        let own_part = ti.total_pressure() / (ti.density * ti.density);
        let their = tj.total_pressure() / (tj.density * tj.density);
        let (r_i, r_j) = (input.x[own.i][0], input.x[pair.j][0]);
        let ratio = signed_density_ratio_mass(input, own, pair, r_i, r_j);
        *sum -= pair.g * (input.m[pair.j] * (axis_sign(pair) * own_part + their));
        sum[0] += own_part * ratio * pair.g[0];
    }
}

/// A solid's velocity gradient in the (r, z) block, `-sum_j A_j v_ij (x) gW`, summed as
/// `rho_i` times it (the scheme divides by `rho_i`), over the pairs coupled as one continuum;
/// `A_j = m_j / (2 pi r_j rho_j)` from the particles' own state (the solid's loops read the
/// densities, not the ring view). And the sums of the energy equation dual to
/// [`RingStressForce`]: `-sum_j s_j m_j v_ij (x) gW` (in `correction`, which the axisymmetric
/// solid does not otherwise use) and `sum_j s_j (m_j / rho_j) gW_r` (in `hoop_work`): the
/// scheme's energy strain rate is `-(1 / (2 pi r_i rho_i)) sum_j s_j m_j v_ij (x) gW` in the
/// (r, z) block and `G_i v_r,i / r_i` along the hoop, `G_i` the hoop force's.
#[derive(Clone, Copy, Debug, Default)]
pub struct RingGradient;

impl<const D: usize> PairTerm<D> for RingGradient {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        if pair.coupled {
            let j = pair.j;
            let r_j = radius(&input.x[j], &input.v[j], input.half_dt);
            let w = own.thermo.density * input.m[j] / (TAU * r_j * input.thermo[j].density);
            let outer = pair.v_ij * pair.g.transpose();
            sum.gradient -= outer * w;
            let (s, m) = (axis_sign(pair), input.m[j]);
            sum.correction -= outer * (s * m);
            sum.hoop_work += s * m / input.thermo[j].density * pair.g[0];
        }
    }
}

/// A solid's momentum equation, `sum_j m_j (s_j T_i / eta_i^2 + T_j / eta_j^2) . gW`
/// (`T = 2 pi r sigma`; [`Input::stress`] holds `T / eta^2 = sigma / (2 pi r rho^2)`, the image's
/// mirrored) with the hoop force `-(sigma_tt,i / (rho_i r_i)) G_i e_r`, `G_i = sum_j A_j s_j r_j
/// gW_r` ([`Input::hoop`] holds `sigma_tt / (2 pi r rho)`), over the pairs coupled as one
/// continuum.
#[derive(Clone, Copy, Debug, Default)]
pub struct RingStressForce;

impl<const D: usize> PairTerm<D> for RingStressForce {
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if pair.coupled {
            let (s, m) = (axis_sign(pair), input.m[pair.j]);
            let t = own.stress * s + pair.mirrored(input.stress[pair.j]);
            *sum += t * pair.g * m;
            sum[0] -= input.hoop[own.i] * s * m / input.thermo[pair.j].density * pair.g[0];
        }
    }
}

/// The radius a loop at `half_dt` before the current positions places particle `i` at.
#[inline(always)]
pub fn radius<const D: usize>(x: &Vector<D>, v: &Vector<D>, half_dt: Real) -> Real {
    x[0] - v[0] * half_dt
}

/// The state the ring terms read: each particle's `eta = 2 pi r (rho + drho(i))` in place of
/// its density and `2 pi r p`, `2 pi r q` in place of its pressures, at the radii of a loop
/// `half_dt` before the current positions (the sound speed and the energy as they are).
pub fn ring_view<const D: usize>(
    x: &[Vector<D>],
    v: &[Vector<D>],
    thermo: &[Thermo],
    half_dt: Real,
    drho: impl Fn(usize) -> Real,
    out: &mut Vec<Thermo>,
) {
    out.clear();
    out.extend(thermo.iter().enumerate().map(|(i, th)| {
        let ring = TAU * radius(&x[i], &v[i], half_dt);
        Thermo {
            density: ring * (th.density + drho(i)),
            pressure: ring * th.pressure,
            viscous_pressure: ring * th.viscous_pressure,
            ..*th
        }
    }));
}

/// A gas's continuity rate, compatible pressure work and hoop work from [`RingDivergence`]'s
/// sums `(divergence, work, hoop)` at radius `r` with radial velocity `v_r`:
/// `(rho divergence - rho v_r / r, work / (2 pi r), hoop / (2 pi r))`, so that
/// `de/dt = (P / rho^2) work + (P / rho) hoop`.
#[inline]
pub fn finish_gas_rates(
    rho: Real,
    r: Real,
    v_r: Real,
    (divergence, work, hoop): (Real, Real, Real),
) -> (Real, Real, Real) {
    (rho * divergence - rho * v_r / r, work / (TAU * r), hoop / (TAU * r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_expansion_has_its_hoop_divergence() {
        // `v_r = alpha r`: div v = 2 alpha + dv_z/dz; a zero planar sum leaves -rho v_r / r.
        let (rate, work, hoop) = finish_gas_rates(2.0, 0.5, 0.25, (0.0, 0.0, 0.0));
        assert_eq!((rate, work, hoop), (-1.0, 0.0, 0.0));
    }
}
