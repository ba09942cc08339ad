"""Bodies and initial state from numpy: a Sod tube built from arrays equals `cases/sod.toml` bit
for bit; the initial-value setters change the state before the first step with shape and sign
checks raising `sph.CaseError`; a case file's STL and CSV bodies load from Python too.
"""

import pathlib

import numpy as np
import pytest

import sph_solver as sph

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOD = ROOT / "cases" / "sod.toml"
FIELDS = ["position", "velocity", "density", "pressure", "internal_energy", "mass", "smoothing_length", "body"]


def sod_without_bodies():
    d = sph.Case.from_toml(SOD).to_dict()
    del d["bodies"]
    return sph.Case.from_dict(d)


def lattice(lo, hi, dx=0.01):
    """The cell centres of a box's lattice, as the `box` shape places them."""
    n = round((hi - lo) / dx)
    return lo + (np.arange(n) + 0.5) * dx


def sod_from_arrays(per_particle):
    case = sod_without_bodies()
    for name, lo, hi, rho, p, wall in [
        ("left", 0.0, 0.5, 1.0, 1.0, False),
        ("right", 0.5, 1.0, 0.125, 0.1, False),
        ("left-wall", -0.05, 0.0, 1.0, 1.0, True),
        ("right-wall", 1.0, 1.05, 0.125, 0.1, True),
    ]:
        x = lattice(lo, hi)
        if per_particle:
            rho, p = np.full(len(x), rho), np.full(len(x), p)
        case.add_body(name, "air", x[:, None], density=rho, pressure=p, boundary=wall)
    return case


@pytest.mark.parametrize("per_particle", [False, True])
def test_a_sod_tube_from_arrays_is_the_case_file_bit_for_bit(per_particle):
    from_file = sph.Simulation(sph.Case.from_toml(SOD))
    from_arrays = sph.Simulation(sod_from_arrays(per_particle))
    for field in FIELDS:
        assert np.array_equal(getattr(from_arrays, field), getattr(from_file, field)), field
    from_file.run()
    from_arrays.run()
    assert from_arrays.time == from_file.time == 0.2
    for field in FIELDS:
        assert np.array_equal(getattr(from_arrays, field), getattr(from_file, field)), field


def test_add_body_checks_name_the_key():
    case = sod_without_bodies()
    with pytest.raises(sph.CaseError) as e:
        case.add_body("b", "air", np.zeros((3, 2)), density=1.0)
    assert e.value.key == "bodies[0].position"
    with pytest.raises(sph.CaseError) as e:
        case.add_body("b", "air", np.zeros((3, 1)))
    assert e.value.key == "bodies[0].density"
    with pytest.raises(sph.CaseError) as e:
        case.add_body("b", "air", [[0.1], [0.2]], density=[1.0, -1.0])
    assert e.value.key == "bodies[0].shape" and "density" in str(e.value)
    with pytest.raises(sph.CaseError) as e:
        case.add_body("b", "steel", [[0.1], [0.2]], density=1.0)
    assert e.value.key == "bodies[0].material"
    with pytest.raises(sph.CaseError) as e:
        sph.Simulation(case)
    assert e.value.key == "bodies"
    # A failed add leaves the case as it was.
    case.add_body("b", "air", [[0.1], [0.2]], density=1.0, pressure=1.0, mass=[0.5, 0.25])
    assert len(case.to_dict()["bodies"]) == 1
    assert np.array_equal(sph.Simulation(case).mass, [0.5, 0.25])


def test_initial_values_are_set_before_the_first_step_with_checks():
    sim = sph.Simulation(sph.Case.from_toml(SOD))
    n, gamma = len(sim), 1.4
    e = sim.internal_energy
    rho = sim.density * np.linspace(1.0, 1.1, n)
    sim.density = rho
    assert np.array_equal(sim.density, rho)
    # The pressure follows from the equation of state at the kept internal energy.
    assert np.allclose(sim.pressure, (gamma - 1.0) * rho * e, rtol=1e-15, atol=0)
    p = np.linspace(0.1, 1.0, n)
    sim.pressure = p
    assert np.allclose(sim.internal_energy, p / ((gamma - 1.0) * rho), rtol=1e-15, atol=0)
    assert np.allclose(sim.pressure, p, rtol=1e-14, atol=0)
    velocity = np.full((n, 1), 0.25)
    sim.velocity = velocity
    sim.internal_energy = np.full(n, 2.0)
    # The rebuild for the energy kept the velocity and density set before it.
    assert np.array_equal(sim.velocity, velocity) and np.array_equal(sim.density, rho)
    for field, value, words in [
        ("density", np.ones(n - 1), "shape"),
        ("density", -np.ones(n), "positive"),
        ("internal_energy", -np.ones(n), "non-negative"),
        ("pressure", np.full(n, np.nan), "nan"),
        ("deviatoric_stress", np.zeros((n, 3, 3)), "strength"),
    ]:
        with pytest.raises(sph.CaseError) as e:
            setattr(sim, field, value)
        assert e.value.key == field and words in str(e.value).lower(), str(e.value)
    sim.step()
    with pytest.raises(sph.CaseError) as e:
        sim.density = rho
    assert "before the first step" in str(e.value)


