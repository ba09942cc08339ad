//! The files a case's bodies read: STL surfaces (`shape = { type = "mesh" }`) and particle lists
//! (`shape = { type = "particles" }`, an HDF5 snapshot or a CSV table). [`load`] reads them into
//! the case's [`Inputs`] before its scene is built; every problem is a [`CaseError`] naming the
//! body's key and the file, never a panic.
//!
//! # Particle files
//!
//! - **HDF5** (`.h5`, `.hdf5`): the snapshot layout of [`crate::snapshot`], so a snapshot of one
//!   run seeds another. Read: `position` (required), `velocity`, `density`, `internal_energy`,
//!   `pressure`, `mass`, `volume`, `smoothing_length`, `body`; the other datasets (stress,
//!   plastic strain, ...) are not.
//! - **CSV** (`.csv`): a header row, then one row a particle. Columns: `x`, `y`, `z` (as many as
//!   the case's dimension, required), `vx`, `vy`, `vz` (all or none), and any of `density`,
//!   `pressure`, `internal_energy`, `mass`, `volume`, `smoothing_length`, `body`. Another
//!   column name is an error (a misspelt column would otherwise be ignored).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use sph_core::case::{Case, CaseError, Inputs, Shape};
use sph_core::geometry::TriangleMesh;
use sph_core::particle_table::{ParticleTable, SCALAR_COLUMNS};

use crate::snapshot::{read_snapshot, OwnedData};

/// The most particles a particle file may list (the lattice shapes' limit).
pub const MAX_LISTED_PARTICLES: usize = 200_000_000;

/// Reads every file the bodies of `case` name, relative to `base` (the case file's folder),
/// into `case.inputs`. Files already read (a body with an entry) are kept.
pub fn load(case: &mut Case, base: &Path) -> Result<(), CaseError> {
    let d = case.simulation.dimension;
    let mut inputs: Inputs = std::mem::take(&mut case.inputs);
    // Each file is read once however many bodies take particles from it.
    let mut tables: BTreeMap<PathBuf, Arc<ParticleTable>> = BTreeMap::new();
    let result = (|| {
        for (k, body) in case.bodies.iter().enumerate() {
            let key = format!("bodies[{k}].shape.file");
            match &body.shape {
                Shape::Mesh { file } if !inputs.meshes.contains_key(&k) => {
                    let path = base.join(file);
                    let mesh = read_stl(&path).map_err(|m| CaseError::at(&key, m))?;
                    inputs.meshes.insert(k, Arc::new(mesh));
                }
                Shape::Particles { file, body: id } if !inputs.tables.contains_key(&k) => {
                    let path = base.join(file);
                    let table = match tables.get(&path) {
                        Some(t) => t.clone(),
                        None => {
                            let t = Arc::new(read_particles(&path, d).map_err(|m| CaseError::at(&key, m))?);
                            tables.insert(path.clone(), t.clone());
                            t
                        }
                    };
                    let table = match id {
                        Some(id) => Arc::new(
                            table
                                .of_body(*id)
                                .map_err(|m| CaseError::at(format!("bodies[{k}].shape.body"), m))?,
                        ),
                        None => table,
                    };
                    if table.is_empty() {
                        return Err(CaseError::at(
                            format!("bodies[{k}].shape"),
                            format!(
                                "`{}` lists no particle{}",
                                path.display(),
                                id.map(|i| format!(" of body {i}")).unwrap_or_default()
                            ),
                        ));
                    }
                    table.check(d).map_err(|m| CaseError::at(&key, m))?;
                    inputs.tables.insert(k, table);
                }
                _ => {}
            }
        }
        Ok(())
    })();
    case.inputs = inputs;
    result
}

/// Reads a closed STL surface (binary or ASCII); an error names the file and what is wrong.
pub fn read_stl(path: &Path) -> Result<TriangleMesh, String> {
    let name = path.display();
    let mut file = std::fs::File::open(path).map_err(|e| format!("cannot read the mesh `{name}`: {e}"))?;
    let mesh = stl_io::read_stl(&mut file).map_err(|e| format!("`{name}` is not an STL file: {e}"))?;
    if mesh.faces.is_empty() {
        return Err(format!("`{name}` holds no triangle"));
    }
    mesh.validate().map_err(|e| {
        format!(
            "`{name}` is not a closed, consistently oriented surface ({e}): a body needs a watertight mesh"
        )
    })?;
    let vertices: Vec<[f64; 3]> =
        mesh.vertices.iter().map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]).collect();
    if vertices.iter().flatten().any(|v| !v.is_finite()) {
        return Err(format!("`{name}` has a vertex that is not a finite number"));
    }
    let triangles = mesh.faces.iter().map(|f| f.vertices.map(|v| v as u32)).collect();
    Ok(TriangleMesh { source: name.to_string(), vertices, triangles })
}

/// Reads a particle file for a `d`-dimensional case: HDF5 by its extension `.h5` or `.hdf5`,
/// CSV by `.csv`.
pub fn read_particles(path: &Path, d: usize) -> Result<ParticleTable, String> {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match extension.as_str() {
        "h5" | "hdf5" => read_hdf5(path),
        "csv" => read_csv(path, d),
        _ => Err(format!(
            "`{}`: a particle file is an HDF5 snapshot (`.h5`) or a CSV table (`.csv`)",
            path.display()
        )),
    }
}

