"""Draws docs/images/sedov.png, the Sedov-Taylor blasts of docs/validation.md against the
similarity solution, from the last snapshots of three runs (from the repository root):

    target/release/sph run cases/sedov_2d.toml
    target/release/sph run cases/sedov_2d.toml --set materials.0.eos.gamma=1.4 --output out/sedov_2d_gamma_1.4
    target/release/sph run cases/sedov_3d.toml
    python scripts/plot_sedov.py

The similarity solution is the closed form of Kamm and Timmes (2007) that sph_core::exact::sedov
implements, written again here in numpy. Needs numpy, h5py and matplotlib (requirements-test.txt).
"""

import glob

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def profiles(j, g, n=4000):
    """(lambda, rho/rho2, alpha) of the blast in geometry j (1, 2, 3) with gamma g."""
    nj = j + 2.0
    a, b, c = 0.25 * nj * (g + 1), (g + 1) / (g - 1), 0.5 * nj * g
    d = nj * (g + 1) / (nj * (g + 1) - 2 * (2 + j * (g - 1)))
    e = 0.5 * (2 + j * (g - 1))
    a0, a2 = 2 / nj, -(g - 1) / (2 * (g - 1) + j)
    a1 = nj * g / (2 + j * (g - 1)) * (2 * j * (2 - g) / (g * nj**2) - a2)
    a3, a4, a5 = j / (2 * (g - 1) + j), nj * j / (j * (2 - g)) * a1, -2 * j / (j * (2 - g))
    v0, v2 = 2 / (nj * g), 4 / (nj * (g + 1))
    v = v0 + (v2 - v0) * np.linspace(0, 1, n + 1)[1:] ** 3
    x1, x2, x3, x4 = a * v, b * (c * v - 1), d * (1 - e * v), b * (1 - c * v / g)
    lam = x1**-a0 * x2**-a2 * x3**-a1
    rho = x2**a3 * x3**a4 * x4**a5
    p = x1 ** (a0 * j) * x3 ** (a4 - 2 * a1) * x4 ** (1 + a5)
    u = 2 / (g + 1) * x1 * lam
    integrand = (0.5 * b * rho * u**2 + 2 / (g + 1) * p / (g - 1)) * lam ** (j - 1)
    shell = {1: 1.0, 2: 2 * np.pi, 3: 4 * np.pi}[j]
    alpha = 4 / nj**2 * shell * np.trapezoid(np.r_[integrand[0], integrand], np.r_[0.0, lam])
    return lam, rho, alpha


def panel(ax, directory, j, gamma, dx, title):
    snapshot = sorted(glob.glob(f"{directory}/snapshot_*.h5"))[-1]
    with h5py.File(snapshot) as f:
        t = f.attrs["time"]
        x = f["particles/position"][()]
        rho = f["particles/density"][()]
    r = np.sqrt((x**2).sum(axis=1))
    lam, g_rho, alpha = profiles(j, gamma)
    radius = (t**2 / alpha) ** (1 / (j + 2))
    peak = (gamma + 1) / (gamma - 1)
    ax.plot(r, rho, ".", ms=1, color="tab:blue", alpha=0.3, label="particles")
    width = dx / 2
    edges = np.arange(0, 0.75 + width, width)
    k = np.digitize(r, edges) - 1
    mean = np.array([rho[k == i].mean() if np.any(k == i) else np.nan for i in range(len(edges) - 1)])
    ax.plot(0.5 * (edges[1:] + edges[:-1]), mean, "-", color="tab:orange", lw=1.5, label="binned (dx/2)")
    ax.plot(np.r_[0, lam * radius, radius, radius, 0.75], np.r_[0, g_rho * peak, peak, 1, 1], "k-", lw=1, label="similarity solution")
    ax.set_xlim(0, min(0.6, 1.5 * radius))
    ax.set_xlabel("r")
    ax.set_ylabel("density")
    ax.set_title(f"{title}, t = {t:g}")
    ax.legend(loc="upper left", fontsize=8)


fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
panel(axes[0], "out/sedov_2d", 2, 5 / 3, 0.01, "2D, 100 x 100, gamma 5/3")
panel(axes[1], "out/sedov_2d_gamma_1.4", 2, 1.4, 0.01, "2D, 100 x 100, gamma 1.4")
panel(axes[2], "out/sedov_3d", 3, 5 / 3, 1 / 24, "3D, 24^3, gamma 5/3")
fig.tight_layout()
fig.savefig("docs/images/sedov.png", dpi=110)
