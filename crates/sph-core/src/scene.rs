//! From a [`Case`] to a running solver: particles on lattices, materials, settings, and the one
//! place where the dimension, kernel and formulation named in the case become type parameters.
//! What follows is a [`Solver`] trait object; behind it everything is monomorphised.

use crate::artificial_stress::ArtificialStress;
use crate::case::{
    BodySection, Case, CaseError, EnergyName, EosSection, FormulationName, GradientCorrectionName,
    InitialDensityName, KernelName, Shape, SmoothingLengthName, StrengthSection, ViscosityModel,
    ViscositySwitchName,
};
use crate::conductivity::Conductivity;
use crate::contact::ContactPairs;
use crate::diagnostics::Diagnostics;
use crate::eos::{Eos, EquationOfState, IdealGas, LinearPolynomial, MieGruneisen, Tait};
use crate::error::Instability;
use crate::fields::{Field, FieldData, Kind, Scope};
use crate::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2};
use crate::hourglass::{Hourglass, HourglassStiffness};
use crate::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};
use crate::particles::{Particles, Thermo};
use crate::random::SplitMix64;
use crate::simulation::{Checkpoint, EnergyForm, Settings, Simulation};
use crate::strength::{Hypoelastic, J2Plasticity, Strength};
use crate::summation::summation_density;
use crate::terms::Xsph;
use crate::types::{Real, Vector};
use crate::viscosity::{Monaghan, MorrisMonaghan, Viscosity, VonNeumannRichtmyer};
use crate::wall::Wall;

pub use crate::fields::State;

/// A running simulation behind a trait object, whatever its dimension, kernel and formulation.
pub trait Solver: Send {
    /// Spatial dimension.
    fn dimension(&self) -> usize;
    /// Formulation name.
    fn formulation(&self) -> &'static str;
    /// Kernel name.
    fn kernel(&self) -> &'static str;
    /// Simulated time.
    fn time(&self) -> Real;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// The stable step of the next step.
    fn next_dt(&self) -> Real;
    /// Number of particles, boundary particles included.
    fn len(&self) -> usize;
    /// Whether there are no particles.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of evolving particles.
    fn active(&self) -> usize;
    /// Directed neighbour pairs in the current list.
    fn pairs(&self) -> usize;
    /// One step of the stable size.
    fn step(&mut self) -> Result<(), Instability>;
    /// One step towards `t_end`, landing on it exactly; whether `t_end` is still ahead.
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability>;
    /// Advances to exactly `t_end`.
    fn advance_to(&mut self, t_end: Real) -> Result<(), Instability> {
        while self.step_towards(t_end)? {}
        Ok(())
    }
    /// Conserved quantities of the evolving particles.
    fn diagnostics(&self) -> Diagnostics;
    /// A copy of the state: every snapshot field the scene has.
    fn state(&self) -> State;
    /// A copy of one field; `None` where the scene has no such field.
    fn field(&self, field: Field) -> Option<FieldData>;
    /// Sets the velocities at the current time from a flat `N x D` array.
    fn set_velocity(&mut self, velocity: &[Real]) -> Result<(), String>;
    /// Everything needed to continue this run exactly (see [`resume`]).
    fn restart(&self) -> Restart;
}

