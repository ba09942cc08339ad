"""The Python module `sph_solver` (crates/sph-py; imported as `sph`): the same solver as the `sph` command, from Python.

Pins: a Sod run from Python equals the CLI's run bit for bit (the CLI's snapshots read with
h5py); the exact Riemann solution gives Toro's star values; state arrays have the documented
shapes and dtypes; setting velocities changes the run; errors are `sph.SphError` subclasses with
the CLI's messages; Ctrl-C stops a run with KeyboardInterrupt; `run` releases the GIL; the
package ships its stubs and `py.typed`.
"""

import ast
import json
import os
import pathlib
import re
import signal
import struct
import subprocess
import sys
import textwrap
import threading
import time
import _thread

import h5py
import numpy as np
import pytest

import sph_solver as sph

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPH = ROOT / "target" / "release" / "sph"
SOD = ROOT / "cases" / "sod.toml"
FIELDS = ["position", "velocity", "density", "pressure", "internal_energy", "mass", "smoothing_length", "body"]


def run_cli(*args, check=True):
    """Runs the `sph` command from the repository root."""
    result = subprocess.run([str(SPH), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"sph {args} failed ({result.returncode}): {result.stderr}")
    return result


def uniform_gas(end_time=1.0e9, max_steps=None, particles=40):
    """A box of gas at rest between two walls: nothing happens, for as long as one likes."""
    dx = 1.0 / particles
    simulation = {"dimension": 1, "spacing": dx, "end_time": end_time}
    if max_steps is not None:
        simulation["max_steps"] = max_steps
    box = lambda name, lo, hi, wall: {  # noqa: E731
        "name": name,
        "material": "gas",
        "shape": {"type": "box", "min": [lo], "max": [hi]},
        "density": 1.0,
        "pressure": 1.0,
        "boundary": wall,
    }
    return sph.Case.from_dict(
        {
            "simulation": simulation,
            "materials": [{"name": "gas", "eos": {"type": "ideal-gas", "gamma": 1.4}}],
            "bodies": [box("gas", 0.0, 1.0, False), box("l", -0.1, 0.0, True), box("r", 1.0, 1.1, True)],
        }
    )


# --- bit-for-bit equality with the CLI ---------------------------------------------------------


@pytest.fixture(scope="module", params=["conventional", "moving-frame-form1"])
def cli_and_python(request, tmp_path_factory):
    """The CLI's Sod snapshots and the states Python collected at the same times."""
    formulation = request.param
    out = tmp_path_factory.mktemp(f"sod-{formulation}")
    run_cli(SOD, "--output", out, "--quiet", "--set", f"simulation.formulation={formulation}")
    case = sph.Case.from_toml(SOD)
    case.set("simulation.formulation", formulation)
    sim = sph.Simulation(case)
    states = [sim.state()]
    assert sim.run(callback=lambda s: states.append(s.state())) is True
    return sorted(out.glob("snapshot_*.h5")), states, sim


def test_sod_from_python_equals_the_cli_bit_for_bit(cli_and_python):
    files, states, _ = cli_and_python
    assert len(files) == len(states) == 3  # t = 0, 0.1 (output.times) and 0.2 (end_time)
    for path, state in zip(files, states):
        with h5py.File(path, "r") as f:
            assert f.attrs["time"] == state["time"]
            assert int(f.attrs["step"]) == state["step"]
            assert f.attrs["formulation"] == state["formulation"]
            for name in FIELDS:
                cli = f["particles"][name][()]
                assert cli.shape == state[name].shape, name
                # Exact equality: the same code, the same steps, the same clipping to output times.
                assert np.array_equal(cli, state[name]), f"{path.name}: {name} differs"
    assert states[-1]["step"] > 50 and states[-1]["time"] == 0.2


def test_a_total_lagrangian_bar_from_python_equals_the_cli_bit_for_bit(tmp_path):
    # The fourth formulation, on a solid: the stretched bar to t = 4 us, its stress included.
    bar = ROOT / "cases" / "stability_bar.toml"
    settings = ["simulation.formulation=total-lagrangian", "simulation.end_time=4.0"]
    run_cli(bar, "--output", tmp_path, "--quiet", *[a for s in settings for a in ("--set", s)])
    sim = sph.Simulation(sph.Case.from_toml(bar, settings))
    assert sim.formulation == "total-lagrangian"
    sim.run()
    last = sorted(tmp_path.glob("snapshot_*.h5"))[-1]
    with h5py.File(last, "r") as f:
        assert int(f.attrs["step"]) == sim.step_count
        for name in ["position", "velocity", "density", "stress"]:
            assert np.array_equal(f["particles"][name][()], getattr(sim, name)), name
    assert 0.9 < sim.diagnostics()["closest_pair"] <= 1.0


def test_write_snapshot_writes_the_cli_layout(cli_and_python, tmp_path):
    files, _, sim = cli_and_python
    mine = tmp_path / "python.h5"
    sim.write_snapshot(mine)
    with h5py.File(files[-1], "r") as cli, h5py.File(mine, "r") as py:
        assert dict(cli.attrs) == dict(py.attrs)
        names = []
        cli.visit(names.append)
        py_names = []
        py.visit(py_names.append)
        assert names == py_names  # /particles/* and the 1D /xdmf/position_xyz
        for name in names:
            if isinstance(cli[name], h5py.Dataset):
                assert cli[name].dtype == py[name].dtype, name
                assert np.array_equal(cli[name][()], py[name][()]), name


def test_read_snapshot_returns_the_files_arrays(cli_and_python):
    files, _, _ = cli_and_python
    snap = sph.read_snapshot(files[1])
    with h5py.File(files[1], "r") as f:
        assert snap["time"] == f.attrs["time"] == 0.1
        assert snap["step"] == int(f.attrs["step"])
        assert snap["dimension"] == 1 and snap["kernel"] == "cubic-spline"
        assert sorted(k for k in snap if isinstance(snap[k], np.ndarray)) == sorted(f["particles"])
        for name in f["particles"]:
            assert snap[name].dtype == f["particles"][name].dtype
            assert np.array_equal(snap[name], f["particles"][name][()])


def test_running_in_pieces_equals_one_run():
    case = sph.Case.from_toml(SOD)
    whole = sph.Simulation(case)
    whole.run()
    pieces = sph.Simulation(case)
    assert pieces.run(until=0.1) is True and pieces.time == 0.1
    pieces.run()
    for name in FIELDS:
        assert np.array_equal(getattr(whole, name), getattr(pieces, name)), name
    assert whole.step_count == pieces.step_count


# --- the exact solution ----------------------------------------------------------------------


def test_exact_star_values_are_toros():
    # Toro (2009), Table 4.3, test 1 (Sod): p* = 0.30313, u* = 0.92745, rho*L = 0.42632, rho*R = 0.26557.
    star = sph.exact.star()
    assert star["pressure"] == pytest.approx(0.30313, abs=5e-6)
    assert star["velocity"] == pytest.approx(0.92745, abs=5e-6)
    assert star["density_left"] == pytest.approx(0.42632, abs=5e-6)
    assert star["density_right"] == pytest.approx(0.26557, abs=5e-6)


def test_exact_sod_samples_the_star_region_and_the_initial_states():
    star = sph.exact.star()
    t = 0.2
    contact = 0.5 + star["velocity"] * t
    x = np.array([[0.6, contact - 0.02], [contact + 0.02, 0.8]])  # star left / star right
    w = sph.exact.sod(x, t)
    for name in ["density", "velocity", "pressure", "internal_energy"]:
        assert w[name].shape == x.shape and w[name].dtype == np.float64
    assert np.all(w["pressure"] == star["pressure"]) and np.all(w["velocity"] == star["velocity"])
    assert w["density"][0, 0] == w["density"][0, 1] == star["density_left"]
    assert w["density"][1, 0] == w["density"][1, 1] == star["density_right"]
    assert w["internal_energy"][1, 1] == pytest.approx(star["pressure"] / (0.4 * star["density_right"]))
    far = sph.exact.sod([0.01, 0.99], t)
    assert list(far["density"]) == [1.0, 0.125] and list(far["pressure"]) == [1.0, 0.1]
    initial = sph.exact.sod(0.7, 0.0)
    assert isinstance(initial["density"], float) and initial["density"] == 0.125


def test_exact_sod_takes_other_states_and_rejects_a_vacuum():
    # Toro's test 2 (123 problem): two rarefactions, p* = 0.00189.
    w = sph.exact.sod(0.5, 0.15, left=(1.0, -2.0, 0.4), right=(1.0, 2.0, 0.4))
    assert w["pressure"] == pytest.approx(0.00189, abs=5e-6)
    with pytest.raises(sph.SphError, match="vacuum"):
        sph.exact.sod(0.5, 0.1, left=(1.0, -20.0, 0.4), right=(1.0, 20.0, 0.4))
    with pytest.raises(sph.SphError, match="gamma"):
        sph.exact.sod(0.5, 0.1, gamma=1.0)


def test_exact_sedov_has_the_published_constant_and_conserves_the_energy():
    # Kamm and Timmes (2007): xi0 = 1.1538 for the cylindrical blast at gamma 5/3, so that
    # R = 1.1538 (E t^2 / rho)^(1/4); the density just behind the shock is (g + 1) / (g - 1) = 4.
    t = 0.1
    w = sph.exact.sedov([0.0, 0.2], t)
    radius = w["shock_radius"]
    assert radius == pytest.approx(1.1538 * t**0.5, rel=2e-4)
    behind = sph.exact.sedov(radius * (1 - 1e-9), t)
    assert behind["density"] == pytest.approx(4.0, rel=1e-6)
    assert sph.exact.sedov(1.5 * radius, t)["density"] == 1.0
    # The kinetic and internal energy inside the shock add up to the blast's energy (a
    # midpoint sum over rings 2 pi r dr).
    r = (np.arange(20000) + 0.5) * radius / 20000
    f = sph.exact.sedov(r, t)
    energy = np.sum((0.5 * f["density"] * f["velocity"] ** 2 + f["pressure"] / (2.0 / 3.0)) * 2 * np.pi * r)
    assert energy * radius / 20000 == pytest.approx(1.0, rel=2e-3)
    with pytest.raises(sph.SphError, match="`t`"):
        sph.exact.sedov(0.1, 0.0)
    with pytest.raises(sph.SphError, match="dimension"):
        sph.exact.sedov(0.1, 0.1, dimension=4)


def test_exact_noh_has_the_plateau_and_the_inflow():
    # 2D, gamma 5/3: the shock at (g - 1) t / 2 = t / 3, the gas behind it at rest at density
    # ((g + 1) / (g - 1))^2 = 16 with e = 1/2; ahead of it rho = 1 + t / r flowing in at 1.
    t = 0.6
    w = sph.exact.noh(np.array([0.1, 0.4]), t)
    assert w["shock_radius"] == pytest.approx(0.2)
    assert w["density"][0] == pytest.approx(16.0) and w["velocity"][0] == 0.0
    assert w["internal_energy"][0] == pytest.approx(0.5)
    assert w["density"][1] == pytest.approx(1.0 + t / 0.4) and w["velocity"][1] == -1.0
    assert sph.exact.noh(0.1, t, dimension=3)["density"] == pytest.approx(64.0)


def test_exact_gresho_is_the_steady_vortex():
    w = sph.exact.gresho(np.array([0.1, 0.2, 0.3, 0.5]))
    assert list(w["velocity"]) == pytest.approx([0.5, 1.0, 0.5, 0.0])
    # The radial balance dp/dr = rho v^2 / r, by central differences.
    r, e = np.linspace(0.01, 0.45, 50), 1e-6
    dpdr = (sph.exact.gresho(r + e)["pressure"] - sph.exact.gresho(r - e)["pressure"]) / (2 * e)
    assert dpdr == pytest.approx(sph.exact.gresho(r)["velocity"] ** 2 / r, abs=1e-5)
    assert sph.exact.gresho(0.0)["pressure"] == 5.0


# --- state arrays ----------------------------------------------------------------------------


def test_state_arrays_have_the_right_shapes_and_dtypes():
    sim = sph.Simulation(sph.Case.from_toml(SOD))
    n = len(sim)
    assert n == 110 and sim.active_count == 100 and sim.dimension == 1
    for name in ["position", "velocity"]:
        a = getattr(sim, name)
        assert a.shape == (n, 1) and a.dtype == np.float64, name
    for name in ["density", "pressure", "mass", "internal_energy", "smoothing_length"]:
        a = getattr(sim, name)
        assert a.shape == (n,) and a.dtype == np.float64, name
    assert sim.body.shape == (n,) and sim.body.dtype == np.int32
    assert set(np.unique(sim.body)) == {0, 1, 2, 3}
    # Gas scenes carry no stress.
    assert sim.stress is None and sim.plastic_strain is None and sim.von_mises is None
    assert "stress" not in sim.state()
    assert sim.time == 0.0 and sim.step_count == 0 and sim.dt > 0
    assert sim.formulation == "conventional" and sim.kernel == "cubic-spline"

    tube = sph.Simulation(sph.Case.from_toml(ROOT / "cases" / "shock_tube_2d.toml"))
    assert tube.position.shape == (len(tube), 2) == tube.velocity.shape
    assert tube.diagnostics()["momentum"].shape == (2,)


def test_arrays_are_in_id_order_after_the_solver_re_sorts(tmp_path):
    # The 2D tube's two bodies interleave in the cell rows, so the solver re-sorts them as it is
    # made; every array, and the snapshot the CLI writes, stays in the order they were made in.
    case = sph.Case.from_toml(ROOT / "cases" / "shock_tube_2d.toml")
    case.set("simulation.reorder_threshold", 0.0)
    sim = sph.Simulation(case)
    n = len(sim)
    assert np.array_equal(sim.id, np.arange(n, dtype=np.int32)) and sim.id.dtype == np.int32
    body0, x0 = sim.body, sim.position
    # Built in order: the left body first, lattice rows inside each.
    assert np.all(np.diff(body0) >= 0)
    sim.run(until=0.02)
    assert np.array_equal(sim.body, body0)
    kept_case = sph.Case.from_toml(ROOT / "cases" / "shock_tube_2d.toml")
    kept_case.set("simulation.reorder_threshold", 1.0)
    kept = sph.Simulation(kept_case)
    kept.run(until=0.02)
    assert np.array_equal(sim.position, kept.position) and not np.array_equal(sim.position, x0)
    run_cli(ROOT / "cases" / "shock_tube_2d.toml", "--output", tmp_path, "--quiet", "--force",
            "--set", "simulation.end_time=0.02", "--set", "output.fields=[]")
    last = sorted(tmp_path.glob("snapshot_*.h5"))[-1]
    with h5py.File(last) as f:
        assert np.array_equal(f["particles/id"][:], np.arange(n))
        assert np.array_equal(f["particles/body"][:], body0)


def test_solid_scenes_carry_stress_equal_to_the_cli(tmp_path):
    # The paper's block impact (cases/block.toml, steel with strength), shortened.
    out = tmp_path / "block"
    run_cli(ROOT / "cases" / "block.toml", "--output", out, "--quiet", "--set", "simulation.end_time=0.3")
    sim = sph.Simulation(sph.Case.from_toml(ROOT / "cases" / "block.toml", ["simulation.end_time=0.3"]))
    n = len(sim)
    assert sim.stress.shape == (n, 2, 2) and sim.stress.dtype == np.float64
    assert sim.plastic_strain.shape == (n,) == sim.von_mises.shape
    sim.run()
    state = sim.state()
    with h5py.File(sorted(out.glob("snapshot_*.h5"))[-1], "r") as f:
        assert f.attrs["time"] == sim.time == 0.3
        for name in FIELDS + ["stress", "von_mises", "plastic_strain"]:
            assert np.array_equal(f["particles"][name][()], state[name]), name
    assert np.array_equal(sim.stress, state["stress"]) and np.any(sim.stress != 0)
    assert np.allclose(sim.stress, np.swapaxes(sim.stress, 1, 2), rtol=0, atol=1e-15)  # Cauchy: symmetric


def test_johnson_cook_scenes_carry_temperature_and_damage():
    # The Johnson-Cook bar (cases/taylor_bar_jc.toml), coarse and short, with damage added:
    # plastic work heats the particles at the wall, and the arrays the models declare appear.
    overrides = ["simulation.spacing=0.16", "simulation.end_time=4.0",
                 'materials.0.damage={type="johnson-cook", d1=0.05, d2=3.44, d3=-2.12}']
    sim = sph.Simulation(sph.Case.from_toml(ROOT / "cases" / "taylor_bar_jc.toml", overrides))
    n = len(sim)
    assert sim.temperature.shape == (n,) == sim.damage.shape
    assert np.all(sim.temperature == 293.15) and np.all(sim.damage == 0)
    sim.run()
    assert sim.temperature.max() > 300 and sim.temperature.min() >= 293.15
    assert sim.plastic_strain.max() > 0.1 and 0 < sim.damage.max() <= 1
    assert set(["temperature", "damage", "plastic_strain"]) <= set(sim.state())
    elastic = sph.Simulation(sph.Case.from_toml(SOD))
    assert elastic.temperature is None and elastic.damage is None


def test_state_arrays_are_copies():
    sim = sph.Simulation(sph.Case.from_toml(SOD))
    rho = sim.density
    rho[:] = -1.0
    assert np.all(sim.density > 0)


def test_diagnostics_are_the_conserved_totals():
    # The totals of the state arrays, summed here: in a gas scene over the evolving particles
    # (they come first; the walls are held and left out), with `velocity` the velocity at the
    # current time (the leapfrog's half-step velocity synchronised), as the solver sums them.
    sim = sph.Simulation(sph.Case.from_toml(SOD))
    initial = sim.diagnostics()["total_energy"]
    sim.run()
    d = sim.diagnostics()
    active = sim.active_count
    m, v, e = sim.mass[:active], sim.velocity[:active], sim.internal_energy[:active]
    assert d["mass"] == pytest.approx(np.sum(m), rel=1e-14)
    assert d["momentum"] == pytest.approx(np.sum(m[:, None] * v, axis=0), rel=1e-12, abs=1e-15)
    assert d["kinetic_energy"] == pytest.approx(0.5 * np.sum(m * np.sum(v * v, axis=1)), rel=1e-12)
    assert d["internal_energy"] == pytest.approx(np.sum(m * e), rel=1e-12)
    assert d["total_energy"] == pytest.approx(np.sum(m * (0.5 * np.sum(v * v, axis=1) + e)), rel=1e-12)
    assert d["time"] == 0.2 and d["step"] == sim.step_count
    # And what they must be: the gas's mass (docs/theory.md, section 9.1); the walls' impulse
    # t (p_L - p_R), which conventional SPH keeps to round-off while no wave has reached the
    # walls' neighbours (at 100 particles the smoothed waves touch them by t = 0.2: 1.3e-8
    # measured, against 3e-15 at 400); and the total energy, which drifts by +1.10e-3 (measured;
    # within 10%, the margin of tests/conservation.rs).
    assert d["mass"] == pytest.approx(0.5625, rel=1e-12)
    assert d["momentum"][0] == pytest.approx(0.18, rel=1e-7)
    assert d["total_energy"] / initial - 1.0 == pytest.approx(1.10e-3, rel=0.1)


def test_diagnostics_count_a_clamps_internal_energy():
    # In a solid scene the boundary particles of a clamp evolve stress (only their motion is
    # prescribed), so their strain energy is part of the internal energy; their mass and motion
    # are not part of the totals.
    case = sph.Case.from_toml(ROOT / "cases" / "stability_plate.toml", ["simulation.end_time=20.0"])
    sim = sph.Simulation(case)
    sim.run()
    d = sim.diagnostics()
    active = sim.active_count
    assert 0 < active < len(sim)
    m, v, e = sim.mass, sim.velocity, sim.internal_energy
    assert d["mass"] == pytest.approx(np.sum(m[:active]), rel=1e-14)
    assert d["momentum"] == pytest.approx(np.sum(m[:active, None] * v[:active], axis=0), rel=1e-12, abs=1e-18)
    assert d["kinetic_energy"] == pytest.approx(0.5 * np.sum(m[:active] * np.sum(v[:active] ** 2, axis=1)), rel=1e-12)
    assert d["internal_energy"] == pytest.approx(np.sum(m * e), rel=1e-12)
    clamp = np.sum(m[active:] * e[active:])
    assert clamp > 1e-3 * d["internal_energy"], f"the clamp holds {clamp:e} of {d['internal_energy']:e}"


def test_setting_velocities_changes_the_run():
    case = sph.Case.from_toml(SOD)
    plain = sph.Simulation(case)
    pushed = sph.Simulation(case)
    v = pushed.velocity
    active = pushed.active_count
    v[:active, 0] += 0.25
    pushed.velocity = v
    assert np.array_equal(pushed.velocity, v)
    mass = pushed.diagnostics()["mass"]
    assert pushed.diagnostics()["momentum"][0] == pytest.approx(0.25 * mass, rel=1e-12)
    plain.run(until=0.05)
    pushed.run(until=0.05)
    assert not np.array_equal(plain.position, pushed.position)
    # The whole tube drifted right (until the wall): the mean gas position moved by about 0.25 t.
    drift = np.mean(pushed.position[:active, 0] - plain.position[:active, 0])
    assert 0.005 < drift < 0.0125


def test_setting_velocities_of_the_wrong_shape_is_an_error():
    sim = sph.Simulation(sph.Case.from_toml(SOD))
    with pytest.raises(sph.SphError, match=r"velocity must have shape \(110, 1\), not \[110\]"):
        sim.velocity = np.zeros(110)
    with pytest.raises(sph.SphError, match="not finite"):
        sim.velocity = np.full((110, 1), np.nan)
    sim.velocity = [[0.0]] * 110  # any array-like of the right shape


# --- the run loop ----------------------------------------------------------------------------


def test_callback_sees_the_output_times_and_can_stop_the_run():
    sim = sph.Simulation(sph.Case.from_toml(SOD))
    times = []
    assert sim.run(callback=lambda s: times.append(s.time)) is True
    assert times == [0.1, 0.2]

    sim = sph.Simulation(sph.Case.from_toml(SOD))
    times = []
    assert sim.run(callback=lambda s: times.append(s.time), every=0.05) is True
    assert times == pytest.approx([0.05, 0.1, 0.15, 0.2], abs=1e-15)

    sim = sph.Simulation(sph.Case.from_toml(SOD))
    times = []

    def stop_after_first(s):
        times.append(s.time)
        return False

    assert sim.run(callback=stop_after_first) is False
    assert times == [0.1] and sim.time == 0.1


def test_max_steps_stops_the_run_as_in_the_cli():
    sim = sph.Simulation(uniform_gas(end_time=1.0, max_steps=7))
    assert sim.run() is False
    assert sim.step_count == 7


def test_callback_exceptions_propagate():
    sim = sph.Simulation(sph.Case.from_toml(SOD))

    def fail(_):
        raise ValueError("from the callback")

    with pytest.raises(ValueError, match="from the callback"):
        sim.run(callback=fail)
    assert sim.time == 0.1


# --- cases -----------------------------------------------------------------------------------


def test_case_constructors_and_set():
    text = SOD.read_text()
    from_file = sph.Case.from_toml(SOD)
    assert sph.Case.from_str(text) == from_file
    assert sph.Case.from_dict(from_file.to_dict()) == from_file
    assert sph.Case.from_str(from_file.to_toml()) == from_file
    assert from_file.output_times == [0.1, 0.2]

    case = from_file.copy()
    case.set("simulation.formulation", "moving-frame-form2")
    case.set("simulation.courant", 0.3)
    case.set("simulation.spacing", "0.005")  # a str is the text after `=` of --set
    case.set("bodies.0.density=2")
    case.set("output.times", [0.05, 0.15])
    d = case.to_dict()
    assert d["simulation"]["formulation"] == "moving-frame-form2"
    assert d["simulation"]["courant"] == 0.3 and d["simulation"]["spacing"] == 0.005
    assert d["bodies"][0]["density"] == 2.0
    assert case.output_times == [0.05, 0.15, 0.2]
    assert from_file.to_dict()["simulation"]["formulation"] == "conventional"
    assert sph.Case.from_str(text, ["simulation.formulation=moving-frame-form1"]).to_dict()[
        "simulation"
    ]["formulation"] == "moving-frame-form1"
    assert sph.formulations() == ["conventional", "moving-frame-form1", "moving-frame-form2", "total-lagrangian"]
    assert sph.formulations(fluids=True) == ["conventional", "moving-frame-form1", "moving-frame-form2"]
    assert sph.kernels() == ["cubic-spline", "quintic-spline", "wendland-c2", "wendland-c4"]
    for name in sph.formulations(fluids=True):
        case.set("simulation.formulation", name)
    with pytest.raises(sph.CaseError, match="simulation.formulation"):
        case.set("simulation.formulation", "total-lagrangian")
    for name in sph.kernels():
        case.set("simulation.kernel", name)


def test_from_dict_accepts_numpy_values():
    d = sph.Case.from_toml(SOD).to_dict()
    d["simulation"]["spacing"] = np.float64(0.02)
    d["simulation"]["dimension"] = np.int64(1)
    d["bodies"][0]["shape"]["max"] = np.array([0.5])
    case = sph.Case.from_dict(d)
    assert case.to_dict()["simulation"]["spacing"] == 0.02


# --- errors ----------------------------------------------------------------------------------


def test_error_classes():
    assert issubclass(sph.CaseError, sph.SphError) and issubclass(sph.InstabilityError, sph.SphError)
    assert issubclass(sph.SphError, Exception)
    assert sph.CaseError is not sph.InstabilityError


@pytest.mark.parametrize(
    "edit",
    [
        ("courant = 0.6", "courant = 2.5"),  # out of range
        ("end_time = 0.2", "end_time = 0.2\nfoo = 1"),  # unknown key, with its line
        ('formulation = "conventional"', 'formulation = "moving-frame-form3"'),  # unknown name
        ("density = 0.125", "density = -0.125"),  # negative density
    ],
)
def test_case_errors_carry_the_cli_message(edit, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SOD.read_text().replace(*edit, 1))
    cli = run_cli(bad, "--output", tmp_path / "out", "--quiet", check=False)
    assert cli.returncode == 2
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_toml(bad)
    assert cli.stderr.strip() == f"error: {error.value}"
    with pytest.raises(sph.CaseError) as from_text:
        sph.Case.from_str(bad.read_text())
    assert str(error.value) == f"in {bad}: {from_text.value}"


@pytest.mark.parametrize("name", ["../../sec-escape", "/tmp/sec-abs"])
def test_a_case_name_that_is_a_path_is_refused_as_by_the_cli(name, tmp_path):
    # Issue 21: a case file cannot choose where its output goes; `sph.Case` refuses the same
    # names as the CLI, with the same message, in every way a case is made or changed.
    bad = tmp_path / "received.toml"
    bad.write_text(SOD.read_text().replace('name = "sod"', f"name = {json.dumps(name)}", 1))
    line = SOD.read_text().splitlines().index('name = "sod"') + 1
    cli = subprocess.run([str(SPH), str(bad), "--quiet"], cwd=tmp_path, capture_output=True, text=True)
    assert cli.returncode == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["received.toml"]
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_toml(bad)
    assert cli.stderr.strip() == f"error: {error.value}"
    assert error.value.key == "simulation.name" and error.value.line == line
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_str(bad.read_text())
    assert error.value.key == "simulation.name"
    case = sph.Case.from_toml(SOD)
    with pytest.raises(sph.CaseError) as error:
        case.set("simulation.name", name)
    assert error.value.key == "simulation.name" and case == sph.Case.from_toml(SOD)
    d = case.to_dict()
    d["simulation"]["name"] = name
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_dict(d)
    assert error.value.key == "simulation.name"
    d["simulation"]["name"] = "sod"
    d["output"]["directory"] = name
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_dict(d)
    assert error.value.key == "output.directory"


def test_set_errors_carry_the_cli_message(tmp_path):
    for assignment in ["simulation.formulation=moving-frame-form3", "simulation.courant=0", "bodies.9.density=1"]:
        cli = run_cli(SOD, "--output", tmp_path / "out", "--quiet", "--set", assignment, check=False)
        assert cli.returncode == 2
        case = sph.Case.from_toml(SOD)
        key, value = assignment.split("=")
        with pytest.raises(sph.CaseError) as error:
            case.set(key, value)
        # The CLI names the argument; Python names the key alone.
        assert cli.stderr.strip() == f"error: in the argument `--set {assignment}`: {error.value}"
        assert case == sph.Case.from_toml(SOD)  # unchanged
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_toml(SOD).set("simulation.courant", 3)
    assert error.value.key == "simulation.courant"
    assert str(error.value) == "`simulation.courant`: must be in (0, 2], not 3"


def test_case_error_details():
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_str(SOD.read_text().replace("end_time = 0.2", "end_time = 0.2\nfoo = 1"))
    end_time_line = SOD.read_text().splitlines().index("end_time = 0.2") + 1
    assert error.value.key == "simulation.foo" and error.value.line == end_time_line + 1
    with pytest.raises(sph.CaseError, match="cannot read the case"):
        sph.Case.from_toml(ROOT / "cases" / "no-such-case.toml")
    with pytest.raises(sph.CaseError, match=r"`simulation.end_time`: is None"):
        sph.Case.from_dict({"simulation": {"end_time": None}})
    with pytest.raises(sph.CaseError, match="missing field"):
        sph.Case.from_dict({})
    with pytest.raises(sph.CaseError) as error:
        sph.Case.from_dict({**sph.Case.from_toml(SOD).to_dict(), "materials": []})
    assert error.value.key == "materials" and error.value.line is None
    with pytest.raises(sph.SphError, match="finite"):
        sph.Simulation(sph.Case.from_toml(SOD)).run(until=float("nan"))


def test_instability_error_carries_the_cli_message_and_state(tmp_path):
    # Form 2 on the paper's Sod stops at the 8:1 contact (README); the CLI exits 3.
    out = tmp_path / "form2"
    cli = run_cli(SOD, "--output", out, "--quiet", "--set", "simulation.formulation=moving-frame-form2", check=False)
    assert cli.returncode == 3
    case = sph.Case.from_toml(SOD)
    case.set("simulation.formulation", "moving-frame-form2")
    sim = sph.Simulation(case)
    with pytest.raises(sph.InstabilityError) as error:
        sim.run()
    assert cli.stderr.startswith(f"error: {error.value} (last snapshot: ")
    e = error.value
    assert e.step == sim.step_count and e.time == sim.time and 0 <= e.particle < len(sim) and e.reason
    assert f"step {e.step}" in str(e)
    # The state left for inspection is the one the CLI wrote as its last snapshot.
    with h5py.File(sorted(out.glob("snapshot_*.h5"))[-1], "r") as f:
        assert int(f.attrs["step"]) == e.step
        for name in FIELDS:
            assert np.array_equal(f["particles"][name][()], getattr(sim, name)), name


# --- Ctrl-C and the GIL ----------------------------------------------------------------------


CTRL_C_CHILD = textwrap.dedent(
    """
    import json, signal, sys
    # Python's own Ctrl-C handler, as an interactive interpreter has it (a CI runner may start
    # processes with SIGINT ignored, which Python then leaves alone).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    sys.path.insert(0, {tests!r})
    from test_python_api import uniform_gas
    import sph_solver as sph
    sim = sph.Simulation(uniform_gas())
    print("running", flush=True)
    try:
        sim.run()
        print(json.dumps({{"finished": True}}), flush=True)
    except KeyboardInterrupt:
        steps = sim.step_count
        sim.step()  # still usable
        print(json.dumps({{"interrupted": True, "steps": steps, "after": sim.step_count}}), flush=True)
    """
)


def test_ctrl_c_stops_a_run_with_keyboard_interrupt():
    child = subprocess.Popen(
        [sys.executable, "-c", CTRL_C_CHILD.format(tests=str(pathlib.Path(__file__).parent))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "running"
        time.sleep(0.5)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        child.kill()
    assert child.returncode == 0, err
    report = json.loads(out)
    assert report["interrupted"] and report["steps"] > 0 and report["after"] == report["steps"] + 1


def test_run_releases_the_gil_and_a_thread_can_interrupt_it():
    # The thread can only tick while `run` holds no GIL. After 50 ticks it interrupts the main
    # thread (as Ctrl-C would); were the GIL held, the run would end only at max_steps, without
    # KeyboardInterrupt.
    sim = sph.Simulation(uniform_gas(max_steps=5_000_000, particles=100))
    started = threading.Event()
    ticks = []

    def ticker():
        started.wait()
        while len(ticks) < 50:
            ticks.append(time.perf_counter())
            time.sleep(0.002)
        _thread.interrupt_main()

    # Python's own Ctrl-C handler (see CTRL_C_CHILD), which interrupt_main() triggers.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        thread = threading.Thread(target=ticker)
        thread.start()
        begin = time.perf_counter()
        started.set()
        with pytest.raises(KeyboardInterrupt):
            sim.run()
        end = time.perf_counter()
        thread.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert len(ticks) == 50 and begin < ticks[0] and ticks[-1] < end
    assert 0 < sim.step_count < 5_000_000


# --- packaging -------------------------------------------------------------------------------


def test_the_package_ships_stubs_and_py_typed():
    package = pathlib.Path(sph.__file__).parent
    assert (package / "py.typed").is_file()
    stub = package / "_sph.pyi"
    assert stub.is_file()
    tree = ast.parse(stub.read_text())
    stubbed = {
        node.name for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef)) and not node.name.startswith("_")
    }
    native = {name for name in dir(sph._sph) if not name.startswith("_")}
    assert native <= stubbed, native - stubbed
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    for cls in [sph.Case, sph.Simulation]:
        members = {n.name for n in classes[cls.__name__].body if isinstance(n, ast.FunctionDef)}
        public = {name for name in dir(cls) if not name.startswith("_")}
        assert public <= members, public - members


def test_the_stubs_match_the_module(tmp_path):
    # mypy's stubtest imports the compiled module and compares every signature, default and
    # class with the stubs (run outside the repository so that it finds the installed package).
    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "sph_solver._sph", "sph_solver.exact"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_everything_has_a_docstring():
    objects = [sph, sph.exact, sph.SphError, sph.CaseError, sph.InstabilityError]
    objects += [sph.formulations, sph.kernels, sph.read_snapshot, sph.exact.sod, sph.exact.star]
    for cls in [sph.Case, sph.Simulation]:
        objects.append(cls)
        objects += [getattr(cls, name) for name in dir(cls) if not name.startswith("_")]
    for obj in objects:
        assert obj.__doc__ and obj.__doc__.strip(), obj
    assert sph.Case.__module__ == "sph_solver" and sph.SphError.__module__ == "sph_solver"


def test_the_formulation_example_writes_its_png(tmp_path):
    png = tmp_path / "compare.png"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "compare_formulations.py"), "--output", str(png)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    # The image header: one 5 x 4 inch panel per formulation at 120 dpi.
    width, height = struct.unpack(">II", data[16:24])
    assert (width, height) == (5 * 120 * len(sph.formulations(fluids=True)), 4 * 120)
    lines = {line.split()[0]: line for line in result.stdout.splitlines() if line.split()}
    l1 = {name: float(re.search(r"L1 = ([0-9.]+)", lines[name]).group(1)) for name in sph.formulations(fluids=True)}
    # The example's L1 density errors are those of tests/validation_sod.rs at 100 particles:
    # below its bounds (0.026, 0.022), and not far below what it measured (0.0207, 0.0171), which
    # would mean the example compares the wrong arrays.
    assert 0.8 * 0.0207 < l1["conventional"] < 0.026, lines["conventional"]
    assert 0.8 * 0.0171 < l1["moving-frame-form1"] < 0.022, lines["moving-frame-form1"]
    assert "t = 0.2000" in lines["conventional"] and "t = 0.2000" in lines["moving-frame-form1"]
    # Form 2 stops at the paper's 8:1 contact (tests/stability_shocks.rs: step 51).
    assert "unstable at step 51" in lines["moving-frame-form2"], lines["moving-frame-form2"]
