//! The checks of a running simulation: the energy guard and the instability checks.

use crate::error::Instability;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::settings::EnergyGuard;
use crate::types::Real;

use super::Simulation;

impl<const D: usize, K: Kernel, F: Discretisation> Simulation<D, K, F> {
    /// The energy guard of this state, if [`Settings::energy_growth_limit`] asks for one and the
    /// scene allows it (boundary particles at rest, some energy to measure growth against).
    pub(super) fn new_energy_guard(&self) -> Option<EnergyGuard> {
        let limit = self.settings.energy_growth_limit?;
        let p = &self.particles;
        if p.velocity[p.active..].iter().any(|v| v.norm_squared() > 0.0) {
            return None;
        }
        let half = 0.5 * self.last_dt;
        let held = self.held_internal_energy();
        let (mut initial, mut scale) = (held, held.abs());
        for i in self.order.slots_in_id_order(p.active) {
            let kinetic = 0.5 * p.mass[i] * (p.velocity[i] + p.acceleration[i] * half).norm_squared();
            let internal = p.mass[i] * p.thermo[i].internal_energy;
            initial += kinetic + internal;
            scale += kinetic + internal.abs();
        }
        (scale > 0.0 && scale.is_finite()).then_some(EnergyGuard { initial, scale, limit })
    }

