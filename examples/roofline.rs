//! The machine's floors for a roofline of the pair loops (issue 19): memory bandwidth and f64
//! arithmetic rate, on 1 and N threads, as this build compiles (the default x86-64 target: SSE2,
//! two f64 lanes, no FMA).
//!
//! `cargo run --release --example roofline` prints:
//! - *triad bandwidth*: `a[i] = b[i] + s c[i]` over three arrays of 2^25 f64 (256 MiB each, far
//!   beyond the caches), counted as STREAM counts it (24 bytes per element), best of 5;
//! - *read bandwidth*: a sum over one such array (8 bytes per element), best of 5;
//! - *scalar f64 rate*: eight independent multiply-add chains kept in registers, which the
//!   compiler cannot vectorise (each step reads the previous one through `black_box`): what a
//!   pair loop that handles one neighbour at a time can reach;
//! - *vector f64 rate*: the same arithmetic over arrays in L1, which the compiler vectorises:
//!   what SIMD over neighbours could reach in this build.

use std::hint::black_box;
use std::time::Instant;

use rayon::prelude::*;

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

/// Seconds for one read pass.
fn read(b: &[f64]) -> f64 {
    let t = Instant::now();
    let sum: f64 = b.par_chunks(1 << 16).map(|c| c.iter().sum::<f64>()).sum();
    black_box(sum);
    t.elapsed().as_secs_f64()
}

/// Flops per second of one thread: 8 chains of `x = x * m + k`, 2 flops each per iteration.
fn scalar_rate(iterations: usize) -> f64 {
    let (m, k) = (black_box(0.999_999_9), black_box(1e-9));
    let mut x = [1.0f64; 8];
    let t = Instant::now();
    for _ in 0..iterations {
        for v in x.iter_mut() {
            *v = *v * m + k;
        }
        x = black_box(x);
    }
    let seconds = t.elapsed().as_secs_f64();
    black_box(x);
    16.0 * iterations as f64 / seconds
}

/// Flops per second of one thread over arrays of 256 f64 (in L1), `y = y * m + k` elementwise.
fn vector_rate(iterations: usize) -> f64 {
    let (m, k) = (black_box(0.999_999_9), black_box(1e-9));
    let mut y = vec![1.0f64; 256];
    let t = Instant::now();
    for _ in 0..iterations {
        for v in y.iter_mut() {
            *v = *v * m + k;
        }
        black_box(&mut y);
    }
    let seconds = t.elapsed().as_secs_f64();
    black_box(&y);
    2.0 * 256.0 * iterations as f64 / seconds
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
    let one_scalar = fastest(|| scalar_rate(50_000_000), 3);
    let one_vector = fastest(|| vector_rate(400_000), 3);
    let all_scalar: f64 = (0..threads).into_par_iter().map(|_| scalar_rate(50_000_000)).sum();
    let all_vector: f64 = (0..threads).into_par_iter().map(|_| vector_rate(400_000)).sum();
    println!("scalar f64: {:.2} GFLOP/s on 1 thread, {:.2} on {threads}", one_scalar / 1e9, all_scalar / 1e9);
    println!("vector f64: {:.2} GFLOP/s on 1 thread, {:.2} on {threads}", one_vector / 1e9, all_vector / 1e9);
}
