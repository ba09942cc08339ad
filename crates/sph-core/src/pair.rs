//! The pair loops: one iterator that computes what every pair term needs once per pair, the
//! [`PairTerm`] trait the terms implement, and the gather loop that sums them.
//!
//! A pair loop visits, for each particle `i` it writes, the neighbours `j` of the list within the
//! kernel's support and builds one [`Pair`]: `x_ij`, `v_ij = v_i - v_j`, `r`, `h_ij`, `W` and
//! `gW = grad_i W_ij`. It hands the pair to each term of the scene's term list, a tuple of types
//! fixed by the scheme, inlined into the loop; an option of the scene is an `Option` of its term,
//! which does nothing (and loads nothing) where it is off.
//!
//! A step has up to three pair loops, and a term takes part in those it implements:
//!
//! 1. [`PairTerm::rates`], at the half step (`v^{n+1/2}` and `x_ij - v_ij dt/2`, see
//!    [`crate::simulation`]): the continuity rate or the velocity gradient, the largest relative
//!    speed, pairwise energy rates;
//! 2. [`PairTerm::heating`], at the half step too, for terms whose heating needs the velocity
//!    gradients of both particles (the hourglass viscosity); run only where such a term is on;
//! 3. [`PairTerm::force`], at `x^{n+1}`: the acceleration;
//! 4. [`PairTerm::drift`], between the kick and the drift, at `x^n` with `v^{n+1/2}`: a
//!    correction to the drift velocity (XSPH); run only where such a term is on.
//!
//! Every loop is gather-style: iteration `i` writes only particle `i`'s sums, in the order of its
//! neighbour row, so 1 and N threads give bit-identical results.

use crate::boundary::symmetry::{self, INDEX_MASK, MIRROR_SHIFT};
use crate::boundary::{Mirrors, Periodic};
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::parallel;
use crate::particles::{Particles, Thermo};
use crate::types::{Matrix, Real, Vector};

/// One pair `(i, j)` as the terms see it.
#[derive(Clone, Copy, Debug)]
pub struct Pair<const D: usize> {
    /// The neighbour's index.
    pub j: usize,
    /// `x_i - x_j`, at the time of the loop.
    pub x_ij: Vector<D>,
    /// `v_i - v_j`.
    pub v_ij: Vector<D>,
    /// `|x_ij|^2`.
    pub r2: Real,
    /// `|x_ij|`.
    pub r: Real,
    /// The mean smoothing length `(h_i + h_j) / 2`.
    pub h_ij: Real,
    /// `W(r, h_ij)`, where a term of the loop reads it ([`PairTerm::KERNEL_VALUE`]; zero
    /// otherwise).
    pub w: Real,
    /// `grad_i W_ij`.
    pub g: Vector<D>,
    /// Whether the two particles interact as one continuum: false for particles of two bodies
    /// that meet through contact (see [`crate::contact`]).
    pub coupled: bool,
    /// The axes across which `j` is a mirror image ([`crate::boundary::symmetry`]; zero for
    /// `j` itself): `x_ij` and `v_ij` are the image's already, a tensor of `j` a term reads is
    /// seen through [`Pair::mirrored`].
    pub mirror: u32,
}

impl<const D: usize> Pair<D> {
    /// A tensor of particle `j` (its stress, velocity gradient, ...) as its image in this pair
    /// holds it: `M T M` across the mirrored axes, `T` itself for `j`.
    #[inline(always)]
    pub fn mirrored(&self, t: Matrix<D>) -> Matrix<D> {
        symmetry::reflect(self.mirror, t)
    }
}

/// What particle `i` brings to its pairs, read once before its neighbour row.
#[derive(Clone, Copy, Debug)]
pub struct Own<const D: usize> {
    /// The particle's index.
    pub i: usize,
    /// Its density, energy, pressure and sound speed.
    pub thermo: Thermo,
    /// Its `sigma_i C_i` ([`Input::stress`]) in the force loop of a solid (zero elsewhere), read
    /// once for its whole row.
    pub stress: Matrix<D>,
}

impl<const D: usize> Own<D> {
    /// Particle `i` as the rates and heating loops see it.
    #[inline(always)]
    fn of(input: &Input<'_, D>, i: usize) -> Self {
        Self { i, thermo: input.thermo[i], stress: Matrix::<D>::zeros() }
    }
}

