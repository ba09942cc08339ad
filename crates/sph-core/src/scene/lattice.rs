//! The particles of a case: each body's lattice (or its listed particles) with its mass, density,
//! energy, smoothing length and velocity field, and the summation-density start.

use crate::case::{BodySection, Case, CaseError, Shape};
use crate::eos::{energy_for_pressure, Eos, EquationOfState};
use crate::kernel::Kernel;
use crate::particles::Particles;
use crate::random::SplitMix64;
use crate::types::{Real, Vector};

use super::boundaries::{check_periodic, periodic, symmetry};
use super::models::materials;

/// The particles of every body (boundary bodies last) and the materials they index.
pub fn particles<const D: usize>(case: &Case) -> Result<(Particles<D>, Vec<Eos>), CaseError> {
    let materials: Vec<Eos> = materials(case);
    let mut particles = Particles::<D>::default();
    let mut boundary = Vec::new();
    for (k, body) in case.bodies.iter().enumerate() {
        let material = case.materials.iter().position(|m| m.name == body.material).unwrap_or(0);
        let n = fill_body::<D>(&mut particles, case, k, body, material, &materials[material])?;
        boundary.extend(std::iter::repeat_n(body.boundary, n));
    }
    particles.partition_boundary(&boundary);
    if particles.active == 0 {
        return Err(CaseError::at("bodies", "every body is a boundary: at least one must evolve"));
    }
    particles.periodic = periodic::<D>(case);
    check_periodic(case, &particles)?;
    particles.symmetry = symmetry::<D>(case, &mut particles)?;
    crate::interface::smooth(case, &mut particles, &materials);
    Ok((particles, materials))
}

fn fill_body<const D: usize>(
    particles: &mut Particles<D>,
    case: &Case,
    k: usize,
    body: &BodySection,
    material: usize,
    eos: &Eos,
) -> Result<usize, CaseError> {
    let dx = body.spacing.unwrap_or(case.simulation.spacing);
    let h = case.simulation.smoothing_length_factor * dx;
    let key = |field: &str| format!("bodies[{k}].{field}");
    // The body's own energy at a density: its `internal_energy`, or what its `pressure` gives.
    let body_energy = |rho: Real| match (body.pressure, body.internal_energy) {
        (_, Some(e)) => Ok(e),
        (Some(p), None) => energy_of(eos, rho, p).map_err(|m| CaseError::at(key("pressure"), m)),
        (None, None) => Ok(0.0),
    };
    let velocity = body.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| Vector::<D>::from_column_slice(v));
    if body.shape.is_list() {
        let Some(table) = case.inputs.tables.get(&k) else {
            return Err(CaseError::at(
                key("shape"),
                match &body.shape {
                    Shape::Arrays {} => "`arrays` bodies are made by Python's `Case.add_body`; in a case file, list the particles in a file and use `type = \"particles\"`".to_owned(),
                    _ => format!("the file `{}` was not read with the case (the `sph` command and Python's `Case` read a case's files; in Rust, call `sph_io::inputs::load`)", body.shape.file().unwrap_or_default()),
                },
            ));
        };
        return fill_from_table(particles, case, k, body, material, eos, table, &body_energy);
    }
    let rho = body.density;
    let e = body_energy(rho)?;
    if !(e >= 0.0 && e.is_finite()) {
        return Err(CaseError::at(key("pressure"), format!("gives a negative internal energy {e:e}")));
    }
    let mesh = case.inputs.meshes.get(&k).map(|m| &**m);
    if matches!(body.shape, Shape::Mesh { .. }) && mesh.is_none() {
        return Err(CaseError::at(
            key("shape.file"),
            format!(
                "the mesh `{}` was not read with the case (the `sph` command and Python's `Case` read a case's files; in Rust, call `sph_io::inputs::load`)",
                body.shape.file().unwrap_or_default()
            ),
        ));
    }
    let (lo, hi) = crate::geometry::bounds(&body.shape, mesh).expect("a lattice shape has bounds");
    let estimate: Real = lo.iter().zip(&hi).map(|(a, b)| (b - a) / dx + 1.0).product();
    if estimate > 2e8 {
        // The key that sets this body's spacing: its own, or the case's.
        let spacing = if body.spacing.is_some() { key("spacing") } else { "simulation.spacing".to_string() };
        return Err(CaseError::at(
            spacing,
            format!("body `{}` would make about {estimate:.1e} particles: use a coarser spacing", body.name),
        ));
    }
    let lattice = crate::geometry::sites::<D>(&body.shape, dx, mesh);
    if lattice.is_empty() {
        return Err(CaseError::at(
            key("shape"),
            format!("holds no particle at spacing {dx}: make it larger or the spacing smaller"),
        ));
    }
    let mass = rho * dx.powi(D as i32);
    let field = VelocityField::<D>::of(body, &lo, &hi);
    let mut jitter =
        body.jitter.filter(|&j| j > 0.0).map(|j| (j * dx, SplitMix64::new(body.seed.unwrap_or(0), k)));
    for &site in &lattice {
        let mut x = site;
        if let Some((amplitude, rng)) = jitter.as_mut() {
            for a in 0..D {
                x[a] += *amplitude * (2.0 * rng.uniform() - 1.0);
            }
        }
        particles.push(x, velocity + field.at(&x), mass, rho, e, h, k as i32, material as u16);
    }
    Ok(lattice.len())
}

