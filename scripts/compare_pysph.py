"""PySPH 1.0b2's own 2D Sedov blast, Noh implosion and Kelvin-Helmholtz instability against sph on
the same set-ups
(docs/performance.md, "Multi-D gas against PySPH"). Run from the repository root with a Python
that has PySPH 1.0b2, numpy and h5py (docs/performance.md says how it was installed):

    python scripts/compare_pysph.py            # runs PySPH's three examples, about 15 minutes
    PYSPH_DIR=out/pysph cargo test --release --test comparison_pysph -- --ignored --nocapture

For each problem it runs `python -m pysph.examples.gas_dynamics.<problem> --openmp` into
out/pysph/<problem>/run (timed) unless that folder already has the run's final snapshot, and
writes out/pysph/<problem>/pysph_final.csv: each particle's initial position (x0, y0: PySPH's
first snapshot, in the same order, since a run on one process does not reorder its particles),
its final position (x, y) and density. For the blast it also writes
out/pysph/sedov/initial.csv, PySPH's initial particles (from the ndspmhd file its example reads:
x, y, density, internal_energy, mass), which sph then runs. The Rust study
(tests/comparison_pysph.rs) measures both codes the same way. The Kelvin-Helmholtz example
(200 x 200 particles, McNally et al.'s set-up) runs with its `mpm` scheme to t = 1 (its default
`crksph` to t = 2 takes about 1.5 hours), and the script writes the seeded mode's amplitude at
each snapshot to out/pysph/kelvin_helmholtz_instability/amplitude.csv, McNally's M(t) as
tests/validation_kelvin_helmholtz.rs measures it, which scripts/plot_kelvin_helmholtz.py draws
beside sph's.
"""

import glob
import os
import subprocess
import sys
import time

import h5py
import numpy as np

OUT = "out/pysph"
# The problem, the step of a snapshot its finished run has (its fixed steps to its end time; the
# Kelvin-Helmholtz run's steps adapt and take it past 1,000) and the options its run takes.
PROBLEMS = {
    "sedov": (1000, []),
    "noh": (600, []),
    "kelvin_helmholtz_instability": (1000, ["--scheme", "mpm", "--tf", "1", "--pfreq", "125"]),
}


def arrays(path):
    """The fluid's arrays and time in a PySPH snapshot."""
    with h5py.File(path, "r") as f:
        a = f["particles/fluid/arrays"]
        return {k: a[k][:] for k in ("x", "y", "rho")}, float(f["solver_data"].attrs["t"])


def run(problem, last_step, options):
    folder = f"{OUT}/{problem}"
    run_dir = f"{folder}/run"
    os.makedirs(folder, exist_ok=True)
    final = f"{run_dir}/{problem}_{last_step:05d}.hdf5"
    if not os.path.exists(final):
        start = time.time()
        options = options or ["--pfreq", "100000"]
        subprocess.run([sys.executable, "-m", f"pysph.examples.gas_dynamics.{problem}", "--openmp",
                        *options, "-d", run_dir], check=True)
        print(f"PySPH's {problem} took {time.time() - start:.1f} s (wall, set-up and compilation included;"
              f" its log, {run_dir}/{problem}.log, has the run's own time)")
    first, _ = arrays(sorted(glob.glob(f"{run_dir}/{problem}_*.hdf5"))[0])
    final = sorted(glob.glob(f"{run_dir}/{problem}_*.hdf5"))[-1]  # a run with adaptive steps goes past last_step
    last, t = arrays(final)
    rows = np.column_stack([first["x"], first["y"], last["x"], last["y"], last["rho"]])
    np.savetxt(f"{folder}/pysph_final.csv", rows, delimiter=",", header="x0,y0,x,y,density",
               comments="", fmt="%.17g")
    print(f"{final}: t = {t:g}, {len(rows)} particles")


def amplitude(path):
    """McNally et al.'s amplitude of the seeded mode (4 pi x) in a PySPH snapshot, and its time."""
    with h5py.File(path, "r") as f:
        a = f["particles/fluid/arrays"]
        x, y, vy = a["x"][:], a["y"][:], a["v"][:]
        volume = a["m"][:] / a["rho"][:]
        t = float(f["solver_data"].attrs["t"])
    w = np.exp(-4 * np.pi * np.where(y < 0.5, np.abs(y - 0.25), np.abs(1 - y - 0.25))) * volume
    s, c, d = (np.sum(vy * np.sin(4 * np.pi * x) * w), np.sum(vy * np.cos(4 * np.pi * x) * w), np.sum(w))
    return t, 2 * np.hypot(s / d, c / d)


def kelvin_helmholtz_amplitude():
    folder = f"{OUT}/kelvin_helmholtz_instability"
    rows = [amplitude(p) for p in sorted(glob.glob(f"{folder}/run/kelvin_helmholtz_instability_*.hdf5"))]
    np.savetxt(f"{folder}/amplitude.csv", rows, delimiter=",", header="t,amplitude", comments="", fmt="%.17g")
    for t, m in rows:
        print(f"PySPH's Kelvin-Helmholtz at t = {t:.3f}: M = {m:.4f}")


def sedov_initial():
    import pysph.examples.gas_dynamics as examples

    ic = np.load(os.path.join(os.path.dirname(examples.__file__), "ndspmhd-sedov-initial-conditions.npz"))
    # PySPH's example adds 1e-9 to every energy (a floor for the cold gas); so does this.
    rows = np.column_stack([ic["x"], ic["y"], ic["rho"], ic["e"] + 1e-9, ic["m"]])
    np.savetxt(f"{OUT}/sedov/initial.csv", rows, delimiter=",", header="x,y,density,internal_energy,mass",
               comments="", fmt="%.17g")


def main():
    for problem, (last_step, options) in PROBLEMS.items():
        run(problem, last_step, options)
    sedov_initial()
    kelvin_helmholtz_amplitude()


if __name__ == "__main__":
    main()