/// The state a pair loop reads: the particles and the per-particle arrays of the scheme that
/// the terms of this loop need (empty where the scene has none).
#[derive(Clone, Copy, Debug)]
pub struct Input<'a, const D: usize> {
    /// Positions.
    pub x: &'a [Vector<D>],
    /// Velocities (the leapfrog's half-step velocities).
    pub v: &'a [Vector<D>],
    /// Masses.
    pub m: &'a [Real],
    /// Smoothing lengths.
    pub h: &'a [Real],
    /// Density, energy, pressure, sound speed.
    pub thermo: &'a [Thermo],
    /// Body ids.
    pub body: &'a [i32],
    /// The number of active particles (they come first; the rest are boundary particles).
    pub active: usize,
    /// The stress the momentum equation of a solid reads, `sigma_i C_i` (solid scenes).
    pub stress: &'a [Matrix<D>],
    /// The velocity gradients `L_i` of the step (solid scenes).
    pub gradient: &'a [Matrix<D>],
    /// Monaghan's artificial stress tensors `R_i` (where that term is on).
    pub artificial: &'a [Matrix<D>],
    /// Each particle's Monaghan `alpha` under the viscosity switch (empty where it is off).
    pub alpha: &'a [Real],
    /// Half the step: the rates loops place the pairs at `x_ij - v_ij half_dt`, and the force
    /// loop's hourglass term evaluates its rate there.
    pub half_dt: Real,
    /// The periodic axes, if any: `x_ij` is then the nearest image of `x_i - x_j`.
    pub periodic: Option<Periodic<D>>,
    /// The symmetry planes, if any (the list's entries with mirrored axes are images).
    pub symmetry: Option<Mirrors<D>>,
    /// The velocities at the force loop's time, `v^{n+1/2} + a^n dt/2` (the leapfrog's
    /// prediction of `v^{n+1}`), which the artificial viscosity's force reads where the scheme
    /// gives them (fluids; empty elsewhere: then [`Pair::v_ij`]).
    pub predicted: &'a [Vector<D>],
}

impl<'a, const D: usize> Input<'a, D> {
    /// Whether the pairs may be images: periodic axes or symmetry planes.
    #[inline]
    pub fn has_images(&self) -> bool {
        self.periodic.is_some() || self.symmetry.is_some()
    }

    /// The particles' own fields, with no scheme arrays.
    pub fn of(particles: &'a Particles<D>, half_dt: Real) -> Self {
        Self {
            x: &particles.position,
            v: &particles.velocity,
            m: &particles.mass,
            h: &particles.smoothing_length,
            thermo: &particles.thermo,
            body: &particles.body,
            active: particles.active,
            stress: &[],
            gradient: &[],
            artificial: &[],
            alpha: &particles.viscosity_alpha,
            half_dt,
            periodic: particles.periodic,
            symmetry: particles.symmetry,
            predicted: &[],
        }
    }
}

/// The sums of the first pair loop for one particle; each term adds to the fields it owns, and
/// a field no term writes costs nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates<const D: usize> {
    /// `d rho_i / dt` of a fluid.
    pub density_rate: Real,
    /// `-rho_i L_i`, the unnormalised velocity gradient of a solid.
    pub gradient: Matrix<D>,
    /// `-rho_i B_i`, the unnormalised correction matrix of Bonet and Lok.
    pub correction: Matrix<D>,
    /// The largest `|v_ij|^2` within the support.
    pub max_speed2: Real,
    /// Pairwise energy rates `de_i/dt`.
    pub energy: Real,
    /// The compatible energy equation's work per unit pressure, `sum_j m_j a_ij v_ij . gW`
    /// ([`crate::terms::CompatibleWork`]).
    pub pressure_work: Real,
}

impl<const D: usize> Default for Rates<D> {
    fn default() -> Self {
        Self {
            density_rate: 0.0,
            gradient: Matrix::<D>::zeros(),
            correction: Matrix::<D>::zeros(),
            max_speed2: 0.0,
            energy: 0.0,
            pressure_work: 0.0,
        }
    }
}