impl<const D: usize, K: Kernel, F: Discretisation> Solver for Simulation<D, K, F> {
    fn dimension(&self) -> usize {
        D
    }
    fn formulation(&self) -> &'static str {
        F::NAME
    }
    fn kernel(&self) -> &'static str {
        K::NAME
    }
    fn time(&self) -> Real {
        Simulation::time(self)
    }
    fn steps(&self) -> u64 {
        Simulation::steps(self)
    }
    fn next_dt(&self) -> Real {
        Simulation::next_dt(self)
    }
    fn len(&self) -> usize {
        self.particles().len()
    }
    fn active(&self) -> usize {
        self.particles().active
    }
    fn pairs(&self) -> usize {
        self.neighbours().list().pairs()
    }
    fn step(&mut self) -> Result<(), Instability> {
        Simulation::step(self)
    }
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability> {
        Simulation::step_towards(self, t_end)
    }
    fn diagnostics(&self) -> Diagnostics {
        Simulation::diagnostics(self)
    }
    fn state(&self) -> State {
        State::of(&self.view())
    }
    fn field(&self, field: Field) -> Option<FieldData> {
        field.read(&self.view())
    }
    fn set_velocity(&mut self, velocity: &[Real]) -> Result<(), String> {
        let n = self.particles().len();
        if velocity.len() != n * D {
            return Err(format!("velocity needs {n} x {D} = {} values, got {}", n * D, velocity.len()));
        }
        let v: Vec<Vector<D>> = velocity.chunks_exact(D).map(Vector::<D>::from_column_slice).collect();
        self.set_synchronised_velocity(&v);
        Ok(())
    }
    fn restart(&self) -> Restart {
        let view = self.view();
        Restart {
            dimension: D,
            particles: self.particles().len(),
            active: self.particles().active,
            time: Simulation::time(self),
            steps: Simulation::steps(self),
            step_sizes: [self.last_dt(), Simulation::next_dt(self), self.initial_dt()],
            fields: Field::restart().filter_map(|f| Some((f, f.read(&view)?))).collect(),
        }
    }
}

/// Builds the solver a case describes.
pub fn build(case: &Case) -> Result<Box<dyn Solver>, CaseError> {
    case.validate()?;
    match case.simulation.dimension {
        1 => with_kernel::<1>(case),
        2 => with_kernel::<2>(case),
        3 => with_kernel::<3>(case),
        d => Err(CaseError::at("simulation.dimension", format!("must be 1, 2 or 3, not {d}"))),
    }
}

fn with_kernel<const D: usize>(case: &Case) -> Result<Box<dyn Solver>, CaseError> {
    match case.simulation.kernel {
        KernelName::CubicSpline => with_formulation::<D, CubicSpline>(case),
        KernelName::QuinticSpline => with_formulation::<D, QuinticSpline>(case),
        KernelName::WendlandC2 => with_formulation::<D, WendlandC2>(case),
        KernelName::WendlandC4 => with_formulation::<D, WendlandC4>(case),
    }
}

fn with_formulation<const D: usize, K: Kernel>(case: &Case) -> Result<Box<dyn Solver>, CaseError> {
    match case.simulation.formulation {
        FormulationName::Conventional => start::<D, K, Conventional>(case),
        FormulationName::MovingFrameForm1 => start::<D, K, MovingFrameForm1>(case),
        FormulationName::MovingFrameForm2 => start::<D, K, MovingFrameForm2>(case),
    }
}

fn start<const D: usize, K: Kernel, F: Discretisation>(case: &Case) -> Result<Box<dyn Solver>, CaseError> {
    let (mut particles, materials) = particles::<D>(case)?;
    if case.simulation.initial_density == InitialDensityName::Summation {
        start_from_summation_density::<D, K>(case, &mut particles, &materials);
    }
    let walls = walls::<D>(case);
    check_walls(case, &particles, &walls)?;
    let sim = Simulation::<D, K, F>::with_strength(
        particles,
        materials,
        strengths(case),
        contact_pairs(case),
        walls,
        settings(case),
    )
    .map_err(|e| CaseError {
        key: None,
        line: None,
        message: format!("the initial state is not physical: {e}"),
    })?;
    Ok(Box::new(sim))
}

/// Replaces the active particles' densities by their summation densities, keeping each body's
/// given pressure (or internal energy); in a body with a smoothed interface, each particle's own
/// pressure.
pub fn start_from_summation_density<const D: usize, K: Kernel>(
    case: &Case,
    particles: &mut Particles<D>,
    materials: &[Eos],
) {
    let mut rho = vec![0.0; particles.active];
    summation_density::<D, K>(&particles.position, &particles.mass, &particles.smoothing_length, &mut rho);
    let smoothed = |name: &str| case.interfaces.iter().any(|c| c.bodies.iter().any(|b| b == name));
    for (i, &r) in rho.iter().enumerate() {
        let body = &case.bodies[particles.body[i] as usize];
        let eos = &materials[particles.material[i] as usize];
        let th = &mut particles.thermo[i];
        if smoothed(&body.name) {
            let p = eos.pressure(th.density, th.internal_energy);
            let (a, b) = eos.affine(r);
            th.density = r;
            if b != 0.0 {
                th.internal_energy = ((p - a) / b).max(0.0);
            }
            continue;
        }
        th.density = r;
        if let (Some(p), None) = (body.pressure, body.internal_energy) {
            let (a, b) = materials[particles.material[i] as usize].affine(r);
            if b != 0.0 {
                th.internal_energy = ((p - a) / b).max(0.0);
            }
        }
    }
}

