"""The snapshot contract (docs/theory.md, section 8) as an h5py user sees it: run the CLI on the Sod
case, open its snapshots with h5py, and check attributes, shapes, dtypes and the physics."""

import csv
import pathlib
import subprocess

import h5py
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPH = ROOT / "target" / "release" / "sph"


@pytest.fixture(scope="module")
def sod_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sod")
    subprocess.run([str(SPH), "cases/sod.toml", "--output", str(out), "--quiet"], cwd=ROOT, check=True)
    return out


def test_root_attributes_and_particle_datasets(sod_run):
    files = sorted(sod_run.glob("*.h5"))
    assert len(files) == 3
    with h5py.File(files[-1], "r") as f:
        assert f.attrs["time"] == pytest.approx(0.2, abs=0)
        assert int(f.attrs["step"]) > 0
        assert int(f.attrs["dimension"]) == 1
        assert f.attrs["formulation"] == "conventional"
        assert f.attrs["kernel"] == "cubic-spline"
        p = f["particles"]
        n = p["density"].shape[0]
        assert p["position"].shape == (n, 1)
        assert p["velocity"].shape == (n, 1)
        for name in ["density", "pressure", "mass", "smoothing_length", "internal_energy"]:
            assert p[name].shape == (n,) and p[name].dtype == np.float64, name
        assert p["body"].dtype.kind == "i" and set(np.unique(p["body"][()])) == {0, 1, 2, 3}


def test_snapshot_physics_matches_the_star_state(sod_run):
    with h5py.File(sorted(sod_run.glob("*.h5"))[-1], "r") as f:
        x = f["particles/position"][:, 0]
        p = f["particles/pressure"][()]
        u = f["particles/velocity"][:, 0]
        rho = f["particles/density"][()]
        m = f["particles/mass"][()]
        body = f["particles/body"][()]
    plateau = (x > 0.72) & (x < 0.82)
    assert plateau.sum() >= 5
    # p* = 0.30313, u* = 0.92745 (Toro); 100 particles smear, so a loose check of the file.
    assert np.mean(p[plateau]) == pytest.approx(0.30313, rel=0.05)
    assert np.mean(u[plateau]) == pytest.approx(0.92745, rel=0.05)
    assert np.all(rho > 0)
    # The gas (bodies 0 and 1; 2 and 3 are the walls) holds the tube's mass 0.5625.
    assert m[body < 2].sum() == pytest.approx(0.5625, rel=1e-12)


def test_history_columns_and_conservation(sod_run):
    rows = list(csv.DictReader(open(sod_run / "history.csv")))
    assert [float(r["time"]) for r in rows] == pytest.approx([0.0, 0.1, 0.2])
    for col in ["step", "kinetic_energy", "internal_energy", "total_energy", "momentum_x"]:
        assert col in rows[0]
    assert float(rows[-1]["momentum_x"]) == pytest.approx(0.18, rel=0.02)
    e0, e1 = float(rows[0]["total_energy"]), float(rows[-1]["total_energy"])
    assert abs(e1 - e0) / e0 < 5e-3


def test_xdmf_index_names_existing_datasets(sod_run):
    import xml.dom.minidom

    doc = xml.dom.minidom.parse(str(sod_run / "sod.xdmf"))
    items = [n.firstChild.data.strip() for n in doc.getElementsByTagName("DataItem") if n.firstChild]
    assert items
    for item in items:
        name, path = item.split(":", 1)
        with h5py.File(sod_run / name, "r") as f:
            assert path in f, item