/// A term of the SPH equations that sums over pairs. A term implements the loops it takes part
/// in; the others do nothing and compile to nothing. Tuples of terms are terms, applied in
/// order, which is how a scene's term list is built.
pub trait PairTerm<const D: usize>: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Whether the term reads the kernel's value [`Pair::w`]; the loops evaluate it only for a
    /// list with such a term (the others read only the gradient).
    const KERNEL_VALUE: bool = false;

    /// Adds the pair's part of `i`'s first-loop sums.
    #[inline(always)]
    fn rates<K: Kernel>(&self, _input: &Input<'_, D>, _own: &Own<D>, _pair: &Pair<D>, _sum: &mut Rates<D>) {}

    /// Adds the pair's part of `i`'s heating rate `de_i/dt` (the heating loop).
    #[inline(always)]
    fn heating<K: Kernel>(&self, _input: &Input<'_, D>, _own: &Own<D>, _pair: &Pair<D>, _sum: &mut Real) {}

    /// Adds the pair's part of `i`'s acceleration.
    #[inline(always)]
    fn force<K: Kernel>(&self, _input: &Input<'_, D>, _own: &Own<D>, _pair: &Pair<D>, _sum: &mut Vector<D>) {}

    /// Adds the pair's part of `i`'s drift velocity correction (the drift loop, see
    /// [`crate::terms::xsph`]).
    #[inline(always)]
    fn drift<K: Kernel>(&self, _input: &Input<'_, D>, _own: &Own<D>, _pair: &Pair<D>, _sum: &mut Vector<D>) {}

    /// The term's own signal speed for the stable step, per unit sound speed (zero by default).
    #[inline(always)]
    fn signal_factor(&self) -> Real {
        0.0
    }

    /// Whether this term, as set, reads [`Pair::w`] (a list asks it once per loop, not per pair).
    #[inline(always)]
    fn kernel_value(&self) -> bool {
        Self::KERNEL_VALUE
    }

    /// Whether the term does anything as set (false for an option that is off, and for a list of
    /// such): the schemes build their bare loops where no option is on.
    #[inline(always)]
    fn is_on(&self) -> bool {
        true
    }
}

/// The empty term list.
impl<const D: usize> PairTerm<D> for () {}

/// An option of the scene: the term where it is on, nothing where it is off. A scheme's loops are
/// compiled twice, bare (no option on: the paper's scenes) and with every option as one of these
/// (a branch per pair on a value fixed for the run), instead of once per setting of the options,
/// each of which used to double the compiled schemes (docs/performance.md, "Options at run
/// time").
impl<const D: usize, T: PairTerm<D>> PairTerm<D> for Option<T> {
    const KERNEL_VALUE: bool = T::KERNEL_VALUE;
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        if let Some(t) = self {
            t.rates::<K>(input, own, pair, sum);
        }
    }
    #[inline(always)]
    fn heating<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Real) {
        if let Some(t) = self {
            t.heating::<K>(input, own, pair, sum);
        }
    }
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if let Some(t) = self {
            t.force::<K>(input, own, pair, sum);
        }
    }
    #[inline(always)]
    fn drift<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if let Some(t) = self {
            t.drift::<K>(input, own, pair, sum);
        }
    }
    #[inline(always)]
    fn signal_factor(&self) -> Real {
        self.as_ref().map_or(0.0, |t| t.signal_factor())
    }
    #[inline(always)]
    fn kernel_value(&self) -> bool {
        self.as_ref().is_some_and(|t| t.kernel_value())
    }
    #[inline(always)]
    fn is_on(&self) -> bool {
        self.as_ref().is_some_and(|t| t.is_on())
    }
}

macro_rules! tuple_terms {
    ($($t:ident . $n:tt),+) => {
        impl<const D: usize, $($t: PairTerm<D>),+> PairTerm<D> for ($($t,)+) {
            const KERNEL_VALUE: bool = false $(|| $t::KERNEL_VALUE)+;
            #[inline(always)]
            fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
                $(self.$n.rates::<K>(input, own, pair, sum);)+
            }
            #[inline(always)]
            fn heating<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Real) {
                $(self.$n.heating::<K>(input, own, pair, sum);)+
            }
            #[inline(always)]
            fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
                $(self.$n.force::<K>(input, own, pair, sum);)+
            }
            #[inline(always)]
            fn drift<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
                $(self.$n.drift::<K>(input, own, pair, sum);)+
            }
            #[inline(always)]
            fn signal_factor(&self) -> Real {
                0.0 $(+ self.$n.signal_factor())+
            }
            #[inline(always)]
            fn kernel_value(&self) -> bool {
                false $(|| self.$n.kernel_value())+
            }
            #[inline(always)]
            fn is_on(&self) -> bool {
                false $(|| self.$n.is_on())+
            }
        }
    };
}