/// The integration settings a case asks for.
pub fn settings(case: &Case) -> Settings {
    let v = &case.viscosity;
    Settings {
        courant: case.simulation.courant,
        energy: match case.simulation.energy {
            EnergyName::Formulation => EnergyForm::Formulation,
            EnergyName::Symmetric => EnergyForm::Symmetric,
        },
        viscosity: match v.model {
            ViscosityModel::None => Viscosity::None,
            ViscosityModel::VonNeumannRichtmyer => Viscosity::VonNeumannRichtmyer(VonNeumannRichtmyer {
                linear: v.linear,
                quadratic: v.quadratic,
            }),
            ViscosityModel::Monaghan => {
                Viscosity::Monaghan(Monaghan { alpha: v.alpha, beta: v.beta, ..Monaghan::default() })
            }
        },
        adaptive_smoothing: match case.simulation.smoothing_length {
            SmoothingLengthName::Constant => None,
            SmoothingLengthName::Adaptive => Some(case.simulation.smoothing_length_factor),
        },
        artificial_stress: case.artificial_stress.as_ref().map(|a| ArtificialStress {
            epsilon: a.epsilon,
            exponent: a.exponent,
            spacing: smallest_spacing(case),
        }),
        energy_growth_limit: (case.simulation.energy_growth_limit > 0.0)
            .then_some(case.simulation.energy_growth_limit),
        gradient_correction: case.simulation.gradient_correction != GradientCorrectionName::None,
        hourglass: (case.simulation.hourglass > 0.0)
            .then(|| Hourglass { alpha: case.simulation.hourglass, ..Hourglass::default() }),
        hourglass_stiffness: (case.simulation.hourglass_stiffness > 0.0)
            .then_some(HourglassStiffness { beta: case.simulation.hourglass_stiffness }),
        conductivity: (case.simulation.conductivity > 0.0)
            .then_some(Conductivity { alpha: case.simulation.conductivity }),
        xsph: (case.simulation.xsph > 0.0).then_some(Xsph { epsilon: case.simulation.xsph }),
        viscosity_switch: (v.switch == ViscositySwitchName::MorrisMonaghan).then_some(MorrisMonaghan {
            alpha_min: v.alpha_min,
            alpha_max: v.alpha,
            decay: v.switch_decay,
        }),
        ..Settings::default()
    }
}

/// Each material's strength model.
pub fn strengths(case: &Case) -> Vec<Strength> {
    case.materials
        .iter()
        .map(|m| match m.strength {
            None => Strength::None,
            Some(StrengthSection::Elastic { shear_modulus }) => {
                Strength::Elastic(Hypoelastic { shear_modulus })
            }
            Some(StrengthSection::ElasticPlastic { shear_modulus, yield_stress, hardening_modulus }) => {
                Strength::Plastic(J2Plasticity { shear_modulus, yield_stress, hardening_modulus })
            }
            Some(StrengthSection::Bilinear {
                youngs_modulus,
                poisson_ratio,
                yield_stress,
                tangent_modulus,
            }) => Strength::Plastic(J2Plasticity::bilinear(
                youngs_modulus,
                poisson_ratio,
                yield_stress,
                tangent_modulus,
            )),
        })
        .collect()
}

/// The body pairs in contact, at the smallest particle spacing of the bodies involved.
pub fn contact_pairs(case: &Case) -> ContactPairs {
    let index = |name: &str| case.bodies.iter().position(|b| b.name == name).unwrap_or(0);
    let pairs: Vec<(usize, usize)> =
        case.contact.iter().map(|c| (index(&c.bodies[0]), index(&c.bodies[1]))).collect();
    if pairs.is_empty() {
        return ContactPairs::none();
    }
    let distance = pairs
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .map(|k| case.bodies[k].spacing.unwrap_or(case.simulation.spacing))
        .fold(Real::INFINITY, Real::min);
    ContactPairs::new(case.bodies.len(), &pairs, distance)
}

