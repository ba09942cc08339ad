"""Draws the plots of docs/stability.md from the CSV files that `sph-stability` writes into
docs/stability/ (run it after `cargo run --release -p sph-studies --bin sph-stability`; `make stability` runs
both). Needs matplotlib (requirements-test.txt).

    python scripts/plot_stability.py [docs/stability]
"""

import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FORMULATIONS = ["conventional", "moving-frame-form1", "moving-frame-form2"]
SHORT = {"conventional": "conventional", "moving-frame-form1": "form 1", "moving-frame-form2": "form 2"}
COLOUR = {"conventional": "tab:blue", "moving-frame-form1": "tab:orange", "moving-frame-form2": "tab:green"}


def rows(directory, name):
    """The CSV file's rows as dicts, numbers converted where they parse."""

    def value(v):
        try:
            return float(v)
        except ValueError:
            return v

    with open(directory / name, newline="") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def save(fig, directory, name):
    fig.tight_layout()
    fig.savefig(directory / name, dpi=110)
    plt.close(fig)
    print(f"wrote {directory / name}")


def rotation(d):
    data = rows(d, "rotation.csv")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    for f in FORMULATIONS:
        r = [x for x in data if x["formulation"] == f]
        t = [x["time"] for x in r]
        a.plot(t, [100 * x["angular_momentum"] for x in r], color=COLOUR[f], label=SHORT[f])
        b.plot(t, [x["von_mises_surface"] for x in r], color=COLOUR[f], label=f"{SHORT[f]}, surface")
        b.plot(t, [x["von_mises_interior"] for x in r], color=COLOUR[f], ls="--", label=f"{SHORT[f]}, interior")
    b.axhline(7.8 * 0.035**2 * 0.04, color="k", lw=0.8, ls=":", label="centrifugal scale")
    a.set(xlabel="t [us]", ylabel="angular momentum change [%]", title="rigid rotation, 0.035 /us")
    b.set(xlabel="t [us]", ylabel="largest von Mises stress [Mbar]", yscale="log")
    a.legend(fontsize=8)
    b.legend(fontsize=7, ncol=2)
    save(fig, d, "rotation.png")


def riemann_profiles(d):
    data = rows(d, "profiles.csv")
    problems = ["sod", "toro_3", "toro_5", "noh_1d"]
    titles = {"sod": "Sod", "toro_3": "Toro 3", "toro_5": "Toro 5", "noh_1d": "Noh 1D"}
    fig, axes = plt.subplots(len(problems), 3, figsize=(12, 11), sharex="row", sharey="row")
    for i, p in enumerate(problems):
        for j, f in enumerate(FORMULATIONS):
            ax = axes[i][j]
            r = sorted((x for x in data if x["problem"] == p and x["formulation"] == f), key=lambda x: x["x"])
            if not r:
                continue
            kind, t = r[0]["kind"], r[0]["time"]
            ax.plot([x["x"] for x in r], [x["exact_density"] for x in r], "k-", lw=1, label="exact")
            ax.plot([x["x"] for x in r], [x["density"] for x in r], ".", ms=2.5, color=COLOUR[f], label=SHORT[f])
            state = "stopped" if kind == "break" else "end"
            ax.set_title(f"{titles[p]}, {SHORT[f]}: {state} at t = {t:.4g}", fontsize=9)
            if j == 0:
                ax.set_ylabel("density")
            if i == len(problems) - 1:
                ax.set_xlabel("x")
    save(fig, d, "riemann_profiles.png")


def noh_2d(d):
    data = rows(d, "noh2d.csv")
    dxs = sorted({x["dx"] for x in data})
    fig, axes = plt.subplots(1, len(dxs), figsize=(11, 3.8), sharey=True)
    for ax, dx in zip(axes, dxs):
        for f in FORMULATIONS:
            r = [x for x in data if x["dx"] == dx and x["formulation"] == f]
            ax.plot([x["r"] for x in r], [x["density"] for x in r], ".", ms=1.2, color=COLOUR[f], label=SHORT[f])
        rr = [0.001 * k for k in range(1, 600)]
        ax.plot(rr, [16.0 if r < 0.2 else 1.0 + 0.6 / r for r in rr], "k-", lw=1, label="exact")
        ax.set(xlabel="r", title=f"Noh 2D, t = 0.6, dx = {dx}", ylim=(0, 20))
        ax.legend(fontsize=8, markerscale=6)
    axes[0].set_ylabel("density")
    save(fig, d, "noh_2d.png")