/// The specific internal energy that gives pressure `p` at density `rho`.
pub(super) fn energy_of(eos: &Eos, rho: Real, p: Real) -> Result<Real, String> {
    if let Some(e) = energy_for_pressure(eos, rho, p) {
        return Ok(e);
    }
    let a = eos.pressure(rho, 0.0);
    if (p - a).abs() <= 1e-12 * p.abs().max(a.abs()).max(1e-300) {
        Ok(0.0)
    } else {
        Err(format!(
            "this material's pressure does not depend on energy (it is {a:e} at density {rho}): remove `pressure`"
        ))
    }
}

/// The particles of a body listed in a table (see [`crate::particle_table`] for what each
/// column replaces).
#[allow(clippy::too_many_arguments)]
fn fill_from_table<const D: usize>(
    particles: &mut Particles<D>,
    case: &Case,
    k: usize,
    body: &BodySection,
    material: usize,
    eos: &Eos,
    table: &crate::particle_table::ParticleTable,
    body_energy: &dyn Fn(Real) -> Result<Real, CaseError>,
) -> Result<usize, CaseError> {
    let key = format!("bodies[{k}].shape");
    table.check(D).map_err(|m| CaseError::at(&key, m))?;
    let dx = body.spacing.unwrap_or(case.simulation.spacing);
    let n = table.len();
    let x: Vec<Vector<D>> = table.position.chunks_exact(D).map(Vector::<D>::from_column_slice).collect();
    let mut lo = vec![Real::INFINITY; D];
    let mut hi = vec![Real::NEG_INFINITY; D];
    for p in &x {
        for a in 0..D {
            (lo[a], hi[a]) = (lo[a].min(p[a]), hi[a].max(p[a]));
        }
    }
    let field = VelocityField::<D>::of(body, &lo, &hi);
    let uniform = body.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| Vector::<D>::from_column_slice(v));
    let src = &table.source;
    for i in 0..n {
        let v = match &table.velocity {
            Some(v) => Vector::<D>::from_column_slice(&v[i * D..(i + 1) * D]),
            None => uniform + field.at(&x[i]),
        };
        let rho = table.density.as_ref().map_or(body.density, |d| d[i]);
        let e = match (&table.internal_energy, &table.pressure) {
            (Some(e), _) => e[i],
            (None, Some(p)) => energy_of(eos, rho, p[i])
                .map_err(|m| CaseError::at(&key, format!("`{src}`: column `pressure`, row {i}: {m}")))?,
            (None, None) => body_energy(rho)?,
        };
        if !(e >= 0.0 && e.is_finite()) {
            return Err(CaseError::at(
                &key,
                format!("`{src}`: row {i} gets a negative internal energy {e:e} from its pressure"),
            ));
        }
        let m = match (&table.mass, &table.volume) {
            (Some(m), _) => m[i],
            (None, Some(vol)) => vol[i] * rho,
            (None, None) => rho * dx.powi(D as i32),
        };
        let h =
            table.smoothing_length.as_ref().map_or(case.simulation.smoothing_length_factor * dx, |h| h[i]);
        particles.push(x[i], v, m, rho, e, h, k as i32, material as u16);
    }
    Ok(n)
}