tuple_terms!(A.0);
tuple_terms!(A.0, B.1);
tuple_terms!(A.0, B.1, C.2);
tuple_terms!(A.0, B.1, C.2, E.3);
tuple_terms!(A.0, B.1, C.2, E.3, F.4);
tuple_terms!(A.0, B.1, C.2, E.3, F.4, G.5);
tuple_terms!(A.0, B.1, C.2, E.3, F.4, G.5, H.6);
tuple_terms!(A.0, B.1, C.2, E.3, F.4, G.5, H.6, I.7);

/// Which pairs interact as one continuum: every pair, or every pair but those of two bodies in
/// contact. Chosen per scheme, so a fluid's loops never look at body ids. It is asked per pair
/// with both particles' indices, so that a coupling may also read the particles' state (for
/// example a crack: a pair of failed particles that no longer hold together).
pub trait Coupling: Sync {
    /// Whether particles `i` (of body `body_i`, read once per row) and `j` interact as one
    /// continuum (`body`: the body ids).
    fn coupled(&self, i: usize, body_i: i32, body: &[i32], j: usize) -> bool;
}

/// A coupling by reference couples as the coupling does (a scheme lends its contact pairs).
impl<C: Coupling + ?Sized> Coupling for &C {
    #[inline(always)]
    fn coupled(&self, i: usize, body_i: i32, body: &[i32], j: usize) -> bool {
        (**self).coupled(i, body_i, body, j)
    }
}

/// Every pair is coupled (fluid scenes).
#[derive(Clone, Copy, Debug, Default)]
pub struct Continuum;

impl Coupling for Continuum {
    #[inline(always)]
    fn coupled(&self, _i: usize, _body_i: i32, _body: &[i32], _j: usize) -> bool {
        true
    }
}

/// Calls `f` with each pair of `i` in `row` that lies within the kernel's support. With
/// `HALF_STEP` the pairs are placed at the half step, `x_ij - v_ij half_dt`; with `value` the
/// kernel's value is evaluated too (only a list with a term that reads it asks for it). With
/// `IMAGES` the entries may be mirror images and `x_ij` is the nearest periodic image; without,
/// the loop has no boundary work at all (each loop below is compiled both ways and picks one per
/// call from [`Input::has_images`]: per entry, the decoding and the two boundary branches were
/// 6% of a bilinear block's instructions, docs/performance.md).
#[inline(always)]
pub fn for_each_pair<const D: usize, K: Kernel, C: Coupling, const HALF_STEP: bool, const IMAGES: bool>(
    input: &Input<'_, D>,
    coupling: &C,
    i: usize,
    row: &[u32],
    value: bool,
    mut f: impl FnMut(&Pair<D>),
) {
    let (x, v, h) = (input.x, input.v, input.h);
    let (xi, vi, hi, body_i) = (x[i], v[i], h[i], input.body[i]);
    for &entry in row {
        let (j, mirror, vj, d) = if IMAGES {
            let (j, mirror) = ((entry & INDEX_MASK) as usize, entry >> MIRROR_SHIFT);
            // A mirror image across symmetry planes: `j`'s position and velocity reflected.
            let (xj, vj) = match (&input.symmetry, mirror) {
                (Some(m), 1..) => {
                    (m.reflect_point(mirror, &xi, x[j]), symmetry::reflect_vector(mirror, v[j]))
                }
                _ => (x[j], v[j]),
            };
            // The nearest image across a periodic face.
            let d = match &input.periodic {
                None => xi - xj,
                Some(box_) => box_.image(xi - xj),
            };
            (j, mirror, vj, d)
        } else {
            let j = entry as usize;
            (j, 0, v[j], xi - x[j])
        };
        let v_ij = vi - vj;
        let x_ij = if HALF_STEP { d - v_ij * input.half_dt } else { d };
        let h_ij = 0.5 * (hi + h[j]);
        let r2 = x_ij.norm_squared();
        let reach = K::SUPPORT * h_ij;
        if r2 >= reach * reach {
            continue;
        }
        let r = r2.sqrt();
        f(&Pair {
            j,
            x_ij,
            v_ij,
            r2,
            r,
            h_ij,
            w: if value { K::value::<D>(r, h_ij) } else { 0.0 },
            g: K::gradient::<D>(&x_ij, r, h_ij),
            coupled: coupling.coupled(i, body_i, input.body, j),
            mirror,
        });
    }
}

