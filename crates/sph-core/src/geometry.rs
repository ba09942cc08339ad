//! The regions a body fills with particles, and the lattice sites inside each.
//!
//! Every shape is filled on a cubic lattice of the body's spacing `dx`, one particle at the
//! centre of each lattice cell whose centre lies inside the shape:
//!
//! - a box's lattice starts at its lower corner (so a box of `n dx` holds `n` cells a side);
//! - a cylinder's is aligned with its axis, in layers at `(k + 1/2) dx` from its base, each layer
//!   symmetric about the axis;
//! - a sphere (a disc in 2D), a polygon (2D) and a closed triangle mesh (3D) are filled on the
//!   lattice centred on the middle of the box around them. For a box-shaped mesh `n dx` a side
//!   this is the box's own lattice, and for a sphere it is symmetric under every reflection
//!   through its centre and every exchange of axes.
//!
//! The inside tests come from `parry`: its winding-number test for polygons and, for meshes, the
//! sign of the projection onto the surface through the angle-weighted pseudo-normals (Baerentzen
//! and Aanaes 2005), which is exact for a closed, consistently oriented mesh.

use parry3d_f64::math::Point as Point3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use serde::{Deserialize, Serialize};

use crate::parameters::{finite, positive, ParameterError};
use crate::types::{Real, Vector};

/// `bodies.shape`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned box from `min` to `max`.
    Box {
        /// Lower corner.
        min: Vec<Real>,
        /// Upper corner.
        max: Vec<Real>,
    },
    /// A solid circular cylinder (3D only): the centre of one end face, the axis pointing from it
    /// along the cylinder, the radius and the length.
    Cylinder {
        /// Centre of the end face the cylinder starts from.
        base: Vec<Real>,
        /// Direction of the axis (need not be of unit length).
        axis: Vec<Real>,
        /// Radius.
        radius: Real,
        /// Length along the axis.
        length: Real,
    },
    /// A solid sphere (a disc in 2D, a segment in 1D), filled on the lattice centred on it.
    Sphere {
        /// Centre.
        centre: Vec<Real>,
        /// Radius.
        radius: Real,
    },
    /// A polygon (2D only), its vertices in order (either sense); filled by a winding-number
    /// test on the lattice centred on the box around it.
    Polygon {
        /// Vertices `[x, y]`, the last joined back to the first.
        vertices: Vec<Vec<Real>>,
    },
    /// The inside of a closed triangle surface (3D only) read from an STL file (binary or
    /// ASCII), filled on the lattice centred on the box around it.
    Mesh {
        /// The STL file, relative to the case file (or absolute).
        file: String,
    },
    /// Particles listed in a file: an HDF5 snapshot (`.h5`) or a CSV table with a header
    /// (`.csv`); see [`crate::particle_table`] for the columns and what they replace.
    Particles {
        /// The file, relative to the case file (or absolute).
        file: String,
        /// Only the particles whose `body` column is this id (a snapshot's body index).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        body: Option<i32>,
    },
    /// Particles handed over as arrays by Python's `Case.add_body`: a case file cannot give
    /// them (write them to a CSV file and use `particles`).
    Arrays {},
}

