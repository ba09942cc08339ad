"""Sod's shock tube with the three formulations for fluids, against the exact solution.

Runs ``cases/sod.toml`` (Vignjevic et al. 2009, section 5.1) once per formulation from Python
and plots each run's density beside the exact Riemann solution at the time the run reached,
with the L1 density error over 0.1 < x < 0.9. ``moving-frame-form2`` goes unstable at the
paper's 8:1 contact (see the README); its panel shows the state where it stopped.

    python examples/compare_formulations.py                    # writes out/compare_formulations.png
    python examples/compare_formulations.py --spacing 0.0025   # 400 particles
    python examples/compare_formulations.py --set bodies.1.density=0.6 --set bodies.3.density=0.6

Needs the module (``pip install ./crates/sph-py``) and matplotlib.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only: no display needed

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sph_solver as sph  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run(case_path, formulation, overrides):
    """Runs one formulation to the end time (or to where it goes unstable)."""
    case = sph.Case.from_toml(case_path, overrides)
    case.set("simulation.formulation", formulation)
    sim = sph.Simulation(case)
    try:
        sim.run()
        note = None
    except sph.InstabilityError as error:
        note = f"unstable at step {error.step}, t = {error.time:.3f}"
    return case, sim, note


def exact_states(case):
    """The left and right states (density, velocity, pressure) and gamma of a Sod-like case."""
    d = case.to_dict()
    gamma = d["materials"][0]["eos"]["gamma"]
    gas = [b for b in d["bodies"] if not b.get("boundary", False)]
    left, right = sorted(gas, key=lambda b: b["shape"]["min"][0])
    state = lambda b: (b["density"], (b.get("velocity") or [0.0])[0], b["pressure"])  # noqa: E731
    return state(left), state(right), gamma, right["shape"]["min"][0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default=ROOT / "cases" / "sod.toml", type=pathlib.Path)
    parser.add_argument("--spacing", type=float, help="particle spacing (default: the case's)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="as the CLI's --set")
    parser.add_argument("--output", default=ROOT / "out" / "compare_formulations.png", type=pathlib.Path)
    args = parser.parse_args()
    overrides = list(args.set) + ([f"simulation.spacing={args.spacing}"] if args.spacing else [])

    names = sph.formulations(fluids=True)
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4), sharey=True, constrained_layout=True)
    for ax, name in zip(axes, names):
        case, sim, note = run(args.case, name, overrides)
        left, right, gamma, x0 = exact_states(case)
        gas = slice(0, sim.active_count)  # evolving particles first; the walls follow
        x, rho = sim.position[gas, 0], sim.density[gas]
        fine = np.linspace(x.min(), x.max(), 2000)
        exact = sph.exact.sod(fine, sim.time, left=left, right=right, gamma=gamma, x0=x0)["density"]
        inside = (x > 0.1) & (x < 0.9)
        at_particles = sph.exact.sod(x, sim.time, left=left, right=right, gamma=gamma, x0=x0)["density"]
        l1 = np.mean(np.abs(rho[inside] - at_particles[inside]))
        ax.plot(fine, exact, "k-", lw=1, label="exact")
        ax.plot(x, rho, "o", ms=3, mfc="none", label=f"SPH, {len(x)} particles")
        ax.set_title(f"{name}\n" + (note or f"t = {sim.time:g}, L1(density) = {l1:.4f}"), fontsize=10)
        ax.set_xlabel("x")
        ax.legend(loc="upper right", fontsize=8)
        print(f"{name:20s} t = {sim.time:.4f}  steps = {sim.step_count:5d}  L1 = {l1:.4f}  {note or ''}")
    axes[0].set_ylabel("density")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
