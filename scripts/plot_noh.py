"""Draws docs/images/noh.png, Noh's implosion of docs/validation.md against the exact solution,
from the last snapshots of the runs (from the repository root):

    target/release/sph run cases/noh_2d.toml
    target/release/sph run cases/noh_2d.toml --set simulation.conductivity=1 --output out/noh_2d_conductivity
    target/release/sph run cases/noh_3d.toml
    python scripts/plot_noh.py

Each particle's density against its radius, with the exact solution of sph_core::exact::noh
(written again here: the plateau rho0 ((g + 1) / (g - 1))^d behind the shock at (g - 1) t / 2,
rho0 (1 + t / r)^(d - 1) ahead of it). Needs numpy, h5py and matplotlib (requirements-test.txt).
"""

import glob

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GAMMA = 5.0 / 3.0


def exact(r, t, d):
    """Noh's density at radius r and time t in d dimensions (unit inflow speed and density)."""
    shock = 0.5 * (GAMMA - 1) * t
    plateau = ((GAMMA + 1) / (GAMMA - 1)) ** d
    return np.where(r < shock, plateau, (1 + t / np.maximum(r, 1e-12)) ** (d - 1))


def last(run):
    """(radius, density, time, dimension) of the last snapshot of out/<run>."""
    path = sorted(glob.glob(f"out/{run}/snapshot_*.h5"))[-1]
    with h5py.File(path, "r") as f:
        x, rho = f["particles/position"][:], f["particles/density"][:]
        t = float(f.attrs["time"])
    return np.linalg.norm(x, axis=1), rho, t, x.shape[1]


def main():
    runs = [
        ("noh_2d", "2D, 100 x 100, as shipped"),
        ("noh_2d_conductivity", "2D, with simulation.conductivity = 1"),
        ("noh_3d", "3D, 25^3, as shipped"),
    ]
    found = [(run, label) for run, label in runs if glob.glob(f"out/{run}/snapshot_*.h5")]
    fig, axes = plt.subplots(1, len(found), figsize=(5 * len(found), 4), squeeze=False)
    for ax, (run, label) in zip(axes[0], found):
        r, rho, t, d = last(run)
        ax.plot(r, rho, ".", ms=1.5, alpha=0.4, label="sph particles")
        grid = np.linspace(1e-3, 0.5, 800)
        ax.plot(grid, exact(grid, t, d), "k-", lw=1, label="exact")
        ax.set_xlim(0, 0.5)
        ax.set_xlabel("radius")
        ax.set_ylabel("density")
        ax.set_title(f"{label}, t = {t:g}")
        ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig("docs/images/noh.png", dpi=110)


if __name__ == "__main__":
    main()