impl Shape {
    /// The axis-aligned box around the shape, `(min, max)`; `None` for the shapes whose extent
    /// is in a file or an array ([`crate::geometry::bounds`] knows a mesh's).
    pub fn bounds(&self) -> Option<(Vec<Real>, Vec<Real>)> {
        match self {
            Shape::Box { min, max } => Some((min.clone(), max.clone())),
            Shape::Cylinder { base, axis, radius, length } => {
                let norm = axis.iter().map(|a| a * a).sum::<Real>().sqrt();
                let end: Vec<Real> = base.iter().zip(axis).map(|(b, a)| b + a / norm * length).collect();
                // A disc of radius r normal to the unit axis u reaches r sqrt(1 - u_k^2) along k.
                let reach = |k: usize| radius * (1.0 - (axis[k] / norm).powi(2)).max(0.0).sqrt();
                let lo = (0..base.len()).map(|k| base[k].min(end[k]) - reach(k)).collect();
                let hi = (0..base.len()).map(|k| base[k].max(end[k]) + reach(k)).collect();
                Some((lo, hi))
            }
            Shape::Sphere { centre, radius } => Some((
                centre.iter().map(|c| c - radius).collect(),
                centre.iter().map(|c| c + radius).collect(),
            )),
            Shape::Polygon { vertices } => {
                let along = |a: usize, f: fn(Real, Real) -> Real, start: Real| {
                    vertices.iter().map(|v| v[a]).fold(start, f)
                };
                Some((
                    vec![along(0, Real::min, Real::INFINITY), along(1, Real::min, Real::INFINITY)],
                    vec![along(0, Real::max, Real::NEG_INFINITY), along(1, Real::max, Real::NEG_INFINITY)],
                ))
            }
            Shape::Mesh { .. } | Shape::Particles { .. } | Shape::Arrays {} => None,
        }
    }

    /// The file the shape reads, if any.
    pub fn file(&self) -> Option<&str> {
        match self {
            Shape::Mesh { file } | Shape::Particles { file, .. } => Some(file),
            _ => None,
        }
    }

    /// Whether the shape lists its particles (a file or arrays) instead of filling a region.
    pub fn is_list(&self) -> bool {
        matches!(self, Shape::Particles { .. } | Shape::Arrays {})
    }
}

impl Shape {
    /// Checks the shape in `d` dimensions; an error's key is relative to the body (`shape.radius`).
    pub fn check(&self, d: usize) -> Result<(), ParameterError> {
        match self {
            Shape::Box { min, max } => {
                if min.len() != d || max.len() != d {
                    return Err(ParameterError::new(
                        "shape",
                        format!("`min` and `max` need {d} components each"),
                    ));
                }
                if !finite(min) || !finite(max) {
                    return Err(ParameterError::new("shape", "`min` and `max` must hold finite numbers"));
                }
                if min.iter().zip(max).any(|(a, b)| !(b > a)) {
                    return Err(ParameterError::new(
                        "shape.max",
                        "every component of `max` must exceed the one of `min`",
                    ));
                }
            }
            Shape::Cylinder { base, axis, radius, length } => {
                if d != 3 {
                    return Err(ParameterError::new(
                        "shape.type",
                        "a cylinder needs `dimension = 3`: use a box",
                    ));
                }
                if base.len() != 3 || axis.len() != 3 {
                    return Err(ParameterError::new("shape", "`base` and `axis` need 3 components each"));
                }
                if !finite(base) {
                    return Err(ParameterError::new("shape.base", "must hold finite numbers"));
                }
                let norm2 = axis.iter().map(|a| a * a).sum::<Real>();
                if !(norm2 > 0.0 && norm2.is_finite()) {
                    return Err(ParameterError::new(
                        "shape.axis",
                        "must be a non-zero vector of finite numbers",
                    ));
                }
                positive("shape.radius", *radius)?;
                positive("shape.length", *length)?;
            }
            Shape::Sphere { centre, radius } => {
                if centre.len() != d {
                    return Err(ParameterError::new("shape.centre", format!("needs {d} components")));
                }
                if !finite(centre) {
                    return Err(ParameterError::new("shape.centre", "must hold finite numbers"));
                }
                positive("shape.radius", *radius)?;
            }
            Shape::Polygon { vertices } => {
                if d != 2 {
                    return Err(ParameterError::new(
                        "shape.type",
                        "a polygon needs `dimension = 2`: use a box, or a mesh in 3D",
                    ));
                }
                if vertices.len() < 3 || vertices.iter().any(|v| v.len() != 2) {
                    return Err(ParameterError::new(
                        "shape.vertices",
                        "needs at least 3 vertices of 2 components each",
                    ));
                }
                if vertices.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(ParameterError::new("shape.vertices", "must hold finite numbers"));
                }
                // The shoelace formula: twice the signed area.
                let area2: Real = (0..vertices.len())
                    .map(|i| {
                        let (a, b) = (&vertices[i], &vertices[(i + 1) % vertices.len()]);
                        a[0] * b[1] - b[0] * a[1]
                    })
                    .sum();
                if area2 == 0.0 || !area2.is_finite() {
                    return Err(ParameterError::new(
                        "shape.vertices",
                        "enclose no area: list the corners in order",
                    ));
                }
            }
            Shape::Mesh { file } => {
                if d != 3 {
                    return Err(ParameterError::new(
                        "shape.type",
                        "a mesh needs `dimension = 3`: in 2D use a polygon",
                    ));
                }
                if file.trim().is_empty() {
                    return Err(ParameterError::new("shape.file", "names no file"));
                }
            }
            Shape::Particles { file, .. } => {
                if file.trim().is_empty() {
                    return Err(ParameterError::new("shape.file", "names no file"));
                }
            }
            Shape::Arrays {} => {}
        }
        Ok(())
    }
}

