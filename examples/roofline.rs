//! The machine's floors for a roofline of the pair loops (issue 19): memory bandwidth and f64
//! arithmetic rate, on 1 and N threads, as this build compiles (the default x86-64 target: SSE2,
//! two f64 lanes, no FMA).
//!
//! `cargo run --release --example roofline` prints:
//! - *triad bandwidth*: `a[i] = b[i] + s c[i]` over three arrays of 2^25 f64 (256 MiB each, far
//!   beyond the caches), counted as STREAM counts it (24 bytes per element), best of 5;
//! - *read bandwidth*: a sum over one such array (8 bytes per element), best of 5;
//! - *scalar and vector f64 rates*: multiply-add chains in registers, scalar doubles and SSE2
//!   packed doubles (see [`rate`]);
//! - *the pair loops against those floors*: the 3D Taylor bar of the benches (50,976 particles,
//!   h = 2 dx, uncorrected) and the 2D block impact at 128,000 particles, stepped (conventional,
//!   cubic spline, median of 5 steps after 3), with their pairs within the kernel support counted
//!   from the neighbour list, so the time per pair and core, and what fraction of it the
//!   arithmetic floor (flops per pair, counted from the code, over the f64 rates) and the memory
//!   floor (the neighbour indices streamed, 4 bytes per listed pair per loop, over the triad
//!   bandwidth) would be.

mod common;

use std::hint::black_box;
use std::time::Instant;

use rayon::prelude::*;
use sph_core::case::Case;
use sph_core::formulation::Conventional;
use sph_core::kernel::CubicSpline;
use sph_core::scene;

const N: usize = 1 << 25;

/// The smallest of `repeats` values of `f` (a time).
fn best(mut f: impl FnMut() -> f64, repeats: usize) -> f64 {
    (0..repeats).map(|_| f()).fold(f64::INFINITY, f64::min)
}

/// The largest of `repeats` values of `f` (a rate).
fn fastest(mut f: impl FnMut() -> f64, repeats: usize) -> f64 {
    (0..repeats).map(|_| f()).fold(0.0, f64::max)
}

/// Seconds for one triad pass.
fn triad(a: &mut [f64], b: &[f64], c: &[f64], s: f64) -> f64 {
    let t = Instant::now();
    a.par_chunks_mut(1 << 16).enumerate().for_each(|(k, chunk)| {
        let o = k << 16;
        for (i, x) in chunk.iter_mut().enumerate() {
            *x = b[o + i] + s * c[o + i];
        }
    });
    black_box(&a);
    t.elapsed().as_secs_f64()
}

/// Seconds for one read pass (eight partial sums, so that the adds' latency does not bound it).
fn read(b: &[f64]) -> f64 {
    let t = Instant::now();
    let sum: f64 = b
        .par_chunks(1 << 16)
        .map(|c| {
            let mut s = [0.0f64; 8];
            for v in c.chunks_exact(8) {
                for k in 0..8 {
                    s[k] += v[k];
                }
            }
            s.iter().sum::<f64>()
        })
        .sum();
    black_box(sum);
    t.elapsed().as_secs_f64()
}

/// Flops per pair visit counted from the code (`pair::for_each_pair`, `VelocityGradient`,
/// `MaxSpeed`, `StressForce` with conventional weights), a division or a square root counted as
/// one: the rates loop at the half step (relative velocity and half-step position, `r^2`, the
/// support test, `r`, the cubic spline's gradient: 37 in 3D, 30 in 2D; `m_j / rho_j (v_ij (x) g)`
/// and `|v_ij|^2`: 28 and 15) and the force loop (geometry 34 and 27; `m_j (sigma_i / rho_i^2 +
/// sigma_j / rho_j^2) g`: 47 and 22).
const FLOPS_PER_PAIR_3D: f64 = 37.0 + 28.0 + 34.0 + 47.0;
/// The same in 2D.
const FLOPS_PER_PAIR_2D: f64 = 30.0 + 15.0 + 27.0 + 22.0;

/// A case of the repository with overrides.
fn case(file: &str, sets: &[&str]) -> Case {
    let text = std::fs::read_to_string(format!("{}/cases/{file}", env!("CARGO_MANIFEST_DIR"))).expect(file);
    Case::from_toml_str(&text, &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).expect(file)
}

