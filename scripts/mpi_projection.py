#!/usr/bin/env python3
"""The time per step of a 3D run on many MPI ranks, from what one machine measures.

A model, not a measurement: docs/performance.md ("Distributed runs (MPI)") gives the measured
inputs and the assumptions. Each rank owns a cube of n = N / P particles (side s = n^(1/3)
spacings) inside a larger body, and holds every particle within the halo width W of it:
g = ((s + 2 W)^3 - s^3) / s^3 ghosts per owned particle, computed as if owned. A step costs

    t = n (1 + g) c / T                       the pair loops and updates, ghosts included
      + 26 alpha + 8 g n w / beta             the refresh: 26 neighbours, w reals a row
      + R alpha log2(P)                       R allreduces (stable step, checks, re-split test)
      + (split cost) / (steps between splits)

with c the time of one particle-step on one core and T the threads of a rank.

    python3 scripts/mpi_projection.py            # the table of docs/performance.md
"""

import math

N = 1e7  # particles: a 10^7-particle 3D impact
C = 6.2e-6  # s per particle-step per core: the 3D Taylor bar, 158 ms/step for 50,976 on 2 threads
ROW = 32  # reals a ghost row in a 3D solid (measured: reals sent / ghosts)
ALPHA = 2e-6  # s, network latency (InfiniBand class)
BETA = 10e9  # bytes/s per rank (InfiniBand EDR 100 Gb/s is 12.5e9)
REDUCTIONS = 9  # allreduces a step (see the docs)
SPLIT_EVERY = 20  # steps between re-splits (the skin's quarter support at an impact's speeds)
SPLIT_STEPS = 6.4  # a re-split costs this many local steps (the 2D block at 10^6: 2.9 s / 0.45 s)


def step_time(ranks, threads, width):
    n = N / ranks
    s = n ** (1 / 3)
    g = ((s + 2 * width) ** 3 - s**3) / s**3
    compute = n * (1 + g) * C / threads
    refresh = 26 * ALPHA + 8 * g * n * ROW / BETA
    reduce = REDUCTIONS * ALPHA * math.log2(max(ranks, 2))
    split = SPLIT_STEPS * compute / SPLIT_EVERY
    total = compute + refresh + reduce + split
    ideal = N * C / (ranks * threads)
    return g, total, ideal / total


def main():
    # The halo widths in spacings: h = 2 dx, cubic spline (support 4 dx), two chained loops,
    # 1.1 x support per loop + half a support of skin (thick, as built); and one support with the
    # skin (thin, one exchange per pair loop: not built).
    thick = 2 * 1.1 * 4 + 0.5 * 4
    thin = 1.1 * 4 + 0.5 * 4
    print("| ranks x threads | owned a rank | ghosts a particle (thick) | s a step | efficiency | ghosts (thin) | s a step | efficiency |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for ranks, threads in [(64, 1), (128, 1), (256, 1), (512, 1), (1024, 1), (64, 16), (128, 8)]:
        g1, t1, e1 = step_time(ranks, threads, thick)
        g2, t2, e2 = step_time(ranks, threads, thin)
        print(
            f"| {ranks} x {threads} | {N / ranks:,.0f} | {g1:.2f} | {t1:.3f} | {e1:.0%} | {g2:.2f} | {t2:.3f} | {e2:.0%} |"
        )


if __name__ == "__main__":
    main()