/// A closed triangle surface (read from an STL file), its triangles oriented outwards.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    /// Where it came from, for messages (a file name).
    pub source: String,
    /// Vertex positions.
    pub vertices: Vec<[Real; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// The enclosed volume: the sum of the signed volumes of the tetrahedra from the origin to
    /// each triangle (divergence theorem); negative when the triangles face inwards.
    pub fn signed_volume(&self) -> Real {
        let v = |k: u32| nalgebra::Vector3::from(self.vertices[k as usize]);
        self.triangles.iter().map(|t| v(t[0]).dot(&v(t[1]).cross(&v(t[2]))) / 6.0).sum()
    }

    /// The box around the vertices, `(min, max)`.
    pub fn bounds(&self) -> ([Real; 3], [Real; 3]) {
        let mut lo = [Real::INFINITY; 3];
        let mut hi = [Real::NEG_INFINITY; 3];
        for v in &self.vertices {
            for a in 0..3 {
                lo[a] = lo[a].min(v[a]);
                hi[a] = hi[a].max(v[a]);
            }
        }
        (lo, hi)
    }
}

/// The box around a shape, `(min, max)`; for a mesh, around `mesh`. `None` for the shapes whose
/// particles come as a list (and for a mesh not given).
pub fn bounds(shape: &Shape, mesh: Option<&TriangleMesh>) -> Option<(Vec<Real>, Vec<Real>)> {
    match shape {
        Shape::Mesh { .. } => mesh.map(|m| {
            let (lo, hi) = m.bounds();
            (lo.to_vec(), hi.to_vec())
        }),
        _ => shape.bounds(),
    }
}

/// The lattice sites of a shape at spacing `dx` (see the module documentation); `mesh` is the
/// surface of a [`Shape::Mesh`]. Empty for the shapes whose particles come as a list.
pub fn sites<const D: usize>(shape: &Shape, dx: Real, mesh: Option<&TriangleMesh>) -> Vec<Vector<D>> {
    let mut points = Vec::new();
    visit_sites::<D>(shape, dx, mesh, &mut |x| points.push(x));
    points
}

/// How many sites [`sites`] gives, counted without storing them (what `sph check` reports
/// before anything is allocated); `None` where counting would test more than `limit` lattice
/// cells (a mesh's cells count a hundred times, each inside test being that much dearer), so
/// that the caller can fall back on [`measure`].
pub fn count_sites<const D: usize>(
    shape: &Shape,
    dx: Real,
    mesh: Option<&TriangleMesh>,
    limit: Real,
) -> Option<u64> {
    let cells = lattice_cells(shape, dx, mesh, D)?;
    let cost = if matches!(shape, Shape::Mesh { .. }) { 100.0 } else { 1.0 };
    if let Shape::Box { min, max } = shape {
        return Some((0..D).map(|a| ((max[a] - min[a]) / dx).round().max(0.0)).product::<Real>() as u64);
    }
    if cells * cost > limit {
        return None;
    }
    let mut n = 0u64;
    visit_sites::<D>(shape, dx, mesh, &mut |_| n += 1);
    Some(n)
}

