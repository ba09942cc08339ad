//! The largest relative speed `max_j |v_ij|` within the kernel's support, which the stable step
//! adds to the sound speed (relative, not absolute, so the run is Galilean invariant). Pairs of
//! bodies in contact count too: they close at that speed.

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};

/// The largest `|v_ij|^2` of the pairs in the support.
#[derive(Clone, Copy, Debug, Default)]
pub struct MaxSpeed;

impl<const D: usize> PairTerm<D> for MaxSpeed {
    #[inline(always)]
    fn rates<K: Kernel>(&self, _input: &Input<'_, D>, _own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        sum.max_speed2 = sum.max_speed2.max(pair.v_ij.norm_squared());
    }
}