def solid_block():
    return sph.Case.from_dict({
        "simulation": {"dimension": 2, "spacing": 0.1, "end_time": 1.0},
        "materials": [{
            "name": "steel",
            "eos": {"type": "linear", "bulk_modulus": 1.6, "reference_density": 7.8},
            "strength": {"type": "elastic", "shear_modulus": 0.8},
        }],
        "bodies": [{"name": "b", "material": "steel", "density": 7.8,
                    "shape": {"type": "box", "min": [0, 0], "max": [1, 1]}}],
    })


def test_a_pre_stressed_solid():
    sim = sph.Simulation(solid_block())
    n = len(sim)
    s = np.zeros((n, 3, 3))
    s[:, 0, 1] = s[:, 1, 0] = 0.01
    sim.deviatoric_stress = s
    assert np.array_equal(sim.deviatoric_stress, s)
    assert np.allclose(sim.stress[:, 0, 1], 0.01)
    bad = s.copy()
    bad[:, 0, 0] = 0.01
    with pytest.raises(sph.CaseError) as e:
        sim.deviatoric_stress = bad
    assert "traceless" in str(e.value)
    bad = s.copy()
    bad[:, 1, 0] = 0.0
    with pytest.raises(sph.CaseError) as e:
        sim.deviatoric_stress = bad
    assert "symmetric" in str(e.value)


def test_a_case_files_csv_and_stl_bodies_load_from_python(tmp_path):
    lo, hi = 0.0, 1.0
    corners = lambda i: [hi if i & 1 else lo, hi if i & 2 else lo, hi if i & 4 else lo]  # noqa: E731
    faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    text = "solid cube\n"
    for f in faces:
        for t in ([f[0], f[1], f[2]], [f[0], f[2], f[3]]):
            text += "facet normal 0 0 0\nouter loop\n"
            text += "".join("vertex {} {} {}\n".format(*corners(v)) for v in t)
            text += "endloop\nendfacet\n"
    (tmp_path / "cube.stl").write_text(text + "endsolid cube\n")
    (tmp_path / "points.csv").write_text("x,y,z,density\n3,3,3,2\n3.1,3,3,2\n")
    (tmp_path / "case.toml").write_text(
        "[simulation]\ndimension = 3\nspacing = 0.25\nend_time = 1.0\n"
        "[[materials]]\nname = \"m\"\neos = { type = \"ideal-gas\", gamma = 1.4 }\n"
        "[[bodies]]\nname = \"cube\"\nmaterial = \"m\"\ndensity = 1.0\npressure = 1.0\n"
        "shape = { type = \"mesh\", file = \"cube.stl\" }\n"
        "[[bodies]]\nname = \"points\"\nmaterial = \"m\"\ndensity = 1.0\npressure = 1.0\n"
        "shape = { type = \"particles\", file = \"points.csv\" }\n"
    )
    case = sph.Case.from_toml(tmp_path / "case.toml")
    sim = sph.Simulation(case)
    assert len(sim) == 64 + 2
    assert np.array_equal(sim.density[64:], [2.0, 2.0])
    # A file named through `set` is read there and then (relative to the current directory).
    (tmp_path / "three.csv").write_text("x,y,z\n3,3,3\n3.1,3,3\n3.2,3,3\n")
    case.set("bodies.1.shape", {"type": "particles", "file": str(tmp_path / "three.csv")})
    assert len(sph.Simulation(case)) == 64 + 3
    with pytest.raises(sph.CaseError) as e:
        case.set("bodies.1.shape", {"type": "particles", "file": str(tmp_path / "none.csv")})
    assert e.value.key == "bodies[1].shape.file"
    assert len(sph.Simulation(case)) == 64 + 3, "a failed set leaves the case as it was"