def collision(d):
    data = rows(d, "collision.csv")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    for f in FORMULATIONS:
        r = sorted((x for x in data if x["formulation"] == f), key=lambda x: x["mach"])
        a.plot([x["mach"] for x in r], [x["l1"] for x in r], "o-", color=COLOUR[f], label=SHORT[f])
        b.plot([x["mach"] for x in r], [100 * x["energy"] for x in r], "o-", color=COLOUR[f], label=SHORT[f])
    a.set(xscale="log", xlabel="collision Mach number 2V/c", ylabel="relative L1 density error")
    b.set(xscale="log", xlabel="collision Mach number 2V/c", ylabel="energy error [% of KE0]")
    a.legend(fontsize=8)
    save(fig, d, "collision.png")


def impact(d):
    data = [x for x in rows(d, "impact.csv") if x["dx"] == 0.02]
    speeds = sorted({x["speed"] for x in data})
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharex=True)
    cmap = plt.get_cmap("viridis")
    for j, f in enumerate(FORMULATIONS):
        for k, v in enumerate(speeds):
            r = [x for x in data if x["formulation"] == f and x["speed"] == v]
            if not r:
                continue
            e0, ke0 = r[0]["total"], r[0]["kinetic"]
            c = cmap(k / max(1, len(speeds) - 1))
            axes[0][j].plot([x["time"] for x in r], [100 * (x["total"] - e0) / ke0 for x in r], color=c, label=f"{v}")
            axes[1][j].plot([x["time"] for x in r], [x["min_pair"] for x in r], color=c, label=f"{v}")
        axes[0][j].set(title=SHORT[f], ylabel="energy change [% of KE0]", ylim=(-20, 80))
        axes[1][j].set(xlabel="t [us]", ylabel="closest pair within a block / dx", yscale="log", ylim=(1e-3, 1.2))
        axes[1][j].axhline(0.2, color="k", lw=0.8, ls=":")
    axes[0][0].legend(title="V [cm/us]", fontsize=7, ncol=2)
    save(fig, d, "impact_energy.png")

    state = rows(d, "impact_state.csv")
    speeds = sorted({x["speed"] for x in state})
    fig, axes = plt.subplots(len(speeds), 3, figsize=(13, 3.2 * len(speeds)), squeeze=False)
    for i, v in enumerate(speeds):
        for j, f in enumerate(FORMULATIONS):
            r = [x for x in state if x["speed"] == v and x["formulation"] == f]
            ax = axes[i][j]
            sc = ax.scatter(
                [x["x"] for x in r], [x["y"] for x in r], c=[x["plastic_strain"] for x in r], s=1.5, cmap="magma"
            )
            ax.set(title=f"{SHORT[f]}, {v} cm/us, t = 2.5 us", aspect="equal")
            fig.colorbar(sc, ax=ax, shrink=0.8, label="plastic strain")
    save(fig, d, "impact_state.png")


def tension(d):
    data = rows(d, "tension.csv")
    cases = [c for c in dict.fromkeys(x["case"] for x in data) if c.startswith("bar")]
    fig, axes = plt.subplots(1, len(cases), figsize=(3.4 * len(cases), 3.6), sharey=True)
    for ax, c in zip(axes, cases):
        for f in FORMULATIONS:
            for artificial, ls in [("false", "-"), ("true", "--")]:
                r = [x for x in data if x["case"] == c and x["formulation"] == f and x["artificial"] == artificial]
                if r:
                    label = SHORT[f] + (", AS" if artificial == "true" else "")
                    values = [x["min_pair_tension"] if math.isfinite(x["min_pair_tension"]) else None for x in r]
                    ax.plot([x["time"] for x in r], values, ls, color=COLOUR[f], label=label)
        ax.axhline(0.5, color="k", lw=0.8, ls=":")
        ax.set(title=c.replace("bar", "bar,") + " /us", xlabel="t [us]", yscale="log", ylim=(1e-3, 1.2))
    axes[0].set_ylabel("closest pair in tension / local spacing")
    axes[0].legend(fontsize=7)
    save(fig, d, "tension.png")

    pairing = rows(d, "pairing.csv")
    fig, axes = plt.subplots(2, 1, figsize=(11, 3.6))
    for ax, artificial in zip(axes, ["false", "true"]):
        r = [x for x in pairing if x["artificial"] == artificial]
        sc = ax.scatter([x["x"] for x in r], [x["y"] for x in r], c=[x["pressure"] for x in r], s=3, cmap="coolwarm")
        ax.set(aspect="equal", title="without artificial stress" if artificial == "false" else "with artificial stress")
        fig.colorbar(sc, ax=ax, shrink=0.8, label="pressure [Mbar]")
    save(fig, d, "pairing.png")


