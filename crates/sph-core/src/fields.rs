//! The particle fields: one table that says, for every field a run reads or writes, its name,
//! layout, units, which scenes have it, whether snapshots and restart folders carry it, and
//! where its values live. The snapshot and restart writers and readers, [`State`] (the copy of
//! a run's state that tests, the CLI and Python see) and the Python getters all go through it,
//! so a new field is one entry here.
//!
//! The solver's hot loops keep their own typed storage ([`crate::particles::Particles`] and the
//! schemes' arrays); an entry's `read` copies a field out of it and its `restore` puts a restart
//! field back into a [`Checkpoint`].

use crate::particle_order::in_id_order;
use crate::particles::Thermo;
use crate::state::{Checkpoint, SolidState};
use crate::strength::{von_mises, Tensor};
use crate::types::{Real, Vector};
use crate::variables::Variable;

/// How many values a field has per particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One value.
    Scalar,
    /// `D` components.
    Vector,
    /// A `D x D` tensor, row-major.
    Tensor,
    /// A 3 x 3 tensor, row-major (the strength models' stress in plane and uniaxial strain).
    Tensor3,
}

impl Layout {
    /// The per-particle shape in `dimension` dimensions (empty for a scalar).
    pub fn shape(self, dimension: usize) -> Vec<usize> {
        match self {
            Layout::Scalar => vec![],
            Layout::Vector => vec![dimension],
            Layout::Tensor => vec![dimension, dimension],
            Layout::Tensor3 => vec![3, 3],
        }
    }

    /// Values per particle in `dimension` dimensions.
    pub fn width(self, dimension: usize) -> usize {
        self.shape(dimension).iter().product()
    }
}

/// The value type of a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// 64-bit floating point.
    Real,
    /// 32-bit integer.
    Integer,
}

/// Which scenes have a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Every scene.
    All,
    /// Scenes with strength.
    Solid,
    /// Scenes with the viscosity switch ([`crate::viscosity::MorrisMonaghan`]).
    ViscositySwitch,
    /// Scenes of the total-Lagrangian formulation ([`crate::scheme::total_lagrangian`]).
    TotalLagrangian,
    /// Scenes whose materials' models declare the variable ([`crate::variables`]).
    Declared,
}

/// What the table says of one field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldSpec {
    /// The dataset name in snapshots and restart files, and the Python attribute.
    pub name: &'static str,
    /// What it is.
    pub doc: &'static str,
    /// Units, in terms of the case's consistent units (`D` is the dimension).
    pub units: &'static str,
    /// Values per particle.
    pub layout: Layout,
    /// Value type.
    pub kind: Kind,
    /// Which scenes have it.
    pub scope: Scope,
    /// Whether snapshots carry it (and so [`State`], `sph info` and the Python getters).
    pub snapshot: bool,
    /// Whether restart folders carry it: the run continues from these fields bit for bit.
    pub restart: bool,
}

/// The values of one field for every particle, flat (particle-major, then the layout's
/// components, row-major).
#[derive(Clone, Debug, PartialEq)]
pub enum FieldData {
    /// Floating-point values.
    Real(Vec<Real>),
    /// Integer values.
    Integer(Vec<i32>),
}

impl FieldData {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            FieldData::Real(v) => v.len(),
            FieldData::Integer(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The floating-point values (empty for an integer field).
    pub fn reals(&self) -> &[Real] {
        match self {
            FieldData::Real(v) => v,
            FieldData::Integer(_) => &[],
        }
    }

    /// The integer values (empty for a floating-point field).
    pub fn integers(&self) -> &[i32] {
        match self {
            FieldData::Integer(v) => v,
            FieldData::Real(_) => &[],
        }
    }
}

/// What the `read` of a field sees of a run.
#[derive(Clone, Copy, Debug)]
pub struct View<'a, const D: usize> {
    /// The particles.
    pub particles: &'a crate::particles::Particles<D>,
    /// The last step taken (the leapfrog's velocities are half a step behind).
    pub last_dt: Real,
    /// The solid state, in solid scenes.
    pub solid: Option<&'a SolidState>,
    /// The reference positions, in solid scenes.
    pub reference: &'a [Vector<D>],
    /// The caps of the adaptive smoothing lengths.
    pub smoothing_length_cap: &'a [Real],
    /// Whether the scene has the viscosity switch (and so each particle's `alpha`): from the
    /// settings, not from the array's length, which is zero for a selection of no particles too.
    pub viscosity_switch: bool,
    /// Where each particle is stored, by id ([`crate::particle_order::ParticleOrder::slots`]):
    /// the arrays above are in storage order, and a field is read out in id order. Empty while
    /// the two orders are the same.
    pub slots: &'a [u32],
}