/// The smallest particle spacing of any body.
fn smallest_spacing(case: &Case) -> Real {
    case.bodies.iter().map(|b| b.spacing.unwrap_or(case.simulation.spacing)).fold(Real::INFINITY, Real::min)
}

/// The case's rigid walls, with the smallest particle spacing as their contact distance.
pub fn walls<const D: usize>(case: &Case) -> Vec<Wall<D>> {
    case.walls
        .iter()
        .map(|w| {
            Wall::new(
                Vector::<D>::from_column_slice(&w.point),
                Vector::<D>::from_column_slice(&w.normal),
                smallest_spacing(case),
            )
        })
        .collect()
}

/// Every particle starts on the material side of every wall.
fn check_walls<const D: usize>(
    case: &Case,
    particles: &Particles<D>,
    walls: &[Wall<D>],
) -> Result<(), CaseError> {
    for (k, wall) in walls.iter().enumerate() {
        if let Some(i) = (0..particles.len()).find(|&i| wall.distance_of(&particles.position[i]) <= 0.0) {
            let body = &case.bodies[particles.body[i] as usize].name;
            return Err(CaseError::at(
                format!("walls[{k}].point"),
                format!(
                    "body `{body}` has particles behind this wall (at {:?}): move the wall or flip its `normal`",
                    particles.position[i].as_slice()
                ),
            ));
        }
    }
    Ok(())
}

/// The equation of state of a material section.
pub fn eos(section: &EosSection) -> Eos {
    match *section {
        EosSection::IdealGas { gamma } => Eos::IdealGas(IdealGas { gamma }),
        EosSection::Linear { bulk_modulus, reference_density } => {
            Eos::Linear(LinearPolynomial { bulk_modulus, reference_density })
        }
        EosSection::Tait { reference_density, sound_speed, gamma } => {
            Eos::Tait(Tait { reference_density, sound_speed, gamma })
        }
        EosSection::MieGruneisen { reference_density, sound_speed, slope, gamma } => {
            Eos::MieGruneisen(MieGruneisen { reference_density, sound_speed, slope, gamma })
        }
    }
}

/// The particles of every body (boundary bodies last) and the materials they index.
pub fn particles<const D: usize>(case: &Case) -> Result<(Particles<D>, Vec<Eos>), CaseError> {
    let materials: Vec<Eos> = case.materials.iter().map(|m| eos(&m.eos)).collect();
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
    let rho = body.density;
    let e = match (body.pressure, body.internal_energy) {
        (_, Some(e)) => e,
        (Some(p), None) => {
            let (a, b) = eos.affine(rho);
            if b != 0.0 {
                (p - a) / b
            } else if (p - a).abs() <= 1e-12 * p.abs().max(a.abs()).max(1e-300) {
                0.0
            } else {
                return Err(CaseError::at(
                    format!("bodies[{k}].pressure"),
                    format!("this material's pressure does not depend on energy (it is {a:e} at density {rho}): remove `pressure`"),
                ));
            }
        }
        (None, None) => 0.0,
    };
    if !(e >= 0.0 && e.is_finite()) {
        return Err(CaseError::at(
            format!("bodies[{k}].pressure"),
            format!("gives a negative internal energy {e:e}"),
        ));
    }
    let velocity = body.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| Vector::<D>::from_column_slice(v));
    let (lo, hi) = body.shape.bounds();
    let estimate: Real = lo.iter().zip(&hi).map(|(a, b)| (b - a) / dx + 1.0).product();
    if estimate > 2e8 {
        return Err(CaseError::at(
            format!("bodies[{k}].spacing"),
            format!("would make about {estimate:.1e} particles: use a coarser spacing"),
        ));
    }
    let lattice = lattice::<D>(&body.shape, dx);
    if lattice.is_empty() {
        return Err(CaseError::at(
            format!("bodies[{k}].shape"),
            format!("holds no particle at spacing {dx}: make it larger or the spacing smaller"),
        ));
    }
    let mass = rho * dx.powi(D as i32);
    let field = VelocityField::<D>::of(body);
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

