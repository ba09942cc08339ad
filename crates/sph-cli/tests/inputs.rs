//! Bodies from files: STL surfaces give the particles of the `box` and `sphere` shapes they
//! describe, an open surface is an exit-2 error naming the file, a CSV table gives the particles
//! it lists (with the column at fault named when one is missing or wrong), and a run seeded from
//! another run's snapshot continues it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sph_core::case::Case;
use sph_core::scene;
use sph_io::snapshot::{read_snapshot, OwnedData};

mod common;
use common::{repo, sph, stderr};

/// A case file in `dir` with one body of `shape` (and what `extra` adds), loaded as the CLI does.
fn solid_case(dir: &Path, dimension: usize, spacing: f64, shape: &str) -> (PathBuf, Case) {
    let text = format!(
        "[simulation]\ndimension = {dimension}\nspacing = {spacing}\nend_time = 1.0\n\
         [[materials]]\nname = \"m\"\neos = {{ type = \"ideal-gas\", gamma = 1.4 }}\n\
         [[bodies]]\nname = \"part\"\nmaterial = \"m\"\ndensity = 2.0\npressure = 1.0\nshape = {shape}\n"
    );
    let path = dir.join(format!("case{}.toml", shape.len()));
    std::fs::write(&path, &text).unwrap();
    let mut case = Case::from_toml_str(&text, &[]).unwrap();
    sph_io::inputs::load(&mut case, dir).unwrap();
    (path, case)
}

/// The twelve triangles of the box `lo..hi`, counter-clockwise seen from outside.
fn box_triangles(lo: [f64; 3], hi: [f64; 3]) -> Vec<[[f64; 3]; 3]> {
    let corner = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    // Each face's corners in order around its outward normal.
    let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    faces
        .iter()
        .flat_map(|f| {
            [[corner(f[0]), corner(f[1]), corner(f[2])], [corner(f[0]), corner(f[2]), corner(f[3])]]
        })
        .collect()
}

fn write_ascii_stl(path: &Path, triangles: &[[[f64; 3]; 3]]) {
    let mut text = String::from("solid part\n");
    for t in triangles {
        text += "  facet normal 0 0 0\n    outer loop\n";
        for v in t {
            writeln!(text, "      vertex {} {} {}", v[0], v[1], v[2]).unwrap();
        }
        text += "    endloop\n  endfacet\n";
    }
    text += "endsolid part\n";
    std::fs::write(path, text).unwrap();
}