/// The number of lattice cells the site generator visits for `shape` at spacing `dx` in `d`
/// dimensions (an upper bound on its sites); `None` for the shapes listed as particles.
pub fn lattice_cells(shape: &Shape, dx: Real, mesh: Option<&TriangleMesh>, d: usize) -> Option<Real> {
    match shape {
        Shape::Cylinder { radius, length, .. } => {
            Some((length / dx).round().max(0.0) * (2.0 * (radius / dx).ceil()).powi(2))
        }
        Shape::Particles { .. } | Shape::Arrays {} => None,
        _ => {
            let (lo, hi) = bounds(shape, mesh)?;
            Some((0..d).map(|a| ((hi[a] - lo[a]) / dx).round().max(0.0) + 2.0).product())
        }
    }
}

/// The length, area or volume of a shape in `d` dimensions (`None` for the listed shapes): the
/// particle count of a shape too large to count is about this over `dx^d`.
pub fn measure(shape: &Shape, mesh: Option<&TriangleMesh>, d: usize) -> Option<Real> {
    use std::f64::consts::PI;
    match shape {
        Shape::Box { min, max } => Some((0..d).map(|a| max[a] - min[a]).product()),
        Shape::Cylinder { radius, length, .. } => Some(PI * radius * radius * length),
        Shape::Sphere { radius, .. } => Some(match d {
            1 => 2.0 * radius,
            2 => PI * radius * radius,
            _ => 4.0 / 3.0 * PI * radius.powi(3),
        }),
        Shape::Polygon { vertices } => {
            let twice: Real = (0..vertices.len())
                .map(|i| {
                    let (a, b) = (&vertices[i], &vertices[(i + 1) % vertices.len()]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum();
            Some(0.5 * twice.abs())
        }
        Shape::Mesh { .. } => mesh.map(|m| m.signed_volume().abs()),
        Shape::Particles { .. } | Shape::Arrays {} => None,
    }
}

/// Calls `site` with every lattice site of `shape`, in the order [`sites`] lists them.
fn visit_sites<const D: usize>(
    shape: &Shape,
    dx: Real,
    mesh: Option<&TriangleMesh>,
    site: &mut dyn FnMut(Vector<D>),
) {
    match shape {
        Shape::Box { min, max } => box_sites(min, max, dx, site),
        Shape::Cylinder { base, axis, radius, length } => {
            cylinder_sites(base, axis, *radius, *length, dx, site)
        }
        Shape::Sphere { centre, radius } => {
            let c = Vector::<D>::from_column_slice(centre);
            centred_sites(shape, dx, None, |x| (x - c).norm_squared() <= radius * radius, site)
        }
        Shape::Polygon { vertices } => {
            let polygon: Vec<parry2d_f64::math::Point<Real>> =
                vertices.iter().map(|v| parry2d_f64::math::Point::new(v[0], v[1])).collect();
            let inside = |x: &Vector<D>| {
                parry2d_f64::utils::point_in_poly2d(&parry2d_f64::math::Point::new(x[0], x[1]), &polygon)
            };
            centred_sites(shape, dx, None, inside, site)
        }
        Shape::Mesh { .. } => {
            let Some(mesh) = mesh else { return };
            let surface = parry_mesh(mesh);
            let inside = |x: &Vector<D>| surface.contains_local_point(&Point3::new(x[0], x[1], x[2]));
            centred_sites(shape, dx, Some(mesh), inside, site)
        }
        Shape::Particles { .. } | Shape::Arrays {} => {}
    }
}

/// `parry`'s mesh of a closed surface, oriented outwards whichever way the file faced.
fn parry_mesh(mesh: &TriangleMesh) -> TriMesh {
    let vertices = mesh.vertices.iter().map(|v| Point3::new(v[0], v[1], v[2])).collect();
    let triangles = if mesh.signed_volume() < 0.0 {
        mesh.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect()
    } else {
        mesh.triangles.clone()
    };
    // The mesh was checked closed and non-degenerate when read, so parry accepts it.
    TriMesh::with_flags(vertices, triangles, TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES)
        .expect("a closed mesh with triangles")
}

/// A box's lattice, from its lower corner.
fn box_sites<const D: usize>(min: &[Real], max: &[Real], dx: Real, site: &mut dyn FnMut(Vector<D>)) {
    let mut counts = [0usize; D];
    for a in 0..D {
        counts[a] = ((max[a] - min[a]) / dx).round() as usize;
    }
    let total: usize = counts.iter().product();
    for index in 0..total {
        let mut rest = index;
        let mut x = Vector::<D>::zeros();
        for a in 0..D {
            let c = rest % counts[a];
            rest /= counts[a];
            x[a] = min[a] + (c as Real + 0.5) * dx;
        }
        site(x);
    }
}

/// A cylinder's lattice, aligned with its axis.
fn cylinder_sites<const D: usize>(
    base: &[Real],
    axis: &[Real],
    radius: Real,
    length: Real,
    dx: Real,
    site: &mut dyn FnMut(Vector<D>),
) {
    let v = |a: &[Real]| nalgebra::Vector3::new(a[0], a[1], a[2]);
    let along = v(axis).normalize();
    // The coordinate axis least aligned with the cylinder's gives the first cross axis.
    let least = (0..3).min_by(|&a, &b| along[a].abs().total_cmp(&along[b].abs())).unwrap_or(0);
    let across = (nalgebra::Vector3::ith(least, 1.0) - along * along[least]).normalize();
    let third = along.cross(&across);
    let layers = (length / dx).round() as usize;
    let half = (radius / dx).ceil() as i64;
    for layer in 0..layers {
        for i in -half..half {
            for j in -half..half {
                let (a, b) = ((i as Real + 0.5) * dx, (j as Real + 0.5) * dx);
                if a * a + b * b <= radius * radius {
                    let p = v(base) + along * ((layer as Real + 0.5) * dx) + across * a + third * b;
                    site(Vector::<D>::from_fn(|r, _| p[r]));
                }
            }
        }
    }
}

/// The sites inside `shape` of the lattice centred on the middle of the box around it. Along
/// each axis an extent `L` holds `n = round(L / dx)` cells, shifted by `(L - n dx) / 2` from the
/// box's lower corner, plus one more cell each side to catch the sites an extent a little over
/// `n dx` leaves inside. When `L = n dx` exactly the sites are the box's, bit for bit.
fn centred_sites<const D: usize>(
    shape: &Shape,
    dx: Real,
    mesh: Option<&TriangleMesh>,
    inside: impl Fn(&Vector<D>) -> bool,
    site: &mut dyn FnMut(Vector<D>),
) {
    let Some((lo, hi)) = bounds(shape, mesh) else { return };
    let mut counts = [0usize; D];
    let mut start = [0.0; D];
    for a in 0..D {
        let n = ((hi[a] - lo[a]) / dx).round();
        counts[a] = n as usize + 2;
        start[a] = lo[a] + 0.5 * ((hi[a] - lo[a]) - n * dx);
    }
    let total: usize = counts.iter().product();
    for index in 0..total {
        let mut rest = index;
        let x = Vector::<D>::from_fn(|a, _| {
            let c = (rest % counts[a]) as i64 - 1;
            rest /= counts[a];
            start[a] + (c as Real + 0.5) * dx
        });
        if inside(&x) {
            site(x);
        }
    }
}
