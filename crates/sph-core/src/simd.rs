//! Which instruction set the pair loops run on, chosen once per process at run time.
//!
//! The release build targets the portable x86-64 baseline (SSE2: two f64 lanes, no FMA), so that
//! one binary and one wheel run on every x86-64 machine. The pair loops are also compiled a
//! second time with AVX2 and FMA enabled (`#[target_feature]`, see [`crate::pair`]), and this
//! module decides which of the two a run uses: AVX2 where the CPU has AVX2 and FMA, the portable
//! path elsewhere (and on other architectures, where only the portable path is compiled), unless
//! the environment variable `SPH_SIMD=portable` asks for the portable path (for debugging, and
//! for the tests that compare the two).
//!
//! The two paths compute the same arithmetic in the same order: neighbours are processed in
//! batches of [`LANES`] on both (four f64 lanes: one AVX2 register, two SSE2 ones), and the code
//! asks for no fused multiply-add (Rust never contracts `a * b + c` by itself), so their results
//! are identical bit for bit and equal to the scalar loop's (`tests/simd_paths.rs`). What AVX2
//! changes is how many lanes an instruction carries.

use std::sync::atomic::{AtomicU8, Ordering};

/// The lanes of a neighbour batch: four f64, one AVX2 register or two SSE2 ones.
pub const LANES: usize = 4;

/// An instruction set the pair loops can run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The build's own target (on x86-64 the SSE2 baseline): runs everywhere.
    Portable,
    /// AVX2 and FMA (x86-64 CPUs since Haswell and Zen).
    Avx2,
}

impl Path {
    /// The name `sph info`, `sph --version` and `SPH_SIMD` use.
    pub fn name(self) -> &'static str {
        match self {
            Path::Portable => "portable",
            Path::Avx2 => "avx2+fma",
        }
    }
}

/// Not decided yet (0), or the chosen [`Path`] (1 portable, 2 AVX2).
static CHOSEN: AtomicU8 = AtomicU8::new(0);

/// The best path this CPU offers, ignoring `SPH_SIMD`.
pub fn available() -> Path {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Path::Avx2;
        }
    }
    Path::Portable
}

/// The path the pair loops run on: [`available`], unless `SPH_SIMD=portable` (decided at the
/// first call; [`force`] changes it).
#[inline]
pub fn path() -> Path {
    match CHOSEN.load(Ordering::Relaxed) {
        1 => Path::Portable,
        2 => Path::Avx2,
        _ => {
            let asked = std::env::var("SPH_SIMD").ok();
            let path = match asked.as_deref() {
                Some("portable") => Path::Portable,
                _ => available(),
            };
            force(path);
            path
        }
    }
}

/// Runs the pair loops on `path` from now on, in this process (falling back to the portable path
/// where the CPU lacks AVX2 or FMA); returns the path set. For tests and benchmarks that compare
/// the two: since both give the same results, a loop running while the path changes is still
/// right.
pub fn force(path: Path) -> Path {
    let path = if path == Path::Avx2 { available() } else { path };
    CHOSEN.store(if path == Path::Avx2 { 2 } else { 1 }, Ordering::Relaxed);
    path
}

/// Whether the AVX2 path is the one chosen (once per particle row of a pair loop).
#[inline(always)]
pub(crate) fn avx2() -> bool {
    CHOSEN.load(Ordering::Relaxed) == 2 || (CHOSEN.load(Ordering::Relaxed) == 0 && path() == Path::Avx2)
}
