"""Draws docs/images/spall.png, the flyer-plate spall of docs/validation.md: the target's
free-surface velocity (what a VISAR records) in 1D at two spacings and in 2D near the axis, and
the 2D target's damage at the end, from the runs (from the repository root):

    target/release/sph run cases/spall_plate.toml --set output.interval=0.01 --output out/spall_1d
    target/release/sph run cases/spall_plate.toml --set output.interval=0.01 --set simulation.spacing=0.005 --output out/spall_1d_coarse
    target/release/sph run cases/spall_plate_2d.toml --set output.interval=0.01 --set simulation.end_time=1.5 --output out/spall_2d
    python scripts/plot_spall.py

Needs numpy, h5py and matplotlib (requirements-test.txt).
"""

import glob

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def snapshots(folder):
    return sorted(glob.glob(f"{folder}/snapshot_*.h5"))


def free_surface(folder):
    """(time, velocity) of the target's free surface: in 2D the mean over the particles of the
    two rows either side of the axis."""
    files = snapshots(folder)
    with h5py.File(files[0]) as f:
        x0 = f["particles/position"][:]
        ids = f["particles/id"][:]
    if x0.ndim == 1:
        x0 = x0[:, None]
    near = np.abs(x0[:, 1]) < 0.0025 if x0.shape[1] > 1 else np.ones(len(x0), bool)
    edge = x0[near, 0].max()
    surface = ids[near & (x0[:, 0] == edge)]
    history = []
    for name in files:
        with h5py.File(name) as f:
            v = f["particles/velocity"][:]
            v = v[:, 0] if v.ndim > 1 else v
            at = np.isin(f["particles/id"][:], surface)
            history.append((f.attrs["time"], v[at].mean()))
    return np.array(history)


fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1.7, 1]})
for folder, label, style in [
    ("out/spall_1d", "1D, dx = 0.02 mm", "k-"),
    ("out/spall_1d_coarse", "1D, dx = 0.05 mm", "C0--"),
    ("out/spall_2d", "2D near the axis, dx = 0.05 mm", "C1-"),
]:
    h = free_surface(folder)
    left.plot(h[:, 0], 1e4 * h[:, 1], style, label=label)
left.axvline(1.5, color="0.6", lw=0.8)
left.text(1.53, 120, "the 2D edges'\nreleases arrive", fontsize=8, color="0.4")
left.set_xlabel("time (us)")
left.set_ylabel("free-surface velocity (m/s)")
left.set_title("Target free surface: the pull-back arrested by the spall")
left.legend(loc="upper left", fontsize=8)

with h5py.File(snapshots("out/spall_2d")[-1]) as f:
    x = f["particles/position"][:]
    damage = f["particles/damage"][:]
    body = f["particles/body"][:]
    t = f.attrs["time"]
target = body == 1
sc = right.scatter(10 * x[target, 0], 10 * x[target, 1], c=damage[target], s=0.3, cmap="inferno_r", vmin=0, vmax=1)
flyer = body == 0
right.scatter(10 * x[flyer, 0], 10 * x[flyer, 1], c="0.75", s=0.3)
right.set_aspect("equal")
right.set_xlabel("x (mm)")
right.set_ylabel("y (mm)")
right.set_title(f"2D at t = {t:.2f} us: damage (flyer grey)")
fig.colorbar(sc, ax=right, label="damage")
fig.tight_layout()
fig.savefig("docs/images/spall.png", dpi=110)
print("wrote docs/images/spall.png")
