"""Draws the README's picture: the paper's two examples run by `sph`.

Left: Sod's shock tube (cases/sod.toml, 100 particles, t = 0.2), the density of the conventional
and the moving-frame form 1 formulations against the exact Riemann solution; form 2 stops at the
paper's 8:1 contact, which the panel says. Right: the block impact (cases/block.toml, 2,000
particles) at 2.5 us, each particle coloured by its von Mises stress.

    python scripts/plot_overview.py                 # writes docs/images/overview.png

Needs the Python module (`make python-module`) and matplotlib; runs in a few seconds.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only: no display needed

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sph_solver as sph  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
MBAR_TO_GPA = 100.0


def sod_panel(ax):
    """The Sod density of each formulation against the exact solution."""
    fine = np.linspace(0.0, 1.0, 2000)
    ax.plot(fine, sph.exact.sod(fine, 0.2)["density"], "k-", lw=1.2, label="exact")
    notes = []
    for name, marker in zip(sph.formulations(), ["o", "s", "^"]):
        case = sph.Case.from_toml(ROOT / "cases" / "sod.toml")
        case.set("simulation.formulation", name)
        sim = sph.Simulation(case)
        try:
            sim.run()
        except sph.InstabilityError as error:
            notes.append(f"{name}: unstable at the 8:1 contact (step {error.step})")
            continue
        gas = slice(0, sim.active_count)  # evolving particles first; the walls follow
        x, rho = sim.position[gas, 0], sim.density[gas]
        inside = (x > 0.1) & (x < 0.9)
        l1 = np.mean(np.abs(rho[inside] - sph.exact.sod(x[inside], sim.time)["density"]))
        ax.plot(x, rho, marker, ms=3.5, mfc="none", label=f"{name} (L1 {l1:.4f})")
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel("x")
    ax.set_ylabel("density")
    ax.set_title("Sod's shock tube, 100 particles, t = 0.2", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    for k, note in enumerate(notes):
        ax.text(0.02, 0.04 + 0.06 * k, note, transform=ax.transAxes, fontsize=7.5, color="0.3")


def block_panel(fig, ax):
    """The block impact's von Mises stress at the end of the run."""
    sim = sph.Simulation(sph.Case.from_toml(ROOT / "cases" / "block.toml"))
    sim.run()
    x = sim.position
    sigma = sim.von_mises * MBAR_TO_GPA
    dots = ax.scatter(x[:, 0], x[:, 1], c=sigma, s=14, cmap="inferno", marker="s", linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_title(f"Block impact at 200 m/s, {len(sim)} particles, t = {sim.time:g} us", fontsize=10)
    fig.colorbar(dots, ax=ax, label="von Mises stress [GPa]", shrink=0.8)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default=ROOT / "docs" / "images" / "overview.png", type=pathlib.Path)
    args = parser.parse_args()
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    sod_panel(left)
    block_panel(fig, right)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
