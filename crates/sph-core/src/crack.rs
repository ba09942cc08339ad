//! Cracks: where two failed particles meet, the material has come apart. The solid scheme's
//! pair loops treat such a pair as two bodies in contact ([`crate::contact`]): no continuity,
//! velocity-gradient or stress coupling, so the pair carries no tension, and the contact force
//! keeps the two from passing through each other where they are pushed together again (from
//! half the smallest spacing, `scene::CRACK_CONTACT`, in a scene without contact pairs).
//!
//! A pair decouples when **both** of its particles have failed (damage 1), not either. A failed
//! particle keeps its compressive pressure ([`crate::damage::Failure`]); decoupling every pair
//! of it would leave it with the contact force alone, so that one particle failed early among
//! intact ones (a weak flaw, a first particle of a spall plane) would be a hole in the
//! continuum, and a crushed region (Johnson-Cook damage under impact) a heap held together by
//! penalty forces. The crack is the surface between failed particles: where intact material
//! meets a failed particle, that particle's own stress already carries no tension and no shear.
//! (Spheral decouples in proportion to the larger damage of the pair; Benz and Asphaug do not
//! decouple pairs at all, and let the damaged stress alone carry the crack.)

use crate::contact::ContactPairs;
use crate::pair::Coupling;
use crate::types::Real;

/// The bodies' contact pairs, and pairs of failed particles as if they were in contact.
#[derive(Clone, Copy, Debug)]
pub struct Cracks<'a> {
    contact: &'a ContactPairs,
    /// The particles' rows of variables, `width` values a row, the damage at `slot`; empty in
    /// a scene without damage.
    rows: &'a [Real],
    width: usize,
    slot: usize,
}

impl<'a> Cracks<'a> {
    /// The coupling of `contact`, with the cracks of particles whose damage sits at `slot` of
    /// their rows of `width` values (none where `slot` is `None`). Until a particle has failed
    /// there is no crack, and the pair loops skip the per-pair test (one pass over the rows
    /// here against two loads a pair there: it takes 5% off a step of the block impact with a
    /// pressure cutoff before any particle has failed, docs/performance.md).
    pub fn new(contact: &'a ContactPairs, rows: &'a [Real], width: usize, slot: Option<usize>) -> Self {
        let none = Self { contact, rows: &[], width: 0, slot: 0 };
        match slot {
            Some(slot) if width > 0 && rows.chunks_exact(width).any(|r| r[slot] >= 1.0) => {
                Self { contact, rows, width, slot }
            }
            _ => none,
        }
    }

    /// Whether particle `i` has failed.
    #[inline(always)]
    pub fn failed(&self, i: usize) -> bool {
        self.rows[i * self.width + self.slot] >= 1.0
    }
}

impl Coupling for Cracks<'_> {
    #[inline(always)]
    fn coupled(&self, i: usize, body_i: i32, body: &[i32], j: usize) -> bool {
        !self.contact.separates(body_i, body[j])
            && (self.rows.is_empty() || !(self.failed(i) && self.failed(j)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pair decouples where both particles failed, not where one did; contact pairs of
    /// bodies stay decoupled whatever the damage; without damage every pair of a body couples.
    #[test]
    fn pairs_of_failed_particles_decouple() {
        let contact = ContactPairs::new(2, &[(0, 1)], 1.0);
        // Rows of (plastic strain, damage): particles 0 and 1 failed, 2 intact.
        let rows = [0.3, 1.0, 0.0, 1.0, 0.5, 0.99];
        let cracks = Cracks::new(&contact, &rows, 2, Some(1));
        let body = [0, 0, 0, 1];
        assert!(!cracks.coupled(0, 0, &body, 1));
        assert!(cracks.coupled(0, 0, &body, 2) && cracks.coupled(2, 0, &body, 1));
        let rows = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let intact = Cracks::new(&contact, &rows, 2, Some(1));
        assert!(!intact.coupled(0, 0, &body, 3));
        let none = Cracks::new(&contact, &[], 0, None);
        assert!(none.coupled(0, 0, &body, 1) && !none.coupled(0, 0, &body, 3));
    }
}