fn read_hdf5(path: &Path) -> Result<ParticleTable, String> {
    let name = path.display().to_string();
    let (header, fields) = read_snapshot(path).map_err(|e| e.to_string())?;
    let d = header.dimension;
    let field = |n: &str| fields.iter().find(|f| f.name == n);
    let position =
        field("position").ok_or_else(|| format!("`{name}` has no dataset `particles/position`"))?;
    let OwnedData::Real(x) = &position.data else {
        return Err(format!("`{name}`: dataset `particles/position` is not floating-point"));
    };
    if position.shape.get(1) != Some(&d) {
        return Err(format!("`{name}`: dataset `particles/position` is not N x {d}"));
    }
    let mut table =
        ParticleTable { source: name.clone(), dimension: d, position: x.clone(), ..ParticleTable::default() };
    let reals = |n: &str| -> Result<Option<Vec<f64>>, String> {
        match field(n).map(|f| &f.data) {
            None => Ok(None),
            Some(OwnedData::Real(v)) => Ok(Some(v.clone())),
            Some(OwnedData::Integer(_)) => {
                Err(format!("`{name}`: dataset `particles/{n}` is not floating-point"))
            }
        }
    };
    table.velocity = reals("velocity")?;
    for column in SCALAR_COLUMNS {
        *table.scalar_mut(column).expect("a scalar column") = reals(column)?;
    }
    table.body = match field("body").map(|f| &f.data) {
        None => None,
        Some(OwnedData::Integer(v)) => Some(v.clone()),
        Some(OwnedData::Real(_)) => {
            return Err(format!("`{name}`: dataset `particles/body` is not an integer"))
        }
    };
    Ok(table)
}

fn read_csv(path: &Path, d: usize) -> Result<ParticleTable, String> {
    let name = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| format!("cannot read the particle file `{name}`: {e}"))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("`{name}`: no header row: {e}"))?
        .iter()
        .map(str::to_owned)
        .collect();
    let axes = ["x", "y", "z"];
    let speeds = ["vx", "vy", "vz"];
    let known = |c: &str| {
        axes[..d].contains(&c) || speeds[..d].contains(&c) || SCALAR_COLUMNS.contains(&c) || c == "body"
    };
    if let Some(bad) = header.iter().find(|c| !known(c)) {
        return Err(format!(
            "`{name}`: unknown column `{bad}` (a {d}D particle file has {}, {}, {} and body)",
            axes[..d].join(", "),
            speeds[..d].join(", "),
            SCALAR_COLUMNS.join(", ")
        ));
    }
    let index = |c: &str| header.iter().position(|h| h == c);
    let position: Vec<usize> = axes[..d]
        .iter()
        .map(|c| {
            index(c).ok_or_else(|| {
                format!("`{name}`: column `{c}` is missing (a {d}D file needs {})", axes[..d].join(", "))
            })
        })
        .collect::<Result<_, _>>()?;
    let velocity: Vec<Option<usize>> = speeds[..d].iter().map(|c| index(c)).collect();
    let velocity: Option<Vec<usize>> = match velocity.iter().filter(|v| v.is_some()).count() {
        0 => None,
        n if n == d => Some(velocity.into_iter().flatten().collect()),
        _ => return Err(format!("`{name}`: give all of the columns {} or none", speeds[..d].join(", "))),
    };
    let scalars: Vec<(&str, usize)> = SCALAR_COLUMNS.iter().filter_map(|&c| Some((c, index(c)?))).collect();
    let body = index("body");
    let mut table = ParticleTable { source: name.clone(), dimension: d, ..ParticleTable::default() };
    let mut v = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); scalars.len()];
    let mut bodies = Vec::new();
    for (row, record) in reader.records().enumerate() {
        if row >= MAX_LISTED_PARTICLES {
            return Err(format!("`{name}` lists more than {MAX_LISTED_PARTICLES} particles"));
        }
        let record = record.map_err(|e| format!("`{name}`: row {row}: {e}"))?;
        let value = |c: usize| -> Result<f64, String> {
            let text = record.get(c).unwrap_or("");
            text.parse::<f64>()
                .map_err(|_| format!("`{name}`: column `{}`, row {row}: `{text}` is not a number", header[c]))
        };
        for &c in &position {
            table.position.push(value(c)?);
        }
        if let Some(vc) = &velocity {
            for &c in vc {
                v.push(value(c)?);
            }
        }
        for (values, &(_, c)) in columns.iter_mut().zip(&scalars) {
            values.push(value(c)?);
        }
        if let Some(c) = body {
            let text = record.get(c).unwrap_or("");
            bodies
                .push(text.parse::<i32>().map_err(|_| {
                    format!("`{name}`: column `body`, row {row}: `{text}` is not an integer")
                })?);
        }
    }
    table.velocity = velocity.map(|_| v);
    for (values, (c, _)) in columns.into_iter().zip(scalars) {
        *table.scalar_mut(c).expect("a scalar column") = Some(values);
    }
    table.body = body.map(|_| bodies);
    Ok(table)
}
