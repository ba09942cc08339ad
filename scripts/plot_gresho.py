"""Draws docs/images/gresho.png, the Gresho-Chan vortex of docs/validation.md against its exact
profile, from the last snapshots of the runs (from the repository root):

    target/release/sph run cases/gresho_2d.toml
    target/release/sph run cases/gresho_2d.toml --set simulation.kernel=cubic-spline \
        --set simulation.smoothing_length_factor=1.3 --set viscosity.switch=none --output out/gresho_2d_shocks
    target/release/sph run cases/gresho_2d.toml --set simulation.kernel=cubic-spline \
        --set simulation.smoothing_length_factor=1.3 --output out/gresho_2d_switch
    python scripts/plot_gresho.py

Each particle's azimuthal velocity about the centre (0.5, 0.5) against its radius, with the
exact profile of sph_core::exact::gresho (written again here: 5 r, then 2 - 5 r, then 0).
Needs numpy, h5py and matplotlib (requirements-test.txt).
"""

import glob

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def exact(r):
    """The vortex's azimuthal velocity at radius r."""
    return np.where(r < 0.2, 5 * r, np.where(r < 0.4, 2 - 5 * r, 0.0))


def last(run):
    """(radius, azimuthal velocity, time) of the last snapshot of out/<run>."""
    path = sorted(glob.glob(f"out/{run}/snapshot_*.h5"))[-1]
    with h5py.File(path, "r") as f:
        x, v = f["particles/position"][:], f["particles/velocity"][:]
        t = float(f.attrs["time"])
    d = x - 0.5
    r = np.hypot(d[:, 0], d[:, 1])
    phi = (d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]) / np.maximum(r, 1e-12)
    return r, phi, t


def main():
    runs = [
        ("gresho_2d_shocks", "shock numerics (cubic spline, alpha = 1)"),
        ("gresho_2d_switch", "shock numerics with the switch"),
        ("gresho_2d", "smooth-flow numerics (as shipped)"),
    ]
    found = [(run, label) for run, label in runs if glob.glob(f"out/{run}/snapshot_*.h5")]
    fig, axes = plt.subplots(1, len(found), figsize=(5 * len(found), 4), squeeze=False)
    for ax, (run, label) in zip(axes[0], found):
        r, phi, t = last(run)
        inside = r < 0.5
        l1 = np.mean(np.abs(phi[inside] - exact(r[inside])))
        ax.plot(r, phi, ".", ms=1.5, alpha=0.4, label="sph particles")
        grid = np.linspace(0, 0.5, 501)
        ax.plot(grid, exact(grid), "k-", lw=1, label="exact")
        ax.set_xlim(0, 0.5)
        ax.set_ylim(-0.1, 1.2)
        ax.set_xlabel("radius")
        ax.set_ylabel("azimuthal velocity")
        ax.set_title(f"{label}\nt = {t:g}, L1 = {l1:.3f}")
        ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig("docs/images/gresho.png", dpi=110)


if __name__ == "__main__":
    main()
