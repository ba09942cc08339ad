#!/usr/bin/env python3
"""Where the time of a run goes, by stage of the step, from a perf profile (docs/performance.md).

    cargo build --profile profiling --bin sph      # the release code with symbols and line tables
    perf record -F 400 --call-graph dwarf,4096 -o run.data \
        target/profiling/sph cases/block.toml --set simulation.spacing=0.0025 \
        --set simulation.max_steps=200 --output /tmp/block --force
    perf script -i run.data --inline -F comm,tid,ip,sym > run.txt
    python3 benches/perf_stages.py run.txt

Each sample goes to the first stage, in the order listed, whose pattern any frame of its stack
matches (inlined frames included, so the closures of the pair loops are seen). A worker thread's
stack holds one parallel loop; the main thread's serial stages come after the loops, so `step_by`
catches only what no loop claimed. Set-up samples are counted and left out of the percentages.
"""
import re, sys, collections

STAGES = [
    ("set-up (scene build, first list, first forces)", r"scene::particles|scene::start|Particles<_>::push|partition_boundary|with_strength|Simulation<.*>::new"),
    ("output (snapshots, restart folder, history)", r"sph_io::snapshot|sph_io::contents|sph_io::restart|sph_io::history|sph_cli::run::Output|write_restart|restart_state|RestartState|Solver>::state|sph_io::xdmf|history|H5|hdf5|diagnostics|Diagnostics|synchronised_velocity"),
    ("stress update (Jaumann + J2 return map)", r"Strength::update|jaumann_rate|J2Plasticity|Hypoelastic|for_each_mut3"),
    ("rates pair loop (L, continuity, heating)", r"pair::rates|pair::heating"),
    ("force pair loop (momentum, contact)", r"pair::forces"),
    ("drift pair loop (XSPH)", r"pair::drift"),
    ("hourglass stiffness (reference pairs)", r"reference::"),
    ("thermodynamic update (rho, e, p, c, dt)", r"Core<_>::update|Core<_>::start_step|stable_step|affine|Eos"),
    ("neighbour search (list build, skin check)", r"neighbours::|NeighbourSearch|Grid<|fill_rows|sort::"),
    ("instability check", r"Simulation<.*>::check"),
    ("integration (kick, drift)", r"step_by"),
    ("rayon scheduling and waiting", r"rayon|crossbeam|futex|sched_yield|std::thread"),
]

def main(path):
    """Prints each stage's share of the samples of `path` (perf script output)."""
    counts = collections.Counter()
    frames = []
    total = 0
    def flush():
        nonlocal total
        if not frames:
            return
        total += 1
        stack = "\n".join(frames)
        for name, pat in STAGES:
            if re.search(pat, stack):
                counts[name] += 1
                return
        counts["other (kernel, allocator, libc)"] += 1
    for line in open(path, errors="replace"):
        if not line.strip():
            flush(); frames = []
            continue
        if line.startswith("\t") or line.startswith(" "):
            frames.append(line.strip())
        else:
            flush(); frames = []
    flush()
    setup = counts.get(STAGES[0][0], 0)
    print(f"{total} samples; set-up {setup} excluded from the step percentages")
    rest = total - setup
    for name, c in counts.most_common():
        if name == STAGES[0][0]:
            continue
        print(f"{100.0 * c / rest:6.1f}%  {c:6d}  {name}")

main(sys.argv[1])
