//! Contact between bodies: which pairs of bodies interact as one continuum and which only
//! through a contact force.
//!
//! Across a `contact` pair of bodies there is no density or stress coupling: each body's
//! continuity equation, velocity gradient and stress divergence see only its own particles.
//! Instead, particles of the two bodies closer than the contact distance `r0` (the particle
//! spacing) repel with the pairwise pressure `P_c = rho_ij c_ij^2 (1 - r / r0)`, applied as
//! `-sum_j m_j P_c (1/rho_i^2 + 1/rho_j^2) gW`. The force is symmetric in the pair and acts along
//! the line of centres, so it conserves linear and angular momentum exactly; it is purely
//! repulsive and vanishes once the bodies separate.
//!
//! # References
//! - Campbell J, Vignjevic R, Libersky L, A contact algorithm for smoothed particle
//!   hydrodynamics, *Comput. Methods Appl. Mech. Engrg.* 184 (2000) 49-65: contact through
//!   kernel-weighted forces between particles of different bodies, with no cross-body continuum
//!   interaction. (Here a penalty pressure stands for their contact potential.)

use crate::kernel::Kernel;
use crate::pair::{Coupling, Input, Own, Pair, PairTerm};
use crate::types::{Real, Vector};

/// Which body pairs are in contact rather than continuum, and the contact distance.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactPairs {
    bodies: usize,
    mask: Vec<bool>,
    /// Contact distance `r0`.
    pub distance: Real,
}

impl ContactPairs {
    /// No contact pairs: every body interacts with every other as one continuum.
    pub fn none() -> Self {
        Self::default()
    }

    /// Contact between each listed pair of body ids, at distance `distance`.
    pub fn new(bodies: usize, pairs: &[(usize, usize)], distance: Real) -> Self {
        let mut mask = vec![false; bodies * bodies];
        for &(a, b) in pairs {
            mask[a * bodies + b] = true;
            mask[b * bodies + a] = true;
        }
        Self { bodies, mask, distance }
    }

    /// Whether any pair is in contact.
    pub fn any(&self) -> bool {
        self.mask.iter().any(|&m| m)
    }

    /// Whether bodies `a` and `b` meet through contact (not as a continuum).
    #[inline(always)]
    pub fn separates(&self, a: i32, b: i32) -> bool {
        a != b && !self.mask.is_empty() && self.mask[a as usize * self.bodies + b as usize]
    }
}

/// The contact force between particles of bodies in contact (the pairs that are not
/// [`Pair::coupled`]): `-sum_j m_j P_c (1/rho_i^2 + 1/rho_j^2) gW`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Contact distance `r0`.
    pub distance: Real,
}

impl ContactForce {
    /// The contact pressure `P_c` at separation `r`, mean density `rho` and mean sound speed `c`.
    #[inline(always)]
    pub fn pressure(&self, r: Real, rho: Real, c: Real) -> Real {
        if r < self.distance {
            rho * c * c * (1.0 - r / self.distance)
        } else {
            0.0
        }
    }
}

impl<const D: usize> PairTerm<D> for ContactForce {
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if !pair.coupled {
            let (ti, tj) = (own.thermo, input.thermo[pair.j]);
            let rho = 0.5 * (ti.density + tj.density);
            let p = self.pressure(pair.r, rho, 0.5 * (ti.sound_speed + tj.sound_speed));
            *sum -= pair.g
                * (input.m[pair.j] * p * (1.0 / (ti.density * ti.density) + 1.0 / (tj.density * tj.density)));
        }
    }
}

impl Coupling for ContactPairs {
    #[inline(always)]
    fn coupled(&self, _i: usize, body_i: i32, body: &[i32], j: usize) -> bool {
        !self.separates(body_i, body[j])
    }
}
