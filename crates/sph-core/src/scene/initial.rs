//! [`Initial`]: the per-particle initial values that Python sets before the first step, in place
//! of the case's, with their checks.

use super::lattice::energy_of;
use crate::case::CaseError;
use crate::eos::Eos;
use crate::particles::Particles;
use crate::strength::Tensor;
use crate::types::{Real, Vector};

/// Per-particle initial values that replace what the case gives (Python's setters before the
/// first step), each a flat array in particle order, `None` where the case's own stand. The key
/// of an error is the value's name (`density`, ...).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Initial {
    /// Velocities, `N x D`.
    pub velocity: Option<Vec<Real>>,
    /// Densities, `N` (after the summation start, if the case asks for one).
    pub density: Option<Vec<Real>>,
    /// Specific internal energies, `N`.
    pub internal_energy: Option<Vec<Real>>,
    /// Pressures, `N`: each particle's internal energy follows from its equation of state at its
    /// density (used where `internal_energy` is `None`).
    pub pressure: Option<Vec<Real>>,
    /// Deviatoric stresses `S`, `N x 3 x 3`, symmetric and traceless (solid scenes only).
    pub deviatoric_stress: Option<Vec<Real>>,
}

impl Initial {
    /// Puts the values into `particles` (every one, boundary particles included) with the
    /// checks of their shapes and signs; the deviatoric stresses, checked, come back.
    pub(super) fn apply<const D: usize>(
        &self,
        particles: &mut Particles<D>,
        materials: &[Eos],
        solid: bool,
    ) -> Result<Option<Vec<Tensor>>, CaseError> {
        let n = particles.len();
        let sized = |name: &str, values: &[Real], width: usize| {
            if values.len() != n * width {
                let shape = if width == 1 { format!("({n},)") } else { format!("({n}, {width})") };
                let got = values.len();
                return Err(CaseError::at(
                    name,
                    format!("needs shape {shape}: {got} values for {n} particles"),
                ));
            }
            match values.iter().position(|v| !v.is_finite()) {
                Some(k) => Err(CaseError::at(name, format!("of particle {} is {}", k / width, values[k]))),
                None => Ok(()),
            }
        };
        if let Some(v) = &self.velocity {
            sized("velocity", v, D)?;
            for (i, v) in v.chunks_exact(D).enumerate() {
                particles.velocity[i] = Vector::<D>::from_column_slice(v);
            }
        }
        if let Some(rho) = &self.density {
            sized("density", rho, 1)?;
            if let Some(i) = rho.iter().position(|&r| r <= 0.0) {
                let message = format!("of particle {i} is {}: densities are positive", rho[i]);
                return Err(CaseError::at("density", message));
            }
            for (th, &r) in particles.thermo.iter_mut().zip(rho) {
                th.density = r;
            }
        }
        match (&self.internal_energy, &self.pressure) {
            (Some(e), _) => {
                sized("internal_energy", e, 1)?;
                if let Some(i) = e.iter().position(|&e| e < 0.0) {
                    let message = format!("of particle {i} is {}: it must be non-negative", e[i]);
                    return Err(CaseError::at("internal_energy", message));
                }
                for (th, &e) in particles.thermo.iter_mut().zip(e) {
                    th.internal_energy = e;
                }
            }
            (None, Some(p)) => {
                sized("pressure", p, 1)?;
                for (i, &p) in p.iter().enumerate() {
                    let eos = &materials[particles.material[i] as usize];
                    let th = &mut particles.thermo[i];
                    let e = energy_of(eos, th.density, p)
                        .map_err(|m| CaseError::at("pressure", format!("of particle {i}: {m}")))?;
                    if !(e >= 0.0) {
                        let message = format!(
                            "of particle {i} ({p:e}) needs a negative internal energy {e:e} at its density"
                        );
                        return Err(CaseError::at("pressure", message));
                    }
                    th.internal_energy = e;
                }
            }
            (None, None) => {}
        }
        let Some(s) = &self.deviatoric_stress else { return Ok(None) };
        if !solid {
            let message = "the scene has no material with strength to carry a stress";
            return Err(CaseError::at("deviatoric_stress", message));
        }
        sized("deviatoric_stress", s, 9)?;
        let tensors: Vec<Tensor> = s.chunks_exact(9).map(Tensor::from_row_slice).collect();
        for (i, t) in tensors.iter().enumerate() {
            // Relative to the tensor's largest component: a deviator read back from a file
            // keeps its symmetry and zero trace to rounding.
            let scale = t.abs().max().max(Real::MIN_POSITIVE);
            if (t - t.transpose()).abs().max() > 1e-12 * scale {
                return Err(CaseError::at("deviatoric_stress", format!("of particle {i} is not symmetric")));
            }
            if t.trace().abs() > 1e-12 * scale {
                let message = format!(
                    "of particle {i} has trace {:e}: a deviator is traceless (the pressure comes from density and energy)",
                    t.trace()
                );
                return Err(CaseError::at("deviatoric_stress", message));
            }
        }
        Ok(Some(tensors))
    }
}