/// Calls `$run::<.., true>` where the scene has images (periodic axes or symmetry planes) and
/// `$run::<.., false>` elsewhere: the one run-time choice of a loop's boundary work.
macro_rules! with_images {
    ($input:expr, $run:ident::<$($g:ty),+>($($arg:expr),*)) => {
        if $input.has_images() {
            $run::<D, $($g),+, true>($($arg),*)
        } else {
            $run::<D, $($g),+, false>($($arg),*)
        }
    };
}

/// The first pair loop: `finish(i, sums, out_i)` for each `i` of `out` once its pairs are summed.
/// (`finish` is called once per particle, through a reference, so that the loop is compiled once
/// per term list and not once per caller.)
pub fn rates<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>, R: parallel::Rows>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: R,
    finish: &(dyn Fn(usize, Rates<D>, R::Row) + Sync),
) {
    with_images!(input, rates_in::<K, C, T, R>(input, list, coupling, terms, out, finish))
}

fn rates_in<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>, R: parallel::Rows, const IMAGES: bool>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: R,
    finish: &(dyn Fn(usize, Rates<D>, R::Row) + Sync),
) {
    let value = terms.kernel_value();
    parallel::for_each_row(out, |i, row| {
        let own = Own::of(input, i);
        let mut sum = Rates::default();
        for_each_pair::<D, K, C, true, IMAGES>(input, coupling, i, list.of(i), value, |pair| {
            terms.rates::<K>(input, &own, pair, &mut sum)
        });
        finish(i, sum, row);
    });
}

/// The heating loop: `out[i] = sum_j` of the terms' heating at the half step.
pub fn heating<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: &mut [Real],
) {
    with_images!(input, heating_in::<K, C, T>(input, list, coupling, terms, out))
}

fn heating_in<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>, const IMAGES: bool>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: &mut [Real],
) {
    let value = terms.kernel_value();
    parallel::for_each_mut(out, |i, o| {
        let own = Own::of(input, i);
        let mut sum = 0.0;
        for_each_pair::<D, K, C, true, IMAGES>(input, coupling, i, list.of(i), value, |pair| {
            terms.heating::<K>(input, &own, pair, &mut sum)
        });
        *o = sum;
    });
}

/// The force loop: `out[i] = sum_j` of the terms' accelerations at the current positions.
pub fn forces<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: &mut [Vector<D>],
) {
    with_images!(input, forces_in::<K, C, T>(input, list, coupling, terms, out))
}

fn forces_in<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>, const IMAGES: bool>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: &mut [Vector<D>],
) {
    let value = terms.kernel_value();
    parallel::for_each_mut(out, |i, o| {
        let stress = input.stress.get(i).copied().unwrap_or_else(Matrix::<D>::zeros);
        let own = Own { stress, ..Own::of(input, i) };
        let mut sum = Vector::<D>::zeros();
        for_each_pair::<D, K, C, false, IMAGES>(input, coupling, i, list.of(i), value, |pair| {
            terms.force::<K>(input, &own, pair, &mut sum)
        });
        *o = sum;
    });
}

/// The drift loop: `out[i] = sum_j` of the terms' drift velocity corrections at the current
/// positions.
pub fn drift<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: &mut [Vector<D>],
) {
    with_images!(input, drift_in::<K, C, T>(input, list, coupling, terms, out))
}

fn drift_in<const D: usize, K: Kernel, C: Coupling, T: PairTerm<D>, const IMAGES: bool>(
    input: &Input<'_, D>,
    list: &NeighbourList,
    coupling: &C,
    terms: &T,
    out: &mut [Vector<D>],
) {
    let value = terms.kernel_value();
    parallel::for_each_mut(out, |i, o| {
        let own = Own::of(input, i);
        let mut sum = Vector::<D>::zeros();
        for_each_pair::<D, K, C, false, IMAGES>(input, coupling, i, list.of(i), value, |pair| {
            terms.drift::<K>(input, &own, pair, &mut sum)
        });
        *o = sum;
    });
}
