//! SplitMix64 (Steele, Lea and Flood 2014): a small seeded stream of 64-bit numbers. It draws the
//! lattice jitter of `bodies.jitter`, so a case with a seed gives the same particles on every
//! machine, and the fuzz tests' mutants, so a failing one can be found again. Written here rather
//! than taken from `rand`: the jitter's stream is part of what a case means, and must not change
//! with a dependency's version.

use crate::types::Real;

/// The generator's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The stream `stream` (for example a body's index) under `seed`.
    pub fn new(seed: u64, stream: usize) -> Self {
        Self(seed ^ (stream as u64 + 1).wrapping_mul(0xD1B5_4A32_D192_ED03))
    }

    /// The next number.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// The next number, uniform in [0, 1).
    pub fn uniform(&mut self) -> Real {
        (self.next() >> 11) as Real / (1u64 << 53) as Real
    }

    /// The next number below `n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}