/// The particle positions of a shape: the centres of the cubic lattice cells of size `dx` that
/// lie inside it. A box's lattice starts at its lower corner; a cylinder's is aligned with its
/// axis, with layers at `(k + 1/2) dx` from the base and the cross-section lattice symmetric
/// about the axis.
fn lattice<const D: usize>(shape: &Shape, dx: Real) -> Vec<Vector<D>> {
    match shape {
        Shape::Box { min, max } => {
            let mut counts = [0usize; D];
            for a in 0..D {
                counts[a] = ((max[a] - min[a]) / dx).round() as usize;
            }
            let total: usize = counts.iter().product();
            (0..total)
                .map(|index| {
                    let mut rest = index;
                    let mut x = Vector::<D>::zeros();
                    for a in 0..D {
                        let c = rest % counts[a];
                        rest /= counts[a];
                        x[a] = min[a] + (c as Real + 0.5) * dx;
                    }
                    x
                })
                .collect()
        }
        Shape::Cylinder { base, axis, radius, length } => {
            let v = |a: &[Real]| nalgebra::Vector3::new(a[0], a[1], a[2]);
            let along = v(axis).normalize();
            // The coordinate axis least aligned with the cylinder's gives the first cross axis.
            let least = (0..3).min_by(|&a, &b| along[a].abs().total_cmp(&along[b].abs())).unwrap_or(0);
            let across = (nalgebra::Vector3::ith(least, 1.0) - along * along[least]).normalize();
            let third = along.cross(&across);
            let layers = (length / dx).round() as usize;
            let half = (radius / dx).ceil() as i64;
            let mut points = Vec::new();
            for layer in 0..layers {
                for i in -half..half {
                    for j in -half..half {
                        let (a, b) = ((i as Real + 0.5) * dx, (j as Real + 0.5) * dx);
                        if a * a + b * b <= radius * radius {
                            let p = v(base) + along * ((layer as Real + 0.5) * dx) + across * a + third * b;
                            points.push(Vector::<D>::from_fn(|r, _| p[r]));
                        }
                    }
                }
            }
            points
        }
    }
}

/// A body's `angular_velocity` and `velocity_gradient` as one linear field about the centre of
/// its shape (of the box around it): `v(x) = G (x - c)`, with the rotation's skew part in `G`.
struct VelocityField<const D: usize> {
    gradient: crate::types::Matrix<D>,
    centre: Vector<D>,
}

impl<const D: usize> VelocityField<D> {
    fn of(body: &BodySection) -> Self {
        let (min, max) = body.shape.bounds();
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
        Self { gradient, centre }
    }

    fn at(&self, x: &Vector<D>) -> Vector<D> {
        self.gradient * (x - self.centre)
    }
}

/// A run's complete state for a restart folder: its clock and every restart field
/// ([`Field::restart`]) the scene has.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Restart {
    /// Spatial dimension.
    pub dimension: usize,
    /// Number of particles, boundary particles included.
    pub particles: usize,
    /// Number of evolving particles (they come first).
    pub active: usize,
    /// Simulated time.
    pub time: Real,
    /// Steps taken.
    pub steps: u64,
    /// `[last step, next stable step, first stable step]`.
    pub step_sizes: [Real; 3],
    /// The fields, in the table's order.
    pub fields: Vec<(Field, FieldData)>,
}

