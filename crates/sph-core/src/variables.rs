//! The per-particle variables that material models declare: the equivalent plastic strain of a
//! plastic model, the temperature of a thermal one, the damage of a damage model. A scene
//! carries exactly the variables its materials' models ask for ([`Internal`], one row per
//! particle), so a gas or an elastic solid carries none of them and a Johnson-Cook solid with
//! damage three (four more for tensile fracture's flaws); each is a row of the field table ([`crate::fields`]) and so reaches
//! snapshots, restart folders, the MPI ranks' rows and Python without a list of its own.
//!
//! # Adding a variable
//! One line in `variables!` below and its entry in the field table (its name, doc and units,
//! with scope `Declared`); the models that need it name it in their `variables()`. A leaf
//! module: the models, the state and the field table all import it.

use crate::types::Real;

macro_rules! variables {
    ($($(#[doc = $doc:literal])+ $variant:ident($name:literal),)+) => {
        /// A per-particle variable a material model may declare.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Variable {
            $($(#[doc = $doc])+ $variant,)+
        }

        impl Variable {
            /// Every variable, in the order rows hold them.
            pub const ALL: &'static [Variable] = &[$(Variable::$variant),+];

            /// The field name (snapshots, restart folders, Python).
            pub fn name(self) -> &'static str {
                match self {
                    $(Variable::$variant => $name,)+
                }
            }
        }
    };
}

variables! {
    /// Equivalent plastic strain (plastic models).
    PlasticStrain("plastic_strain"),
    /// Temperature (thermal models), in the case's temperature unit: kelvin in SI cases.
    Temperature("temperature"),
    /// Damage, from 0 (intact) to 1 (failed: no tension, no shear).
    Damage("damage"),
    /// The number of flaws a tensile-fracture model has activated (Grady-Kipp).
    ActiveFlaws("active_flaws"),
    /// The activation strain of the next flaw, the weakest not yet active (Grady-Kipp).
    FlawStrain("flaw_strain"),
    /// `k V`: the particle's Weibull count, so that `k V eps^m` flaws are expected to be active
    /// at strain `eps` (Grady-Kipp).
    WeibullCount("weibull_count"),
}

/// The variables a scene's particles carry and their values, one row per particle, the row
/// holding the scene's variables in [`Variable::ALL`]'s order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Internal {
    /// The scene's variables, in [`Variable::ALL`]'s order.
    variables: Vec<Variable>,
    /// Number of particles.
    particles: usize,
    /// Particle-major values: particle `i`'s row is `values[i * width..(i + 1) * width]`.
    values: Vec<Real>,
}

impl Internal {
    /// `n` particles carrying `variables` (in any order, repeats allowed), particle `i`'s value
    /// of `v` starting at `initial(i, v)`.
    pub fn new(variables: &[Variable], n: usize, initial: impl Fn(usize, Variable) -> Real) -> Self {
        let variables: Vec<Variable> =
            Variable::ALL.iter().copied().filter(|v| variables.contains(v)).collect();
        let values =
            (0..n).flat_map(|i| variables.iter().map(move |&v| (i, v))).map(|(i, v)| initial(i, v)).collect();
        Self { variables, particles: n, values }
    }

    /// The variables carried, in [`Variable::ALL`]'s order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// Values per particle.
    #[inline]
    pub fn width(&self) -> usize {
        self.variables.len()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.particles
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.particles == 0
    }

    /// Where `v` sits in a row, if the scene carries it.
    #[inline]
    pub fn slot(&self, v: Variable) -> Option<usize> {
        self.variables.iter().position(|&w| w == v)
    }

    /// Particle `i`'s value of `v`, if the scene carries it.
    #[inline]
    pub fn get(&self, i: usize, v: Variable) -> Option<Real> {
        self.slot(v).map(|k| self.values[i * self.width() + k])
    }

    /// Every particle's value of `v`, if the scene carries it.
    pub fn column(&self, v: Variable) -> Option<Vec<Real>> {
        let (k, w) = (self.slot(v)?, self.width());
        Some(self.values.chunks_exact(w).map(|row| row[k]).collect())
    }

    /// Sets every particle's value of `v`, adding `v` to the rows if it is not yet carried (a
    /// restart folder's fields are put back one by one). `values` has one value a particle; a
    /// state with no variables yet takes its particle count from it.
    pub fn set_column(&mut self, v: Variable, values: &[Real]) {
        if self.variables.is_empty() {
            self.particles = values.len();
        }
        let n = self.particles;
        let k = match self.slot(v) {
            Some(k) => k,
            None => {
                let k = self.variables.iter().filter(|&&w| w < v).count();
                let w = self.width();
                let mut grown = Vec::with_capacity(n * (w + 1));
                for i in 0..n {
                    grown.extend_from_slice(&self.values[i * w..i * w + k]);
                    grown.push(0.0);
                    grown.extend_from_slice(&self.values[i * w + k..(i + 1) * w]);
                }
                self.values = grown;
                self.variables.insert(k, v);
                k
            }
        };
        let w = self.width();
        for (row, &x) in self.values.chunks_exact_mut(w).zip(values) {
            row[k] = x;
        }
    }

    /// The values, particle-major (particle `i`'s row at `i * width`).
    #[inline]
    pub fn values(&self) -> &[Real] {
        &self.values
    }

    /// The variables and the values, the latter to update.
    pub fn parts_mut(&mut self) -> (&[Variable], &mut [Real]) {
        (&self.variables, &mut self.values)
    }

    /// Reorders the rows as [`crate::particles::Particles::permute`] does.
    pub fn permute(&mut self, order: &[usize]) {
        let w = self.width();
        if w == 0 {
            return;
        }
        let n = self.particles.min(order.len());
        let head: Vec<Real> =
            order[..n].iter().flat_map(|&i| self.values[i * w..(i + 1) * w].iter().copied()).collect();
        self.values.splice(..n * w, head);
    }

    /// The rows of the particles in `slots`, as a state of their own.
    pub fn select(&self, slots: &[usize]) -> Self {
        let w = self.width();
        let values = slots.iter().flat_map(|&s| self.values[s * w..(s + 1) * w].iter().copied()).collect();
        Self { variables: self.variables.clone(), particles: slots.len(), values }
    }

    /// Makes particle `slot`'s row that of particle `k` of `from`, variable by variable (a
    /// variable `from` lacks is left as it is).
    pub fn copy_row(&mut self, slot: usize, from: &Self, k: usize) {
        let w = self.width();
        for (j, &v) in self.variables.iter().enumerate() {
            if let Some(x) = from.get(k, v) {
                self.values[slot * w + j] = x;
            }
        }
    }
}

/// One particle's row, as a model's update sees it: the value of a variable the scene does not
/// carry reads as zero, and setting it does nothing (a model reads only what it declared).
pub struct Local<'a> {
    variables: &'a [Variable],
    values: &'a mut [Real],
}

