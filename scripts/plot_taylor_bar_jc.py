"""Draws the Johnson-Cook Taylor bar at its last snapshot: the particles of a slice through the
axis (|y| < dx), coloured by temperature and by plastic strain, with the references' final
length and face radius marked (docs/images/taylor_bar_jc.png in docs/validation.md).

    sph cases/taylor_bar_jc.toml
    python scripts/plot_taylor_bar_jc.py [OUT] [--spall OUT_SPALL]

reads OUT (default out/taylor_bar_jc) with h5py and matplotlib.
"""

import glob
import pathlib
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
LENGTH_MM, FACE_RADIUS_MM = 26.52, 11.18 / 2  # DynELA, 3D


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "taylor_bar_jc"
    last = sorted(glob.glob(str(out / "snapshot_*.h5")))[-1]
    with h5py.File(last) as f:
        p = f["particles"]
        x, t, e = p["position"][:], p["temperature"][:], p["plastic_strain"][:]
        h = p["smoothing_length"][:]
        time = f.attrs["time"]
    dx = float(h.min()) / 2.0
    keep = abs(x[:, 1]) < dx
    r, z = 10 * x[keep, 0], 10 * x[keep, 2]
    fig, axes = plt.subplots(1, 2, figsize=(9, 6), sharey=True)
    for ax, values, title, cmap in [(axes[0], t[keep] - 273.15, "temperature (C)", "inferno"),
                                   (axes[1], e[keep], "plastic strain", "viridis")]:
        dots = ax.scatter(r, z, c=values, s=6, cmap=cmap)
        fig.colorbar(dots, ax=ax, label=title, shrink=0.8)
        ax.axhline(LENGTH_MM, color="0.4", lw=0.8, ls="--")
        ax.axvline(FACE_RADIUS_MM, color="0.4", lw=0.8, ls="--")
        ax.axvline(-FACE_RADIUS_MM, color="0.4", lw=0.8, ls="--")
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
    axes[0].set_ylabel("z (mm)")
    fig.suptitle(f"Johnson-Cook Taylor bar at {time:g} us, slice |y| < dx (dashed: DynELA's length and face radius)")
    target = ROOT / "docs" / "images" / "taylor_bar_jc.png"
    fig.savefig(target, dpi=110, bbox_inches="tight")
    print(f"wrote {target}")


main()