    /// The internal energy `sum m e` of the evolving boundary particles (a solid's clamp stores
    /// strain energy), serially in particle order.
    pub(super) fn held_internal_energy(&self) -> Real {
        let p = &self.particles;
        (p.active..self.scheme.evolving())
            .filter(|&i| self.counted(i))
            .map(|i| p.mass[i] * p.thermo[i].internal_energy)
            .sum()
    }
    /// Stops the run at the first particle whose state is not physical. In a split run every
    /// process takes part in every check and they all stop with the same error.
    pub(super) fn check(&self, step: u64) -> Result<(), Instability> {
        let p = &self.particles;
        let collective = self.domain.as_ref().map(|d| d.collective.as_ref());
        let stop =
            |particle: usize, reason: String| Err(Instability { step, time: self.time, particle, reason });
        // The bad particle of smallest id, whatever the storage order.
        let bad = self.order.slots_in_id_order(p.active).filter(|&i| self.counted(i)).find(|&i| {
            let th = &p.thermo[i];
            !(th.density > 0.0)
                || !th.internal_energy.is_finite()
                || !th.pressure.is_finite()
                || !p.acceleration[i].iter().all(|a| a.is_finite())
                || !p.position[i].iter().all(|a| a.is_finite())
        });
        let describe = |i: usize| {
            let th = &p.thermo[i];
            format!(
                "density {:e}, internal energy {:e}, pressure {:e}, position {:?}",
                th.density,
                th.internal_energy,
                th.pressure,
                p.position[i].as_slice()
            )
        };
        match (collective, bad) {
            (None, Some(i)) => return stop(self.global_id(i), describe(i)),
            (None, None) => {}
            (Some(c), _) => {
                let key = bad.map_or(u64::MAX, |i| self.global_id(i) as u64);
                let first = c.min_key(key);
                if first != u64::MAX {
                    let reason = c.share(bad.filter(|_| key == first).map(describe));
                    return stop(first as usize, reason);
                }
            }
        }
        if let Some(guard) = self.energy_guard {
            // Serial, in particle order: the step it stops at does not depend on the threads.
            let half = 0.5 * self.last_dt;
            // In id order, so that neither does the storage order.
            let (mut energy, mut fastest, mut top) = (self.held_internal_energy(), 0, -1.0);
            for i in self.order.slots_in_id_order(p.active).filter(|&i| self.counted(i)) {
                let v2 = (p.velocity[i] + p.acceleration[i] * half).norm_squared();
                energy += p.mass[i] * (0.5 * v2 + p.thermo[i].internal_energy);
                if v2 > top {
                    (fastest, top) = (self.global_id(i), v2);
                }
            }
            if let Some(c) = collective {
                energy = c.sum(energy);
                let largest = c.max(top);
                fastest = c.min_key(if top == largest { fastest as u64 } else { u64::MAX }) as usize;
                top = largest;
            }
            let growth = (energy - guard.initial) / guard.scale;
            if growth > guard.limit {
                return stop(
                    fastest,
                    format!(
                        "the total energy grew by {:.0}% of its initial scale {:.4e} (the limit, \
                         simulation.energy_growth_limit, is {}%): the step is too long for this \
                         scene (lower simulation.courant) or the formulation is unstable here; \
                         this is the fastest particle, at speed {:.4e}",
                        100.0 * growth,
                        guard.scale,
                        100.0 * guard.limit,
                        top.sqrt()
                    ),
                );
            }
        }
        if let Some(limit) = self.settings.pairing_limit {
            let mut closest = self.closest_owned_pair();
            if let Some(c) = collective {
                let ratio = closest.map_or(Real::INFINITY, |c| c.ratio);
                let least = c.min(ratio);
                let key = closest
                    .filter(|_| ratio == least)
                    .map_or(u64::MAX, |c| ((c.i as u64) << 32) | c.j as u64);
                let key = c.min_key(key);
                closest = (key != u64::MAX).then_some(crate::pairing::ClosestPair {
                    ratio: least,
                    i: (key >> 32) as usize,
                    j: (key & 0xffff_ffff) as usize,
                });
            }
            if let Some(c) = closest.filter(|c| c.ratio < limit) {
                return stop(
                    c.i,
                    format!(
                        "particles {} and {} are {:.3} of their local spacing apart (the limit, \
                         simulation.pairing_limit, is {limit}): the lattice has paired (the \
                         tensile instability) or particles passed through each other",
                        c.i, c.j, c.ratio
                    ),
                );
            }
        }
        if let Some(b) = p.periodic {
            // Agreed over the ranks of a split run: the largest radius, and the particle of the
            // largest h (whose support set it) of smallest id among the ranks that have it.
            let own = self.search.radius();
            let radius = collective.map_or(own, |c| c.max(own));
            if 2.0 * radius >= b.shortest_length() {
                let slot = (0..p.active)
                    .filter(|&i| self.counted(i))
                    .max_by(|&a, &b| p.smoothing_length[a].total_cmp(&p.smoothing_length[b]));
                let mut particle = slot.map_or(0, |s| self.global_id(s));
                if let Some(c) = collective {
                    let key = if own == radius && slot.is_some() { particle as u64 } else { u64::MAX };
                    particle = c.min_key(key).min(usize::MAX as u64) as usize;
                }
                return stop(
                    particle,
                    format!(
                        "the neighbour search radius {radius:e} (the largest kernel support plus the \
                         skin) has grown past half the shortest periodic length {:e}: a pair would \
                         meet through two images; this particle has the largest smoothing length",
                        b.shortest_length()
                    ),
                );
            }
        }
        let any_active = self.domain.as_ref().map_or(p.active > 0, |d| d.active > 0);
        if any_active && !(self.next_dt > DT_COLLAPSE * self.initial_dt && self.next_dt.is_finite()) {
            let stable = self.scheme.stable_steps();
            let slot = (self.order.slots_in_id_order(stable.len()))
                .filter(|&i| self.counted(i))
                .min_by(|&a, &b| stable[a].total_cmp(&stable[b]));
            let mut particle = slot.map_or(0, |slot| self.global_id(slot));
            if let Some(c) = collective {
                let own = slot.map_or(Real::INFINITY, |s| stable[s]);
                let least = c.min(own);
                let key = if own == least && slot.is_some() { particle as u64 } else { u64::MAX };
                particle = c.min_key(key).min(usize::MAX as u64) as usize;
            }
            return stop(
                particle,
                format!(
                    "the stable time step collapsed to {:e} (the first step was {:e}); this particle sets it",
                    self.next_dt, self.initial_dt
                ),
            );
        }
        Ok(())
    }

    /// The closest pair whose first particle counts here ([`Simulation::counted`]), named by the
    /// ids the outputs use.
    pub(super) fn closest_owned_pair(&self) -> Option<crate::pairing::ClosestPair> {
        if self.domain.is_none() {
            return self.closest_pair();
        }
        let counted: Vec<bool> = (0..self.particles.len()).map(|i| self.counted(i)).collect();
        let c = crate::pairing::closest_pair_among(
            &self.particles,
            self.search.list(),
            self.scheme.contact(),
            &counted,
        )?;
        let (i, j) = (self.global_id(c.i), self.global_id(c.j));
        Some(crate::pairing::ClosestPair { i: i.min(j), j: i.max(j), ..c })
    }
}

/// A stable step below this fraction of the first one stops the run as unstable.
pub const DT_COLLAPSE: Real = 1e-6;