impl<const D: usize> View<'_, D> {
    /// `data` (one entry per stored particle) in id order.
    fn in_id_order(&self, data: FieldData) -> FieldData {
        let n = self.particles.len();
        if self.slots.is_empty() || n == 0 || self.slots.len() != n {
            return data;
        }
        match data {
            FieldData::Real(v) => FieldData::Real(in_id_order(v, self.slots)),
            FieldData::Integer(v) => FieldData::Integer(in_id_order(v, self.slots)),
        }
    }

    /// A declared variable's values, where the scene carries it.
    fn variable(&self, variable: Variable) -> Option<FieldData> {
        self.solid.and_then(|solid| solid.internal.column(variable)).map(FieldData::Real)
    }

    /// Each stored particle's id.
    fn ids(&self) -> FieldData {
        let mut ids = vec![0i32; self.particles.len()];
        for (id, &slot) in self.slots.iter().enumerate() {
            ids[slot as usize] = id as i32;
        }
        if self.slots.is_empty() {
            ids.iter_mut().enumerate().for_each(|(k, id)| *id = k as i32);
        }
        FieldData::Integer(ids)
    }

    /// Velocities at the current time, `v^n = v^{n-1/2} + dt^{n-1/2} / 2 a^n` (boundary particles
    /// keep their own).
    pub fn synchronised_velocity(&self) -> Vec<Vector<D>> {
        let p = self.particles;
        let half = 0.5 * self.last_dt;
        (0..p.len())
            .map(|i| if i < p.active { p.velocity[i] + p.acceleration[i] * half } else { p.velocity[i] })
            .collect()
    }
}

fn vectors<const D: usize>(v: &[Vector<D>]) -> FieldData {
    FieldData::Real(v.iter().flat_map(|x| x.iter().copied()).collect())
}

fn thermo(t: &[Thermo], f: impl Fn(&Thermo) -> Real) -> FieldData {
    FieldData::Real(t.iter().map(f).collect())
}

/// The Cauchy stress `S - (p + q) I` (its `D x D` block), row-major.
fn cauchy<const D: usize>(solid: &SolidState, t: &[Thermo]) -> FieldData {
    let mut out = Vec::with_capacity(t.len() * D * D);
    for (i, th) in t.iter().enumerate() {
        let s = solid.acting_deviatoric(i);
        for r in 0..D {
            for c in 0..D {
                let isotropic = if r == c { th.pressure + th.viscous_pressure } else { 0.0 };
                out.push(s[(r, c)] - isotropic);
            }
        }
    }
    FieldData::Real(out)
}

fn tensors3(t: &[Tensor]) -> FieldData {
    FieldData::Real(t.iter().flat_map(|m| m.transpose().iter().copied().collect::<Vec<_>>()).collect())
}

fn to_vectors<const D: usize>(v: &FieldData) -> Vec<Vector<D>> {
    v.reals().chunks_exact(D).map(Vector::<D>::from_column_slice).collect()
}

fn set_thermo(c: &mut [Thermo], v: &FieldData, f: impl Fn(&mut Thermo, Real)) {
    for (t, &x) in c.iter_mut().zip(v.reals()) {
        f(t, x);
    }
}

fn solid_of<const D: usize>(c: &mut Checkpoint<D>) -> &mut SolidState {
    c.solid.get_or_insert_with(SolidState::default)
}

fn restore_variable<const D: usize>(c: &mut Checkpoint<D>, variable: Variable, v: &FieldData) {
    solid_of(c).internal.set_column(variable, v.reals());
}

