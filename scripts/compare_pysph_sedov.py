"""PySPH 1.0b2's 2D Sedov blast against sph on the same particles (docs/performance.md,
"Multi-D gas against PySPH"). Run from the repository root with PySPH's Python (a venv with
PySPH 1.0b2, numpy and h5py; docs/performance.md says how it was installed):

    python scripts/compare_pysph_sedov.py            # runs PySPH's example, about 2 minutes
    PYSPH_SEDOV_DIR=out/pysph_sedov cargo test --release --test comparison_pysph_sedov -- --ignored --nocapture

It runs `python -m pysph.examples.gas_dynamics.sedov --openmp` into out/pysph_sedov/run (timed)
unless that folder already has its final snapshot, and writes out/pysph_sedov/initial.csv
(PySPH's initial particles, from the ndspmhd file its example reads: x, y, density,
internal_energy, mass) and out/pysph_sedov/pysph_final.csv (x, y, density at t = 0.1), which the
Rust study (tests/comparison_pysph_sedov.rs) measures with sph's own runs on the same particles.
"""

import glob
import os
import subprocess
import sys
import time

import h5py
import numpy as np

OUT = "out/pysph_sedov"


def main():
    import pysph.examples.gas_dynamics as examples

    os.makedirs(OUT, exist_ok=True)
    ic = np.load(os.path.join(os.path.dirname(examples.__file__), "ndspmhd-sedov-initial-conditions.npz"))
    # PySPH's example adds 1e-9 to every energy (a floor for the cold gas); so does this.
    rows = np.column_stack([ic["x"], ic["y"], ic["rho"], ic["e"] + 1e-9, ic["m"]])
    np.savetxt(f"{OUT}/initial.csv", rows, delimiter=",", header="x,y,density,internal_energy,mass",
               comments="", fmt="%.17g")
    run = f"{OUT}/run"
    if not glob.glob(f"{run}/sedov_01000.hdf5"):
        start = time.time()
        subprocess.run([sys.executable, "-m", "pysph.examples.gas_dynamics.sedov", "--openmp",
                        "--pfreq", "100000", "-d", run], check=True)
        print(f"PySPH's run took {time.time() - start:.1f} s (wall, set-up included)")
    last = sorted(glob.glob(f"{run}/sedov_*.hdf5"))[-1]
    with h5py.File(last, "r") as f:
        a = f["particles/fluid/arrays"]
        t = float(f["solver_data"].attrs["t"])
        rows = np.column_stack([a["x"][:], a["y"][:], a["rho"][:]])
    print(f"{last}: t = {t:g}, {len(rows)} particles")
    np.savetxt(f"{OUT}/pysph_final.csv", rows, delimiter=",", header="x,y,density", comments="", fmt="%.17g")


if __name__ == "__main__":
    main()