/// A body's `angular_velocity` and `velocity_gradient` as one linear field about the centre of
/// the box `lo..hi` around it, `v(x) = G (x - c)` with the rotation's skew part in `G`, plus its
/// `radial_velocity`, `speed (x - p) / |x - p|` about its own point `p`.
struct VelocityField<const D: usize> {
    gradient: crate::types::Matrix<D>,
    centre: Vector<D>,
    radial: Option<(Real, Vector<D>)>,
}

impl<const D: usize> VelocityField<D> {
    fn of(body: &BodySection, min: &[Real], max: &[Real]) -> Self {
        let mut gradient = crate::types::Matrix::<D>::zeros();
        if let Some(g) = &body.velocity_gradient {
            for (r, row) in g.iter().enumerate().take(D) {
                for (c, &v) in row.iter().enumerate().take(D) {
                    gradient[(r, c)] = v;
                }
            }
        }
        if let (Some(w), 2) = (body.angular_velocity, D) {
            gradient[(0, 1)] -= w;
            gradient[(1, 0)] += w;
        }
        let centre = Vector::<D>::from_fn(|a, _| 0.5 * (min[a] + max[a]));
        let radial =
            body.radial_velocity.as_ref().map(|r| (r.speed, Vector::<D>::from_fn(|a, _| r.centre[a])));
        Self { gradient, centre, radial }
    }

    fn at(&self, x: &Vector<D>) -> Vector<D> {
        let linear = self.gradient * (x - self.centre);
        match self.radial {
            Some((speed, p)) if x != &p => linear + (x - p).normalize() * speed,
            _ => linear,
        }
    }
}

/// Replaces the active particles' densities by their summation densities, keeping each body's
/// given pressure (or internal energy); in a body with a smoothed interface, each particle's own
/// pressure; in a listed body, each particle's own internal energy or pressure where the list
/// gives one.
pub fn start_from_summation_density<const D: usize, K: Kernel>(
    case: &Case,
    particles: &mut Particles<D>,
    materials: &[Eos],
) {
    let mut rho = vec![0.0; particles.active];
    crate::summation::summation_density_in::<D, K>(
        &particles.position,
        &particles.mass,
        &particles.smoothing_length,
        particles.periodic,
        particles.symmetry,
        &mut rho,
    );
    let smoothed = |name: &str| case.interfaces.iter().any(|c| c.bodies.iter().any(|b| b == name));
    // A listed body keeps its particles' own energies, or their own pressures.
    let table = |k: usize| case.inputs.tables.get(&k);
    for (i, &r) in rho.iter().enumerate() {
        let k = particles.body[i] as usize;
        let body = &case.bodies[k];
        let eos = &materials[particles.material[i] as usize];
        let th = &mut particles.thermo[i];
        if table(k).is_some_and(|t| t.internal_energy.is_some()) {
            th.density = r;
            continue;
        }
        if smoothed(&body.name) || table(k).is_some_and(|t| t.pressure.is_some()) {
            let p = eos.pressure(th.density, th.internal_energy);
            th.density = r;
            if let Some(e) = energy_for_pressure(eos, r, p) {
                th.internal_energy = e.max(0.0);
            }
            continue;
        }
        th.density = r;
        if let (Some(p), None) = (body.pressure, body.internal_energy) {
            if let Some(e) = energy_for_pressure(&materials[particles.material[i] as usize], r, p) {
                th.internal_energy = e.max(0.0);
            }
        }
    }
}
