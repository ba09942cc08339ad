"""Draws docs/images/kelvin_helmholtz.png, the growth of the seeded Kelvin-Helmholtz mode of
docs/validation.md at three resolutions, from out/kelvin_helmholtz.csv, which the study writes
(from the repository root):

    cargo test --release --test validation_kelvin_helmholtz -- --ignored --nocapture
    python scripts/plot_kelvin_helmholtz.py

McNally, Lyra and Passy's (2012) mode amplitude M(t) against time, on a log scale, with the sharp
interface's incompressible growth exp(5.92 t) from M = 0.01 for scale, and PySPH's run of the same
set-up where scripts/compare_pysph.py has written its amplitude. Needs numpy and matplotlib
(requirements-test.txt).
"""

import csv
import os
from collections import defaultdict

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    runs = defaultdict(list)
    with open("out/kelvin_helmholtz.csv") as f:
        for row in csv.DictReader(f):
            runs[(int(row["n"]), float(row["conductivity"]))].append((float(row["t"]), float(row["amplitude"])))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for (n, conductivity), history in sorted(runs.items()):
        t, m = np.array(history).T
        style = "-" if conductivity == 0 else "--"
        label = f"{n} x {n}" + ("" if conductivity == 0 else f", conductivity {conductivity:g}")
        ax.semilogy(t, m, style, marker="o", ms=3, label=label)
    pysph = "out/pysph/kelvin_helmholtz_instability/amplitude.csv"
    if os.path.exists(pysph):
        t, m = np.loadtxt(pysph, delimiter=",", skiprows=1).T
        ax.semilogy(t, m, "k-", marker="s", ms=3, label="PySPH 1.0b2, mpm, 200 x 200")
    grid = np.linspace(0, 0.6, 50)
    ax.semilogy(grid, 0.01 * np.exp(5.92 * grid), "k:", lw=1, label="sharp interface, incompressible")
    ax.set_xlabel("time")
    ax.set_ylabel("mode amplitude M")
    ax.set_title("Kelvin-Helmholtz, McNally et al. (2012) set-up")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig("docs/images/kelvin_helmholtz.png", dpi=110)


if __name__ == "__main__":
    main()