macro_rules! registry {
    (@restart ()) => { false };
    (@restart ($($restore:tt)+)) => { true };
    (@restore $c:ident, $v:ident, ()) => { () };
    (@accessor false $($rest:tt)*) => {};
    (@accessor true $variant:ident $name:ident Real All $doc:expr) => {
        #[doc = $doc]
        pub fn $name(&self) -> &[Real] {
            self.get(Field::$variant).map_or(&[], FieldData::reals)
        }
    };
    (@accessor true $variant:ident $name:ident Integer All $doc:expr) => {
        #[doc = $doc]
        pub fn $name(&self) -> &[i32] {
            self.get(Field::$variant).map_or(&[], FieldData::integers)
        }
    };
    (@accessor true $variant:ident $name:ident Real ViscositySwitch $doc:expr) => {
        registry!(@accessor true $variant $name Real Solid $doc);
    };
    (@accessor true $variant:ident $name:ident Real Declared $doc:expr) => {
        registry!(@accessor true $variant $name Real Solid $doc);
    };
    (@accessor true $variant:ident $name:ident Real Solid $doc:expr) => {
        #[doc = $doc]
        pub fn $name(&self) -> Option<&[Real]> {
            self.get(Field::$variant).map(FieldData::reals)
        }
    };
    (@restore $c:ident, $v:ident, (|$rc:ident, $rv:ident| $e:expr)) => {{ let ($rc, $rv) = ($c, $v); $e; }};
    ($(
        $(#[doc = $doc:literal])+
        $variant:ident($name:ident), $layout:ident, $kind:ident, $units:literal, $scope:ident,
            snapshot: $snapshot:tt, read: |$s:ident| $read:expr, restore: ($($restore:tt)*);
    )+) => {
        /// A particle field (see the module documentation for the table).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Field {
            $($(#[doc = $doc])+ $variant,)+
        }

        impl Field {
            /// Every field, in the table's order (the order of snapshot datasets).
            pub const ALL: &'static [Field] = &[$(Field::$variant),+];

            /// What the table says of this field.
            pub fn spec(self) -> &'static FieldSpec {
                match self {
                    $(Field::$variant => &FieldSpec {
                        name: stringify!($name),
                        doc: concat!($($doc),+),
                        units: $units,
                        layout: Layout::$layout,
                        kind: Kind::$kind,
                        scope: Scope::$scope,
                        snapshot: $snapshot,
                        restart: registry!(@restart ($($restore)*)),
                    },)+
                }
            }

            /// Copies this field out of a run, in id order
            /// ([`crate::particle_order`]); `None` where the scene has no such field.
            pub fn read<const D: usize>(self, view: &View<'_, D>) -> Option<FieldData> {
                let data = match self {
                    $(Field::$variant => { let $s = view; $read },)+
                };
                Some(view.in_id_order(data?))
            }

            /// Puts restart data back into a checkpoint; `v` has been checked against the spec.
            pub fn restore<const D: usize>(self, c: &mut Checkpoint<D>, v: &FieldData) {
                match self {
                    $(Field::$variant => registry!(@restore c, v, ($($restore)*)),)+
                }
            }
        }

        /// The snapshot fields, each by name (`None` or empty where the scene has none).
        impl State {
            $(registry!(@accessor $snapshot $variant $name $kind $scope concat!($($doc),+));)+
        }
    };
}

registry! {
    /// Positions.
    Position(position), Vector, Real, "length", All, snapshot: true,
        read: |s| Some(vectors(&s.particles.position)),
        restore: (|c, v| c.particles.position = to_vectors(v));
    /// Velocities at the snapshot's time.
    Velocity(velocity), Vector, Real, "length/time", All, snapshot: true,
        read: |s| Some(vectors(&s.synchronised_velocity())),
        restore: ();
    /// The leapfrog's half-step velocities `v^{n-1/2}`.
    VelocityHalfStep(velocity_half_step), Vector, Real, "length/time", All, snapshot: false,
        read: |s| Some(vectors(&s.particles.velocity)),
        restore: (|c, v| c.particles.velocity = to_vectors(v));
    /// Accelerations `a^n`.
    Acceleration(acceleration), Vector, Real, "length/time^2", All, snapshot: false,
        read: |s| Some(vectors(&s.particles.acceleration)),
        restore: (|c, v| c.particles.acceleration = to_vectors(v));
    /// Density.
    Density(density), Scalar, Real, "mass/length^D", All, snapshot: true,
        read: |s| Some(thermo(&s.particles.thermo, |t| t.density)),
        restore: (|c, v| set_thermo(&mut c.particles.thermo, v, |t, x| t.density = x));
    /// Thermodynamic pressure (without the artificial viscous pressure).
    Pressure(pressure), Scalar, Real, "stress", All, snapshot: true,
        read: |s| Some(thermo(&s.particles.thermo, |t| t.pressure)),
        restore: (|c, v| set_thermo(&mut c.particles.thermo, v, |t, x| t.pressure = x));
    /// Specific internal energy.
    InternalEnergy(internal_energy), Scalar, Real, "energy/mass", All, snapshot: true,
        read: |s| Some(thermo(&s.particles.thermo, |t| t.internal_energy)),
        restore: (|c, v| set_thermo(&mut c.particles.thermo, v, |t, x| t.internal_energy = x));
    /// Sound speed (the longitudinal wave speed in a solid).
    SoundSpeed(sound_speed), Scalar, Real, "length/time", All, snapshot: false,
        read: |s| Some(thermo(&s.particles.thermo, |t| t.sound_speed)),
        restore: (|c, v| set_thermo(&mut c.particles.thermo, v, |t, x| t.sound_speed = x));
    /// Artificial viscous pressure `q` (von Neumann-Richtmyer).
    ViscousPressure(viscous_pressure), Scalar, Real, "stress", All, snapshot: false,
        read: |s| Some(thermo(&s.particles.thermo, |t| t.viscous_pressure)),
        restore: (|c, v| set_thermo(&mut c.particles.thermo, v, |t, x| t.viscous_pressure = x));
    /// Mass.
    Mass(mass), Scalar, Real, "mass", All, snapshot: true,
        read: |s| Some(FieldData::Real(s.particles.mass.clone())),
        restore: (|c, v| c.particles.mass = v.reals().to_vec());
    /// Smoothing length `h`.
    SmoothingLength(smoothing_length), Scalar, Real, "length", All, snapshot: true,
        read: |s| Some(FieldData::Real(s.particles.smoothing_length.clone())),
        restore: (|c, v| c.particles.smoothing_length = v.reals().to_vec());
    /// The largest smoothing length each particle may adapt to.
    SmoothingLengthCap(smoothing_length_cap), Scalar, Real, "length", All, snapshot: false,
        read: |s| Some(FieldData::Real(s.smoothing_length_cap.to_vec())),
        restore: (|c, v| c.smoothing_length_cap = v.reals().to_vec());
    /// The particle's stable id: its index when the run started, which snapshots, restart
    /// folders and Python arrays are ordered by, however the solver stores the particles
    /// ([`crate::particle_order`]); so `id[k] = k` in every output.
    Id(id), Scalar, Integer, "", All, snapshot: true,
        read: |s| Some(s.ids()),
        restore: ();
    /// Body id (the index of the body in the case).
    Body(body), Scalar, Integer, "", All, snapshot: true,
        read: |s| Some(FieldData::Integer(s.particles.body.clone())),
        restore: (|c, v| c.particles.body = v.integers().to_vec());
    /// Material index (in the case's list).
    Material(material), Scalar, Integer, "", All, snapshot: false,
        read: |s| Some(FieldData::Integer(s.particles.material.iter().map(|&m| m as i32).collect())),
        restore: (|c, v| c.particles.material = v.integers().iter().map(|&m| m as u16).collect());
    /// Cauchy stress `-(p + q) I + S`, tension positive.
    Stress(stress), Tensor, Real, "stress", Solid, snapshot: true,
        read: |s| s.solid.map(|solid| cauchy::<D>(solid, &s.particles.thermo)),
        restore: ();
    /// Von Mises equivalent stress of the deviator.
    VonMises(von_mises), Scalar, Real, "stress", Solid, snapshot: true,
        read: |s| s.solid.map(|solid| {
            FieldData::Real((0..solid.deviatoric.len()).map(|i| von_mises(&solid.acting_deviatoric(i))).collect())
        }),
        restore: ();
    /// Equivalent plastic strain (plastic models).
    PlasticStrain(plastic_strain), Scalar, Real, "", Declared, snapshot: true,
        read: |s| s.variable(Variable::PlasticStrain),
        restore: (|c, v| restore_variable(c, Variable::PlasticStrain, v));
    /// Temperature (thermal models, such as Johnson-Cook's).
    Temperature(temperature), Scalar, Real, "temperature", Declared, snapshot: true,
        read: |s| s.variable(Variable::Temperature),
        restore: (|c, v| restore_variable(c, Variable::Temperature, v));
    /// Damage, 0 (intact) to 1 (failed: no tension, no shear).
    Damage(damage), Scalar, Real, "", Declared, snapshot: true,
        read: |s| s.variable(Variable::Damage),
        restore: (|c, v| restore_variable(c, Variable::Damage, v));
    /// The number of flaws a tensile-fracture model has activated.
    ActiveFlaws(active_flaws), Scalar, Real, "", Declared, snapshot: true,
        read: |s| s.variable(Variable::ActiveFlaws),
        restore: (|c, v| restore_variable(c, Variable::ActiveFlaws, v));
    /// The activation strain of a particle's next flaw (tensile fracture; restart only).
    FlawStrain(flaw_strain), Scalar, Real, "", Declared, snapshot: false,
        read: |s| s.variable(Variable::FlawStrain),
        restore: (|c, v| restore_variable(c, Variable::FlawStrain, v));
    /// A particle's Weibull count `k V` (tensile fracture; restart only).
    WeibullCount(weibull_count), Scalar, Real, "", Declared, snapshot: false,
        read: |s| s.variable(Variable::WeibullCount),
        restore: (|c, v| restore_variable(c, Variable::WeibullCount, v));
    /// The 3 x 3 deviatoric stress `S` (plane and uniaxial strain included).
    DeviatoricStress(deviatoric), Tensor3, Real, "stress", Solid, snapshot: false,
        read: |s| s.solid.map(|solid| tensors3(&solid.deviatoric)),
        restore: (|c, v| solid_of(c).deviatoric = v.reals().chunks_exact(9).map(Tensor::from_row_slice).collect());
    /// Each particle's Monaghan `alpha` under the viscosity switch.
    ViscosityAlpha(viscosity_alpha), Scalar, Real, "", ViscositySwitch, snapshot: true,
        read: |s| s.viscosity_switch.then(|| FieldData::Real(s.particles.viscosity_alpha.clone())),
        restore: (|c, v| c.particles.viscosity_alpha = v.reals().to_vec());
    /// Reference positions: the initial ones (the hourglass stiffness), or those of the last
    /// re-referencing (total-Lagrangian).
    ReferencePosition(reference_position), Vector, Real, "length", Solid, snapshot: false,
        read: |s| s.solid.map(|_| vectors(s.reference)),
        restore: (|c, v| c.reference = to_vectors(v));
    /// Density in the reference configuration (total-Lagrangian).
    ReferenceDensity(reference_density), Scalar, Real, "mass / length^D", TotalLagrangian, snapshot: false,
        read: |s| s.solid.filter(|solid| !solid.reference_density.is_empty())
            .map(|solid| FieldData::Real(solid.reference_density.clone())),
        restore: (|c, v| solid_of(c).reference_density = v.reals().to_vec());
}

impl Field {
    /// The field of a dataset name.
    pub fn named(name: &str) -> Option<Field> {
        Field::ALL.iter().copied().find(|f| f.spec().name == name)
    }

    /// The fields snapshots carry.
    pub fn snapshot() -> impl Iterator<Item = Field> {
        Field::ALL.iter().copied().filter(|f| f.spec().snapshot)
    }

    /// The fields restart folders carry.
    pub fn restart() -> impl Iterator<Item = Field> {
        Field::ALL.iter().copied().filter(|f| f.spec().restart)
    }
}

/// A copy of a run's state: its snapshot fields (see [`Field::snapshot`]), read through the
/// accessors named after them (`state.density()`), by [`Field`] ([`State::get`]), or all at once
/// ([`State::fields`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Spatial dimension `D`.
    pub dimension: usize,
    /// Number of active particles, integrated in time (they come first; the rest are boundary
    /// particles, moved with their prescribed velocity).
    pub active: usize,
    /// The fields, in the table's order.
    fields: Vec<(Field, FieldData)>,
}

impl State {
    /// The state of `view`: every snapshot field the scene has.
    pub fn of<const D: usize>(view: &View<'_, D>) -> Self {
        let fields = Field::snapshot().filter_map(|f| Some((f, f.read(view)?))).collect();
        Self { dimension: D, active: view.particles.active, fields }
    }

    /// One field, if the state has it.
    pub fn get(&self, field: Field) -> Option<&FieldData> {
        self.fields.iter().find(|(f, _)| *f == field).map(|(_, data)| data)
    }

    /// Every field the state has, in the table's order.
    pub fn fields(&self) -> impl Iterator<Item = (Field, &FieldData)> {
        self.fields.iter().map(|(f, data)| (*f, data))
    }

    /// Number of particles, boundary particles included.
    pub fn len(&self) -> usize {
        self.get(Field::Mass).map_or(0, FieldData::len)
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