impl Restart {
    /// The checkpoint this restart state describes, for a `D`-dimensional run with `materials`
    /// materials; an error names what does not fit.
    fn checkpoint<const D: usize>(&self, materials: usize) -> Result<Checkpoint<D>, String> {
        let n = self.particles;
        if self.dimension != D {
            return Err(format!(
                "the restart state is {}-dimensional, the case {D}-dimensional",
                self.dimension
            ));
        }
        if self.active > n {
            return Err(format!("the restart state has {} active particles of {n}", self.active));
        }
        if !(self.time.is_finite() && self.time >= 0.0) {
            return Err(format!("the restart clock's time is {}, not a finite time >= 0", self.time));
        }
        // The last step is zero in a folder written before the first step.
        for ((name, least), dt) in
            [("last_dt", 0.0), ("next_dt", Real::MIN_POSITIVE), ("first_dt", Real::MIN_POSITIVE)]
                .iter()
                .zip(self.step_sizes)
        {
            if !(dt.is_finite() && dt >= *least) {
                return Err(format!("the restart clock's `{name}` is {dt}, not a finite step > 0"));
            }
        }
        let has = |f: Field| self.fields.iter().any(|(g, _)| *g == f);
        let solid = Field::restart().any(|f| f.spec().scope == Scope::Solid && has(f));
        for field in Field::restart() {
            let spec = field.spec();
            if !has(field) && (spec.scope == Scope::All || (solid && spec.scope == Scope::Solid)) {
                return Err(format!("the restart state lacks the field `{}`", spec.name));
            }
        }
        for (field, data) in &self.fields {
            let spec = field.spec();
            let width = spec.layout.width(D);
            let kind_ok = matches!(
                (spec.kind, data),
                (Kind::Real, FieldData::Real(_)) | (Kind::Integer, FieldData::Integer(_))
            );
            if !kind_ok || data.len() != n * width {
                return Err(format!(
                    "the restart field `{}` holds {} values, not {n} x {width} {}",
                    spec.name,
                    data.len(),
                    match spec.kind {
                        Kind::Real => "reals",
                        Kind::Integer => "integers",
                    }
                ));
            }
        }
        for (field, data) in &self.fields {
            if let FieldData::Real(values) = data {
                if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                    let name = field.spec().name;
                    return Err(format!("the restart field `{name}` holds {} at index {k}", values[k]));
                }
            }
        }
        if let Some((_, FieldData::Integer(m))) = self.fields.iter().find(|(f, _)| *f == Field::Material) {
            if let Some(bad) = m.iter().find(|&&m| m < 0 || m as usize >= materials) {
                return Err(format!("the restart state names material {bad}, but the case has {materials}"));
            }
        }
        let mut checkpoint = Checkpoint {
            particles: Particles {
                thermo: vec![Thermo::default(); n],
                active: self.active,
                ..Particles::default()
            },
            smoothing_length_cap: vec![],
            time: self.time,
            steps: self.steps,
            last_dt: self.step_sizes[0],
            next_dt: self.step_sizes[1],
            initial_dt: self.step_sizes[2],
            solid: None,
            reference: vec![],
        };
        for (field, data) in &self.fields {
            field.restore(&mut checkpoint, data);
        }
        Ok(checkpoint)
    }
}

/// Continues the run of `case` from `state` (written by [`Solver::restart`]).
pub fn resume(case: &Case, state: &Restart) -> Result<Box<dyn Solver>, CaseError> {
    case.validate()?;
    fn with_kernel<const D: usize>(case: &Case, state: &Restart) -> Result<Box<dyn Solver>, CaseError> {
        match case.simulation.kernel {
            KernelName::CubicSpline => with_formulation::<D, CubicSpline>(case, state),
            KernelName::QuinticSpline => with_formulation::<D, QuinticSpline>(case, state),
            KernelName::WendlandC2 => with_formulation::<D, WendlandC2>(case, state),
            KernelName::WendlandC4 => with_formulation::<D, WendlandC4>(case, state),
        }
    }
    fn with_formulation<const D: usize, K: Kernel>(
        case: &Case,
        state: &Restart,
    ) -> Result<Box<dyn Solver>, CaseError> {
        match case.simulation.formulation {
            FormulationName::Conventional => go::<D, K, Conventional>(case, state),
            FormulationName::MovingFrameForm1 => go::<D, K, MovingFrameForm1>(case, state),
            FormulationName::MovingFrameForm2 => go::<D, K, MovingFrameForm2>(case, state),
        }
    }
    fn go<const D: usize, K: Kernel, F: Discretisation>(
        case: &Case,
        state: &Restart,
    ) -> Result<Box<dyn Solver>, CaseError> {
        let materials: Vec<Eos> = case.materials.iter().map(|m| eos(&m.eos)).collect();
        let checkpoint = state.checkpoint::<D>(materials.len()).map_err(|m| CaseError::at("restart", m))?;
        Ok(Box::new(Simulation::<D, K, F>::resume(
            checkpoint,
            materials,
            strengths(case),
            contact_pairs(case),
            walls::<D>(case),
            settings(case),
        )))
    }
    match case.simulation.dimension {
        1 => with_kernel::<1>(case, state),
        2 => with_kernel::<2>(case, state),
        3 => with_kernel::<3>(case, state),
        d => Err(CaseError::at("simulation.dimension", format!("must be 1, 2 or 3, not {d}"))),
    }
}