impl<'a> Local<'a> {
    /// The row `values` of a state carrying `variables`.
    #[inline]
    pub fn new(variables: &'a [Variable], values: &'a mut [Real]) -> Self {
        Self { variables, values }
    }

    /// The value of `v` (zero where not carried).
    #[inline]
    pub fn get(&self, v: Variable) -> Real {
        self.variables.iter().position(|&w| w == v).map_or(0.0, |k| self.values[k])
    }

    /// Sets the value of `v` (nothing where not carried).
    #[inline]
    pub fn set(&mut self, v: Variable, x: Real) {
        if let Some(k) = self.variables.iter().position(|&w| w == v) {
            self.values[k] = x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows keep their variables in the list's order however they were declared, and a
    /// restored column is put in its place without disturbing the others.
    #[test]
    fn rows_hold_the_declared_variables_in_order() {
        let mut s = Internal::new(&[Variable::Damage, Variable::PlasticStrain], 3, |i, v| {
            i as Real + if v == Variable::Damage { 0.5 } else { 0.0 }
        });
        assert_eq!(s.variables(), &[Variable::PlasticStrain, Variable::Damage]);
        assert_eq!(s.column(Variable::Damage), Some(vec![0.5, 1.5, 2.5]));
        assert_eq!(s.column(Variable::Temperature), None);
        s.set_column(Variable::Temperature, &[10.0, 11.0, 12.0]);
        assert_eq!(s.variables(), &[Variable::PlasticStrain, Variable::Temperature, Variable::Damage]);
        assert_eq!(s.column(Variable::PlasticStrain), Some(vec![0.0, 1.0, 2.0]));
        assert_eq!(s.column(Variable::Temperature), Some(vec![10.0, 11.0, 12.0]));
        assert_eq!(s.get(2, Variable::Damage), Some(2.5));
        s.permute(&[2, 0, 1]);
        assert_eq!(s.column(Variable::Temperature), Some(vec![12.0, 10.0, 11.0]));
        let picked = s.select(&[1]);
        assert_eq!(picked.len(), 1);
        assert_eq!(picked.column(Variable::Damage), Some(vec![0.5]));
        s.copy_row(0, &picked, 0);
        assert_eq!(s.column(Variable::PlasticStrain), Some(vec![0.0, 0.0, 1.0]));
    }

    /// A state with no variables has rows of width zero and still knows its particle count.
    #[test]
    fn no_variables_carry_nothing() {
        let mut s = Internal::new(&[], 4, |_, _| 1.0);
        assert_eq!((s.width(), s.len()), (0, 4));
        s.permute(&[3, 2, 1, 0]);
        assert!(s.parts_mut().1.is_empty());
        let mut row = [];
        let mut local = Local::new(s.variables(), &mut row);
        local.set(Variable::Damage, 1.0);
        assert_eq!(local.get(Variable::Damage), 0.0);
    }
}