/// Seconds per step (median of 5 after 3), listed pairs and pairs within the support.
fn pair_cost<const D: usize>(case: &Case) -> (f64, usize, usize) {
    let (particles, materials) = scene::particles::<D>(case).expect("particles");
    let mut sim = scene::simulation_of::<D, CubicSpline, Conventional>(case, particles, materials)
        .expect("a physical start");
    for _ in 0..3 {
        sim.step().expect("stable");
    }
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            sim.step().expect("stable");
            t.elapsed().as_secs_f64()
        })
        .collect();
    let (within, listed) = common::pair_counts(&sim);
    (common::median(&mut times), listed, within)
}

/// Flops per second of one thread: 24 independent multiply-then-add chains in registers
/// (enough to cover the multiply's and the add's latency), two flops a link. With `PACKED` the
/// links are SSE2 packed doubles (two lanes: what SIMD over neighbours reaches in this build),
/// otherwise scalar doubles (what a loop over one neighbour at a time reaches). SSE2 is part of
/// every x86-64 processor, so the intrinsics need no feature test.
#[cfg(target_arch = "x86_64")]
fn rate<const PACKED: bool>(iterations: usize) -> f64 {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is in the x86-64 baseline; the intrinsics only touch registers.
    unsafe {
        let (m, k) = (_mm_set1_pd(black_box(0.999_999_9)), _mm_set1_pd(black_box(1e-9)));
        let mut x = [_mm_set1_pd(1.0); 24];
        let t = Instant::now();
        for _ in 0..iterations {
            for v in x.iter_mut() {
                *v = if PACKED { _mm_add_pd(_mm_mul_pd(*v, m), k) } else { _mm_add_sd(_mm_mul_sd(*v, m), k) };
            }
        }
        let seconds = t.elapsed().as_secs_f64();
        black_box(x);
        let lanes = if PACKED { 2.0 } else { 1.0 };
        48.0 * lanes * iterations as f64 / seconds
    }
}

fn main() {
    let threads = rayon::current_num_threads();
    let mut a = vec![0.0f64; N];
    let b = vec![1.0f64; N];
    let c = vec![2.0f64; N];
    let gb = |bytes: f64, seconds: f64| bytes / seconds / 1e9;
    let t_triad = best(|| triad(&mut a, &b, &c, 3.0), 5);
    let t_read = best(|| read(&b), 5);
    println!("threads: {threads}");
    println!("triad bandwidth: {:.1} GB/s", gb(24.0 * N as f64, t_triad));
    println!("read bandwidth: {:.1} GB/s", gb(8.0 * N as f64, t_read));
    let one_scalar = fastest(|| rate::<false>(50_000_000), 3);
    let one_vector = fastest(|| rate::<true>(50_000_000), 3);
    let all_scalar: f64 = (0..threads).into_par_iter().map(|_| rate::<false>(50_000_000)).sum();
    let all_vector: f64 = (0..threads).into_par_iter().map(|_| rate::<true>(50_000_000)).sum();
    println!("scalar f64: {:.2} GFLOP/s on 1 thread, {:.2} on {threads}", one_scalar / 1e9, all_scalar / 1e9);
    println!("vector f64: {:.2} GFLOP/s on 1 thread, {:.2} on {threads}", one_vector / 1e9, all_vector / 1e9);
    let bandwidth = 24.0 * N as f64 / t_triad;
    drop((a, b, c));
    let taylor =
        case("taylor_bar.toml", &["simulation.spacing=0.0275", "simulation.gradient_correction=none"]);
    let block = case("block.toml", &["simulation.spacing=0.0025"]);
    for (name, flops, (step, listed, within)) in [
        ("Taylor bar 3D, 50,976 particles", FLOPS_PER_PAIR_3D, pair_cost::<3>(&taylor)),
        ("block impact 2D, 128,000 particles", FLOPS_PER_PAIR_2D, pair_cost::<2>(&block)),
    ] {
        let per_pair = step * threads as f64 / within as f64;
        let scalar = flops / (all_scalar / threads as f64);
        let vector = flops / (all_vector / threads as f64);
        let memory = 2.0 * 4.0 * listed as f64 / bandwidth * threads as f64 / within as f64;
        println!(
            "{name}: {:.1} ms/step, {listed} listed pairs, {within} within the support; {:.1} ns per pair and core; \
             floors: scalar arithmetic {:.1} ns ({:.2} of the time), vector arithmetic {:.1} ns ({:.2}), memory {:.2} ns ({:.3})",
            1e3 * step,
            1e9 * per_pair,
            1e9 * scalar,
            scalar / per_pair,
            1e9 * vector,
            vector / per_pair,
            1e9 * memory,
            memory / per_pair
        );
    }
}