fn write_binary_stl(path: &Path, triangles: &[[[f64; 3]; 3]]) {
    let mut bytes = vec![0u8; 80];
    bytes.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        bytes.extend([0u8; 12]);
        for v in t {
            for c in v {
                bytes.extend((*c as f32).to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    std::fs::write(path, bytes).unwrap();
}

/// A UV sphere about the origin: `stacks` rings from pole to pole, `segments` around.
fn uv_sphere(radius: f64, stacks: usize, segments: usize) -> Vec<[[f64; 3]; 3]> {
    use std::f64::consts::PI;
    // The seam and the poles are exactly shared vertices (the STL reader merges equal ones).
    let point = |i: usize, j: usize| {
        if i == 0 || i == stacks {
            return [0.0, 0.0, if i == 0 { radius } else { -radius }];
        }
        let j = j % segments;
        let (theta, phi) = (PI * i as f64 / stacks as f64, 2.0 * PI * j as f64 / segments as f64);
        [radius * theta.sin() * phi.cos(), radius * theta.sin() * phi.sin(), radius * theta.cos()]
    };
    let mut triangles = Vec::new();
    for i in 0..stacks {
        for j in 0..segments {
            let (a, b, c, d) = (point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1));
            // Outward: counter-clockwise seen from outside; the poles' quads are triangles.
            if i > 0 {
                triangles.push([a, b, d]);
            }
            if i + 1 < stacks {
                triangles.push([b, c, d]);
            }
        }
    }
    triangles
}

#[test]
fn an_stl_cube_is_the_box_and_an_stl_sphere_the_sphere_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (lo, hi) = ([0.0, -0.5, 1.0], [1.0, 0.5, 1.5]);
    write_ascii_stl(&dir.path().join("cube.stl"), &box_triangles(lo, hi));
    let (_, mesh) = solid_case(dir.path(), 3, 0.1, "{ type = \"mesh\", file = \"cube.stl\" }");
    let (_, boxed) =
        solid_case(dir.path(), 3, 0.1, "{ type = \"box\", min = [0, -0.5, 1], max = [1, 0.5, 1.5] }");
    let (a, _) = scene::particles::<3>(&mesh).unwrap();
    let (b, _) = scene::particles::<3>(&boxed).unwrap();
    assert_eq!(a.len(), 500);
    assert_eq!(a.position, b.position, "the same sites in the same order");
    assert_eq!(a.mass, b.mass);

    // The tessellated sphere lies inside the true one, within R (1 - cos(sqrt(2) pi / stacks))
    // of its surface (each face's corners are on the sphere and no face spans more than a
    // quad's diagonal). No lattice site lies that close to the surface, so both shapes hold
    // the same sites.
    let (radius, dx, stacks) = (1.0, 0.1, 128);
    let gap = radius * (1.0 - (2f64.sqrt() * std::f64::consts::PI / stacks as f64).cos());
    let closest = (0..22i64)
        .flat_map(|i| (0..22i64).flat_map(move |j| (0..22i64).map(move |k| [i, j, k])))
        .map(|s| s.map(|c| (c as f64 - 10.5) * dx))
        .map(|x| ((x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt() - radius).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 2.0 * gap, "a site {closest} from the surface: choose another radius");
    write_binary_stl(&dir.path().join("ball.stl"), &uv_sphere(radius, stacks, 2 * stacks));
    let (_, mesh) = solid_case(dir.path(), 3, dx, "{ type = \"mesh\", file = \"ball.stl\" }");
    let (_, ball) = solid_case(dir.path(), 3, dx, "{ type = \"sphere\", centre = [0, 0, 0], radius = 1.0 }");
    let (a, _) = scene::particles::<3>(&mesh).unwrap();
    let (b, _) = scene::particles::<3>(&ball).unwrap();
    assert_eq!(a.len(), 4224);
    assert_eq!(a.position, b.position);
}

#[test]
fn an_open_or_inside_out_mesh_is_handled() {
    let dir = tempfile::tempdir().unwrap();
    // An open box (one face missing): exit 2 naming the file and the key, nothing written.
    let mut open = box_triangles([0.0; 3], [1.0; 3]);
    open.truncate(10);
    write_ascii_stl(&dir.path().join("open.stl"), &open);
    let (path, _) = solid_case(dir.path(), 3, 0.1, "{ type = \"box\", min = [0, 0, 0], max = [1, 1, 1] }");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "{ type = \"box\", min = [0, 0, 0], max = [1, 1, 1] }",
        "{ type = \"mesh\", file = \"open.stl\" }",
    );
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("never");
    let o = sph(&[path.to_str().unwrap(), "--output", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("open.stl") && e.contains("bodies[0].shape.file") && e.contains("closed"), "{e}");
    assert!(!out.exists());
    // A missing file is the same kind of error.
    let text = std::fs::read_to_string(&path).unwrap().replace("open.stl", "missing.stl");
    std::fs::write(&path, text).unwrap();
    let o = sph(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.stl"), "{}", stderr(&o));
    // A mesh whose triangles all face inwards fills the same inside.
    let inward: Vec<_> = box_triangles([0.0; 3], [1.0; 3]).into_iter().map(|[a, b, c]| [a, c, b]).collect();
    write_ascii_stl(&dir.path().join("inward.stl"), &inward);
    let (_, case) = solid_case(dir.path(), 3, 0.25, "{ type = \"mesh\", file = \"inward.stl\" }");
    assert_eq!(scene::particles::<3>(&case).unwrap().0.len(), 64);
}

#[test]
fn a_csv_table_gives_the_particles_it_lists_and_names_a_bad_column() {
    let dir = tempfile::tempdir().unwrap();
    let (_, boxed) = solid_case(dir.path(), 2, 0.1, "{ type = \"box\", min = [0, 0], max = [1, 0.5] }");
    let (b, _) = scene::particles::<2>(&boxed).unwrap();
    // The box's own sites, written at full precision (Rust's shortest round-trip form).
    let mut csv = String::from("x, y\n");
    for x in &b.position {
        writeln!(csv, "{:?}, {:?}", x[0], x[1]).unwrap();
    }
    std::fs::write(dir.path().join("sites.csv"), &csv).unwrap();
    let (_, listed) = solid_case(dir.path(), 2, 0.1, "{ type = \"particles\", file = \"sites.csv\" }");
    let (a, _) = scene::particles::<2>(&listed).unwrap();
    assert_eq!(a.position, b.position);
    assert_eq!(a.mass, b.mass, "rho dx^D from the body's density and spacing");
    assert_eq!(a.smoothing_length, b.smoothing_length);
    assert_eq!(a.thermo, b.thermo, "the body's density and pressure");

    // Per-particle columns replace the body's values.
    std::fs::write(dir.path().join("state.csv"), "x,y,vx,vy,density,pressure,mass\n0.5,0.5,1,2,3,4,0.25\n")
        .unwrap();
    let (_, listed) = solid_case(dir.path(), 2, 0.1, "{ type = \"particles\", file = \"state.csv\" }");
    let (p, _) = scene::particles::<2>(&listed).unwrap();
    assert_eq!((p.velocity[0][1], p.thermo[0].density, p.mass[0]), (2.0, 3.0, 0.25));
    // Ideal gas: e = p / ((gamma - 1) rho).
    assert!((p.thermo[0].internal_energy - 4.0 / (0.4 * 3.0)).abs() < 1e-15);

    for (content, named) in [
        ("x\n0.5\n", "`y` is missing"),
        ("x,y,densty\n0.5,0.5,1\n", "unknown column `densty`"),
        ("x,y,density\n0.5,0.5,-1\n", "column `density` holds -1 at row 0"),
        ("x,y\n0.5,abc\n", "column `y`, row 0: `abc` is not a number"),
        ("x,y,vx\n0.5,0.5,1\n", "vx, vy or none"),
    ] {
        std::fs::write(dir.path().join("bad.csv"), content).unwrap();
        let mut case = solid_case(dir.path(), 2, 0.1, "{ type = \"box\", min = [0, 0], max = [1, 1] }").1;
        case.bodies[0].shape = sph_core::case::Shape::Particles { file: "bad.csv".into(), body: None };
        let e = sph_io::inputs::load(&mut case, dir.path()).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("bodies[0].shape.file"), "{e}");
        assert!(e.message.contains(named) && e.message.contains("bad.csv"), "{content:?}: {e}");
    }
}

fn density_of(path: &Path) -> (f64, Vec<f64>, Vec<f64>) {
    let (header, fields) = read_snapshot(path).unwrap();
    let get = |n: &str| match &fields.iter().find(|f| f.name == n).unwrap().data {
        OwnedData::Real(v) => v.clone(),
        OwnedData::Integer(_) => panic!("{n} is real"),
    };
    (header.time, get("position"), get("density"))
}

#[test]
fn a_run_seeded_from_a_snapshot_continues_it() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let o = sph(&["cases/sod.toml", "--output", whole.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The second half from the snapshot at t = 0.1: the same bodies, each taken from the file
    // by its body id, with the densities as they were (not a new summation).
    let mut text = std::fs::read_to_string(repo().join("cases/sod.toml")).unwrap();
    for (k, shape) in [
        (0, "{ type = \"box\", min = [0.0], max = [0.5] }"),
        (1, "{ type = \"box\", min = [0.5], max = [1.0] }"),
        (2, "{ type = \"box\", min = [-0.05], max = [0.0] }"),
        (3, "{ type = \"box\", min = [1.0], max = [1.05] }"),
    ] {
        let file = whole.join("snapshot_0001.h5");
        text = text.replace(
            shape,
            &format!("{{ type = \"particles\", file = {:?}, body = {k} }}", file.to_str().unwrap()),
        );
    }
    let text = text
        .replace("initial_density = \"summation\"", "initial_density = \"given\"")
        .replace("end_time = 0.2", "end_time = 0.1")
        .replace("times = [0.1]", "times = []")
        .replace("name = \"sod\"", "name = \"sod_second_half\"");
    let case = dir.path().join("second_half.toml");
    std::fs::write(&case, text).unwrap();
    let half = dir.path().join("half");
    let o = sph(&[case.to_str().unwrap(), "--output", half.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));

    let (t0, x0, rho0) = density_of(&whole.join("snapshot_0001.h5"));
    let (_, x_seed, rho_seed) = density_of(&half.join("snapshot_0000.h5"));
    assert_eq!(t0, 0.1);
    assert_eq!((x_seed.len(), rho_seed.clone()), (x0.len(), rho0), "the seed is the snapshot");
    let (_, x_a, rho_a) = density_of(&whole.join("snapshot_0002.h5"));
    let (_, x_b, rho_b) = density_of(&half.join("snapshot_0001.h5"));
    // Only the leapfrog's restart differs (the half-step velocity from the synchronised one, the
    // first step's size): the continued run follows the whole one closely, far closer than
    // either is to the exact solution (L1 density error 0.021 on this case).
    let n = rho_a.len() as f64;
    let dx: f64 = x_a.iter().zip(&x_b).map(|(a, b)| (a - b).abs()).sum::<f64>() / n;
    let drho: f64 = rho_a.iter().zip(&rho_b).map(|(a, b)| (a - b).abs()).sum::<f64>() / n;
    eprintln!("seeded Sod against the whole run at t = 0.2: mean |dx| {dx:.2e}, mean |drho| {drho:.2e}");
    // Measured 1.3e-4 and 3.2e-5; the bounds leave margins of about 8x and 3x.
    assert!(drho < 1e-3, "mean |drho| {drho}");
    assert!(dx < 1e-4, "mean |dx| {dx}");
}
