//! Smoothed initial interfaces (`[[interfaces]]`): the jump in density, pressure and velocity
//! between two evolving bodies spread over a width `w`, as SPH shock-tube set-ups commonly do
//! (a sharp jump on a lattice is a discontinuity the kernel cannot represent, and its first
//! steps ring). Each particle of the pair of bodies takes
//!
//! `q = q_A + f (q_B - q_A)`,  `f = (1 + tanh(s / w)) / 2`,
//!
//! for `q` the density, the pressure and the uniform part of the velocity, where `s` is the
//! particle's signed distance to the interface, negative in body A: the distance to the nearest
//! particle of the other body less half that body's spacing (so the two layers next to the
//! interface sit at `-dx_A/2` and `+dx_B/2`). The particle's mass follows its density on its own
//! lattice, `m = rho dx^D`, and its internal energy follows from the equation of state at the
//! blended density and pressure. Beyond `8 w` from the interface (where `tanh` is within
//! `2.3e-7` of 1) particles keep their body's state exactly.

use crate::case::Case;
use crate::eos::{energy_for_pressure, Eos, EquationOfState};
use crate::neighbours::NeighbourSearch;
use crate::particles::Particles;
use crate::types::{Real, Vector};

/// How far from the interface, in widths, a particle's state is blended.
const REACH: Real = 8.0;

/// Smooths each interface of `case` in `particles` (the active ones: interfaces join evolving
/// bodies). Does nothing where the case has no interface.
pub fn smooth<const D: usize>(case: &Case, particles: &mut Particles<D>, materials: &[Eos]) {
    for interface in &case.interfaces {
        let index = |name: &str| case.bodies.iter().position(|b| b.name == name).expect("validated");
        let (a, b) = (index(&interface.bodies[0]), index(&interface.bodies[1]));
        let w = interface.width;
        let spacing = |k: usize| case.bodies[k].spacing.unwrap_or(case.simulation.spacing);
        let state = |k: usize| {
            let body = &case.bodies[k];
            let material = case.materials.iter().position(|m| m.name == body.material).unwrap_or(0);
            let (rho, eos) = (body.density, &materials[material]);
            let p = body.pressure.unwrap_or_else(|| eos.pressure(rho, body.internal_energy.unwrap_or(0.0)));
            let v =
                body.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| Vector::<D>::from_column_slice(v));
            (rho, p, v)
        };
        let ((rho_a, p_a, v_a), (rho_b, p_b, v_b)) = (state(a), state(b));
        let reach = REACH * w + spacing(a).max(spacing(b));
        let mut search = NeighbourSearch::<D>::new(reach, 0.0).with_periodic(particles.periodic);
        search.build(&particles.position, particles.active);
        let list = search.list();
        let (bodies, x) = (&particles.body, &particles.position);
        // The distance of each particle of either body to the nearest particle of the other.
        let nearest: Vec<Option<Real>> = (0..particles.active)
            .map(|i| {
                let other = match bodies[i] as usize {
                    k if k == a => b,
                    k if k == b => a,
                    _ => return None,
                };
                (list.of(i).iter().map(|&j| j as usize))
                    .filter(|&j| bodies[j] as usize == other)
                    .map(|j| particles.periodic.map_or(x[i] - x[j], |p| p.image(x[i] - x[j])).norm())
                    .min_by(Real::total_cmp)
            })
            .collect();
        for (i, d) in nearest.into_iter().enumerate() {
            let Some(d) = d else { continue };
            let in_a = particles.body[i] as usize == a;
            let s = if in_a { -(d - 0.5 * spacing(b)) } else { d - 0.5 * spacing(a) };
            if s.abs() > REACH * w {
                continue;
            }
            let f = 0.5 * (1.0 + (s / w).tanh());
            let rho = rho_a + f * (rho_b - rho_a);
            let p = p_a + f * (p_b - p_a);
            // The uniform part of the velocity only: a body's velocity field stays its own.
            let own = if in_a { v_a } else { v_b };
            particles.velocity[i] += (v_a + (v_b - v_a) * f) - own;
            let eos = &materials[particles.material[i] as usize];
            let th = &mut particles.thermo[i];
            th.density = rho;
            if let Some(e) = energy_for_pressure(eos, rho, p) {
                th.internal_energy = e.max(0.0);
            }
            particles.mass[i] = rho * spacing(if in_a { a } else { b }).powi(D as i32);
        }
    }
}