def noise(d):
    data = rows(d, "noise.csv") + rows(d, "lattice_at_rest.csv")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    for f in FORMULATIONS:
        for jitter, ls in [(0.0, ":"), (0.1, "-"), (0.3, "--")]:
            r = [x for x in rows(d, "noise.csv") if x["formulation"] == f and x["jitter"] == jitter]
            if not r:
                continue
            a.plot([x["time"] for x in r], [x["rms_speed"] for x in r], ls, color=COLOUR[f], label=f"{SHORT[f]}, {jitter:.0%}")
            if jitter > 0:
                b.plot([x["time"] for x in r], [x["disorder"] for x in r], ls, color=COLOUR[f], label=f"{SHORT[f]}, {jitter:.0%}")
    rest = [x for x in data if x["jitter"] == 0.0 and x["formulation"] == "conventional" and x["rms_speed"] > 0]
    a.plot([x["time"] for x in rest], [x["rms_speed"] for x in rest], "k.", ms=3, label="even lattice, to t = 6")
    a.set(yscale="log", xlabel="t", ylabel="rms speed / c", title="gas box at rest", ylim=(1e-16, 1))
    b.set(xlabel="t", ylabel="summation-density spread", title="lattice disorder")
    a.legend(fontsize=6, ncol=2)
    b.legend(fontsize=6)
    save(fig, d, "noise.png")


def energy_drift(d):
    data = rows(d, "long.csv")
    cases = list(dict.fromkeys(x["case"] for x in data))
    fig, axes = plt.subplots(1, len(cases), figsize=(5 * len(cases), 3.6))
    for ax, c in zip(axes, cases):
        for f in FORMULATIONS:
            r = [x for x in data if x["case"] == c and x["formulation"] == f]
            ax.plot([x["periods"] for x in r], [100 * x["energy"] for x in r], color=COLOUR[f], label=SHORT[f])
        ax.set(title=c, xlabel="t / period", ylabel="energy change [% of KE0]")
        ax.legend(fontsize=8)
    save(fig, d, "energy_drift.png")

    tip = rows(d, "plate_tip.csv")
    fig, ax = plt.subplots(figsize=(8, 3.4))
    for f in FORMULATIONS:
        r = [x for x in tip if x["formulation"] == f]
        ax.plot([x["time"] for x in r], [x["tip"] for x in r], color=COLOUR[f], label=SHORT[f])
    for k in range(1, 4):
        ax.axvline(227.6 * k, color="k", lw=0.6, ls=":")
    ax.set(xlabel="t [us]", ylabel="tip displacement [cm]", title="clamped plate (dotted: thin-plate periods)")
    ax.legend(fontsize=8)
    save(fig, d, "plate_tip.png")


def courant(d):
    data = rows(d, "courant.csv")
    cases = [("sod", "Sod L1 density"), ("block", "block energy change / KE0"), ("noh_1d", "Noh L1"), ("toro_3", "Toro 3 L1")]
    fig, axes = plt.subplots(1, len(cases), figsize=(15, 3.6))
    for ax, (c, label) in zip(axes, cases):
        stopped = []
        for f in FORMULATIONS:
            r = [x for x in data if x["case"] == c and x["formulation"] == f]
            ok = [x for x in r if x["status"] == "ok"]
            stops = [x for x in r if x["status"] != "ok"]
            ax.plot([x["courant"] for x in ok], [abs(x["value"]) for x in ok], "o-", ms=3, color=COLOUR[f], label=SHORT[f])
            stopped.extend((x["courant"], f) for x in stops)
        # Runs that stopped: crosses along the top of the panel.
        top = max((abs(x["value"]) for x in data if x["case"] == c and x["status"] == "ok"), default=1.0)
        for courant_number, f in stopped:
            ax.plot([courant_number], [1.5 * top], "x", color=COLOUR[f], ms=7)
        ax.set(xlabel="Courant number", ylabel=label, yscale="log")
    axes[0].legend(fontsize=8, title="x: stopped", title_fontsize=7)
    save(fig, d, "courant.png")


def main():
    directory = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "docs" / "stability"
    for plot in [rotation, riemann_profiles, noh_2d, collision, impact, tension, noise, energy_drift, courant]:
        plot(directory)


if __name__ == "__main__":
    main()
