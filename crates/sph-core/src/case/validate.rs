//! The checks of a case that serde cannot make: ranges, the scenes an option applies to,
//! references between tables, overlaps. Each model checks its own parameters
//! ([`crate::parameters::Check`]); these name the whole key of what they find.

use super::*;
use crate::parameters::{finite, Check, ParameterError};

impl Case {
    /// Checks what serde cannot: ranges, references between sections, overlaps.
    pub fn validate(&self) -> Result<(), CaseError> {
        self.validate_simulation()?;
        self.validate_viscosity()?;
        self.validate_materials()?;
        self.validate_options()?;
        self.validate_pairs()?;
        self.validate_bodies()?;
        self.validate_walls_and_artificial_stress()?;
        self.validate_domain()?;
        self.validate_output()?;
        Ok(())
    }

    /// The `[simulation]` table's own ranges.
    fn validate_simulation(&self) -> Result<(), CaseError> {
        let s = &self.simulation;
        let d = s.dimension;
        if !(1..=3).contains(&d) {
            return Err(CaseError::at("simulation.dimension", format!("must be 1, 2 or 3, not {d}")));
        }
        positive("simulation.spacing", s.spacing)?;
        positive("simulation.smoothing_length_factor", s.smoothing_length_factor)?;
        positive("simulation.end_time", s.end_time)?;
        if !(s.courant > 0.0 && s.courant <= 2.0) {
            return Err(CaseError::at("simulation.courant", format!("must be in (0, 2], not {}", s.courant)));
        }
        if !(s.energy_growth_limit >= 0.0 && s.energy_growth_limit.is_finite()) {
            return Err(CaseError::at(
                "simulation.energy_growth_limit",
                format!(
                    "must be a non-negative fraction (0 turns the guard off), not {}",
                    s.energy_growth_limit
                ),
            ));
        }
        Ok(())
    }

    /// The `[viscosity]` table.
    fn validate_viscosity(&self) -> Result<(), CaseError> {
        let v = &self.viscosity;
        for (key, value) in [
            ("viscosity.linear", v.linear),
            ("viscosity.quadratic", v.quadratic),
            ("viscosity.alpha", v.alpha),
            ("viscosity.beta", v.beta),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(CaseError::at(key, format!("must be a non-negative number, not {value}")));
            }
        }
        if v.switch != ViscositySwitchName::None {
            if v.model != ViscosityModel::Monaghan {
                return Err(CaseError::at(
                    "viscosity.switch",
                    "switches Monaghan's alpha: set viscosity.model = \"monaghan\", or the switch to \"none\"",
                ));
            }
            if !(v.alpha_min >= 0.0 && v.alpha_min <= v.alpha) {
                return Err(CaseError::at(
                    "viscosity.alpha_min",
                    format!("must be from 0 to viscosity.alpha ({}), not {}", v.alpha, v.alpha_min),
                ));
            }
            if !(v.switch_decay > 0.0 && v.switch_decay.is_finite()) {
                return Err(CaseError::at(
                    "viscosity.switch_decay",
                    format!("must be a finite number above 0, not {}", v.switch_decay),
                ));
            }
        }
        Ok(())
    }

    /// The materials: names, and each model's own check (its errors name the whole key).
    fn validate_materials(&self) -> Result<(), CaseError> {
        if self.materials.is_empty() {
            return Err(CaseError::at(
                "materials",
                "the case defines no material: add a [[materials]] table",
            ));
        }
        for (k, m) in self.materials.iter().enumerate() {
            if self.materials[..k].iter().any(|o| o.name == m.name) {
                return Err(CaseError::at(
                    format!("materials[{k}].name"),
                    format!("the name `{}` is used twice", m.name),
                ));
            }
            let key = |k: usize, part: &str, e: ParameterError| {
                CaseError::at(format!("materials[{k}].{part}.{}", e.key), e.message)
            };
            m.eos.check().map_err(|e| key(k, "eos", e))?;
            if let Some(strength) = &m.strength {
                strength.check().map_err(|e| key(k, "strength", e))?;
            }
            if let Some(damage) = &m.damage {
                damage.check().map_err(|e| key(k, "damage", e))?;
            }
            if let Some(cutoff) = m.pressure_cutoff {
                if !(cutoff.is_finite() && cutoff <= 0.0) {
                    return Err(CaseError::at(
                        format!("materials[{k}].pressure_cutoff"),
                        format!(
                            "must be a pressure <= 0 (the least pressure the material carries), not {cutoff}"
                        ),
                    ));
                }
            }
            for (part, given) in
                [("damage", m.damage.is_some()), ("pressure_cutoff", m.pressure_cutoff.is_some())]
            {
                if given && m.strength.is_none() {
                    return Err(CaseError::at(
                        format!("materials[{k}].{part}"),
                        "applies to solids only: give the material a `strength`, or remove the key",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The options of `[simulation]` and the scenes they apply to (fluids or solids).
    fn validate_options(&self) -> Result<(), CaseError> {
        let solid = self.materials.iter().any(|m| m.strength.is_some());
        self.validate_total_lagrangian(solid)?;
        if let Some(growth) = self.simulation.smoothing_length_growth {
            if !(growth >= 1.0 && growth.is_finite()) {
                return Err(CaseError::at(
                    "simulation.smoothing_length_growth",
                    format!("must be a factor of at least 1 (the initial h), not {growth}"),
                ));
            }
        }
        let pairing = self.simulation.pairing_limit;
        if !(0.0..1.0).contains(&pairing) {
            return Err(CaseError::at(
                "simulation.pairing_limit",
                format!("must be a fraction of the spacing from 0 (off) to below 1, not {pairing}"),
            ));
        }
        if let Some(skin) = self.simulation.neighbour_skin {
            if !(0.0..=2.0).contains(&skin) {
                return Err(CaseError::at(
                    "simulation.neighbour_skin",
                    format!("must be between 0 and 2 (a fraction of the kernel support), not {skin}"),
                ));
            }
        }
        if let Some(threshold) = self.simulation.reorder_threshold {
            if !(0.0..=1.0).contains(&threshold) {
                return Err(CaseError::at(
                    "simulation.reorder_threshold",
                    format!("must be a fraction from 0 (re-sort whenever out of order) to 1 (never), not {threshold}"),
                ));
            }
        }
        for (key, value) in [
            ("simulation.hourglass", self.simulation.hourglass),
            ("simulation.hourglass_stiffness", self.simulation.hourglass_stiffness),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(CaseError::at(
                    key,
                    format!("must be a finite number at least 0 (0 turns it off), not {value}"),
                ));
            }
            if !solid && value > 0.0 {
                return Err(CaseError::at(
                    key,
                    "applies to solids only: give a material a `strength`, or set it to 0",
                ));
            }
        }
        let alpha_u = self.simulation.conductivity;
        if !(alpha_u >= 0.0 && alpha_u.is_finite()) {
            return Err(CaseError::at(
                "simulation.conductivity",
                format!("must be a finite number at least 0 (0 turns it off), not {alpha_u}"),
            ));
        }
        if solid && alpha_u > 0.0 {
            return Err(CaseError::at(
                "simulation.conductivity",
                "applies to fluids only: remove it, or set it to 0",
            ));
        }
        let eps = self.simulation.xsph;
        if !(0.0..=1.0).contains(&eps) {
            return Err(CaseError::at(
                "simulation.xsph",
                format!("must be from 0 to 1 (0 turns it off; Monaghan uses 0.5), not {eps}"),
            ));
        }
        if !solid && self.simulation.gradient_correction != GradientCorrectionName::None {
            return Err(CaseError::at(
                "simulation.gradient_correction",
                "applies to solids only: give a material a `strength`, or set it to \"none\"",
            ));
        }
        if solid && self.simulation.density == DensityName::Summation {
            return Err(CaseError::at(
                "simulation.density",
                "the summation density is for fluids only: use \"continuity\"",
            ));
        }
        if solid && self.simulation.energy == EnergyName::Symmetric {
            return Err(CaseError::at(
                "simulation.energy",
                "the symmetric energy equation is for fluids only: use \"formulation\"",
            ));
        }
        if solid && self.simulation.energy == EnergyName::Compatible {
            return Err(CaseError::at(
                "simulation.energy",
                "the compatible energy equation is for fluids only: use \"formulation\"",
            ));
        }
        if !solid && !self.contact.is_empty() {
            // The gas pair loops couple every pair as one continuum; contact would be ignored.
            return Err(CaseError::at(
                "contact",
                "contact between bodies applies to solids only: give a material a `strength`, or \
                 remove the [[contact]] tables",
            ));
        }
        Ok(())
    }

    /// The `[[contact]]` and `[[interfaces]]` tables: two different bodies that exist.
    fn validate_pairs(&self) -> Result<(), CaseError> {
        for (k, c) in self.contact.iter().enumerate() {
            for name in &c.bodies {
                if !self.bodies.iter().any(|b| &b.name == name) {
                    return Err(CaseError::at(
                        format!("contact[{k}].bodies"),
                        format!("no body is named `{name}`"),
                    ));
                }
            }
            if c.bodies[0] == c.bodies[1] {
                return Err(CaseError::at(
                    format!("contact[{k}].bodies"),
                    "a body cannot be in contact with itself",
                ));
            }
        }
        for (k, c) in self.interfaces.iter().enumerate() {
            for name in &c.bodies {
                match self.bodies.iter().find(|b| &b.name == name) {
                    None => {
                        return Err(CaseError::at(
                            format!("interfaces[{k}].bodies"),
                            format!("no body is named `{name}`"),
                        ))
                    }
                    Some(b) if b.boundary => {
                        return Err(CaseError::at(
                            format!("interfaces[{k}].bodies"),
                            format!("`{name}` is a boundary body: an interface joins two evolving bodies"),
                        ))
                    }
                    Some(_) => {}
                }
            }
            if c.bodies[0] == c.bodies[1] {
                return Err(CaseError::at(format!("interfaces[{k}].bodies"), "give two different bodies"));
            }
            // The blend reaches 8 w from the interface through a neighbour search of that
            // radius: a few spacings keep it cheap.
            let spacing = |name: &str| {
                let b = self.bodies.iter().find(|b| b.name == name).expect("checked above");
                b.spacing.unwrap_or(self.simulation.spacing)
            };
            let widest = MAX_INTERFACE_WIDTH * spacing(&c.bodies[0]).max(spacing(&c.bodies[1]));
            if !(c.width > 0.0 && c.width <= widest) {
                return Err(CaseError::at(
                    format!("interfaces[{k}].width"),
                    format!(
                        "must be above 0 and at most {MAX_INTERFACE_WIDTH} particle spacings ({widest:e}), not {}",
                        c.width
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The bodies: material, state, shape, velocity field, and no overlap.
    fn validate_bodies(&self) -> Result<(), CaseError> {
        let d = self.simulation.dimension;
        for (k, b) in self.bodies.iter().enumerate() {
            let key = |field: &str| format!("bodies[{k}].{field}");
            if !self.materials.iter().any(|m| m.name == b.material) {
                let names: Vec<&str> = self.materials.iter().map(|m| m.name.as_str()).collect();
                return Err(CaseError::at(
                    key("material"),
                    format!("no material is named `{}` (defined: {})", b.material, names.join(", ")),
                ));
            }
            positive(&key("density"), b.density)?;
            if let Some(dx) = b.spacing {
                positive(&key("spacing"), dx)?;
            }
            match (b.pressure, b.internal_energy) {
                (Some(_), Some(_)) => {
                    return Err(CaseError::at(
                        key("pressure"),
                        "give either `pressure` or `internal_energy`, not both",
                    ))
                }
                (Some(p), None) if !(p.is_finite()) => {
                    return Err(CaseError::at(key("pressure"), "must be a number"))
                }
                (None, Some(e)) if !(e >= 0.0 && e.is_finite()) => {
                    return Err(CaseError::at(
                        key("internal_energy"),
                        format!("must be non-negative, not {e}"),
                    ))
                }
                _ => {}
            }
            if let Some(vel) = &b.velocity {
                if vel.len() != d {
                    return Err(CaseError::at(
                        key("velocity"),
                        format!("has {} components but the case is {d}-dimensional", vel.len()),
                    ));
                }
                if !finite(vel) {
                    return Err(CaseError::at(key("velocity"), "must hold finite numbers"));
                }
            }
            b.shape.check(d).map_err(|e| CaseError::at(key(e.key), e.message))?;
            validate_velocity_field(k, b, d)?;
            // Bodies from files or arrays are not checked here: their extent is not in the case.
            let Some((min, max)) = b.shape.bounds() else { continue };
            for (l, other) in self.bodies[..k].iter().enumerate() {
                let Some((omin, omax)) = other.shape.bounds() else { continue };
                let overlap = (0..d).all(|a| min[a] < omax[a] && omin[a] < max[a]);
                if overlap {
                    return Err(CaseError::at(
                        key("shape"),
                        format!(
                            "body `{}` overlaps body `{}` (bodies[{l}]): move one of them",
                            b.name, other.name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The `[[walls]]` and `[artificial_stress]` tables.
    fn validate_walls_and_artificial_stress(&self) -> Result<(), CaseError> {
        let d = self.simulation.dimension;
        let solid = self.materials.iter().any(|m| m.strength.is_some());
        for (k, w) in self.walls.iter().enumerate() {
            if w.point.len() != d || w.normal.len() != d {
                return Err(CaseError::at(
                    format!("walls[{k}]"),
                    format!("`point` and `normal` need {d} components each"),
                ));
            }
            if !finite(&w.point) {
                return Err(CaseError::at(format!("walls[{k}].point"), "must hold finite numbers"));
            }
            let norm2 = w.normal.iter().map(|a| a * a).sum::<Real>();
            if !(norm2 > 0.0 && norm2.is_finite()) {
                return Err(CaseError::at(
                    format!("walls[{k}].normal"),
                    "must be a non-zero vector of finite numbers",
                ));
            }
        }
        if let Some(a) = &self.artificial_stress {
            if !solid {
                return Err(CaseError::at(
                    "artificial_stress",
                    "applies to solids only: give a material a `strength`, or remove the section",
                ));
            }
            if !(a.epsilon >= 0.0 && a.epsilon.is_finite()) {
                return Err(CaseError::at(
                    "artificial_stress.epsilon",
                    format!("must be a non-negative number, not {}", a.epsilon),
                ));
            }
            if !(1..=16).contains(&a.exponent) {
                return Err(CaseError::at(
                    "artificial_stress.exponent",
                    format!("must be an integer from 1 to 16, not {}", a.exponent),
                ));
            }
        }
        Ok(())
    }

    /// The `[output]` table.
    fn validate_output(&self) -> Result<(), CaseError> {
        let s = &self.simulation;
        for (k, &t) in self.output.times.iter().enumerate() {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(CaseError::at(
                    format!("output.times[{k}]"),
                    format!("must be a non-negative time, not {t}"),
                ));
            }
        }
        if let Some(dt) = self.output.interval {
            positive("output.interval", dt)?;
            let count = s.end_time / dt;
            if count > MAX_OUTPUT_TIMES as Real {
                return Err(CaseError::at(
                    "output.interval",
                    format!(
                        "would write {count:.1e} snapshots before end_time; at most {MAX_OUTPUT_TIMES} \
                         are allowed: use a longer interval"
                    ),
                ));
            }
        }
        if let Some(fields) = &self.output.fields {
            for (k, name) in fields.iter().enumerate() {
                let known = crate::fields::Field::named(name).is_some_and(|f| f.spec().snapshot);
                if !known {
                    let names: Vec<&str> = crate::fields::Field::snapshot().map(|f| f.spec().name).collect();
                    return Err(CaseError::at(
                        format!("output.fields[{k}]"),
                        format!("`{name}` is not a snapshot field: one of {}", names.join(", ")),
                    ));
                }
            }
        }
        if let Some(dt) = self.output.restart_interval {
            positive("output.restart_interval", dt)?;
            if self.output.restart != RestartPolicy::EveryOutput {
                return Err(CaseError::at(
                    "output.restart_interval",
                    "thins `restart = \"every-output\"`: remove it or that `restart`",
                ));
            }
        }
        if self.output.mirror {
            let planes = &self.domain.symmetry;
            if planes.is_empty() {
                return Err(CaseError::at(
                    "output.mirror",
                    "mirrors across symmetry planes: this case has none (`[domain] symmetry`); remove it",
                ));
            }
            if planes.iter().enumerate().any(|(k, p)| planes[..k].iter().any(|q| q.axis == p.axis)) {
                return Err(CaseError::at(
                    "output.mirror",
                    "two planes normal to one axis would mirror the bodies without end: keep one plane an axis, or remove `mirror`",
                ));
            }
        }
        if self.output.times.len() > MAX_OUTPUT_TIMES {
            return Err(CaseError::at(
                "output.times",
                format!("lists {} times; at most {MAX_OUTPUT_TIMES} are allowed", self.output.times.len()),
            ));
        }
        Ok(())
    }
}

impl Case {
    /// The checks of `simulation.formulation = "total-lagrangian"` (and of its own key).
    fn validate_total_lagrangian(&self, solid: bool) -> Result<(), CaseError> {
        let s = &self.simulation;
        if let Some(limit) = s.rereference_strain {
            if !(limit > 0.0) {
                return Err(CaseError::at(
                    "simulation.rereference_strain",
                    format!("must be a Green strain above 0 (inf: never re-reference), not {limit}"),
                ));
            }
        }
        if s.formulation != FormulationName::TotalLagrangian {
            return Ok(());
        }
        let key = "simulation.formulation";
        let fluid = self.bodies.iter().find(|b| {
            self.materials.iter().find(|m| m.name == b.material).is_some_and(|m| m.strength.is_none())
        });
        if !solid || fluid.is_some() {
            let which = fluid.map_or(String::new(), |b| format!(" (body `{}` is a fluid)", b.name));
            return Err(CaseError::at(
                key,
                format!(
                    "\"total-lagrangian\" is for solids: every body's material needs a `strength`{which}"
                ),
            ));
        }
        if s.smoothing_length != SmoothingLengthName::Constant {
            return Err(CaseError::at(
                "simulation.smoothing_length",
                "the total-Lagrangian kernel lives on the reference configuration: use \"constant\"",
            ));
        }
        if self.artificial_stress.is_some() {
            return Err(CaseError::at(
                "artificial_stress",
                "a total-Lagrangian kernel has no tensile instability to correct: remove [artificial_stress]",
            ));
        }
        if s.hourglass > 0.0 {
            return Err(CaseError::at(
                "simulation.hourglass",
                "the hourglass viscosity is a term of the Eulerian-kernel velocity gradient: with \
                 \"total-lagrangian\" use simulation.hourglass_stiffness, or set it to 0",
            ));
        }
        Ok(())
    }
}

/// The checks of a body's `angular_velocity`, `velocity_gradient`, `radial_velocity`, `jitter`
/// and `seed`.
fn validate_velocity_field(k: usize, b: &BodySection, d: usize) -> Result<(), CaseError> {
    let key = |field: &str| format!("bodies[{k}].{field}");
    if let Some(w) = b.angular_velocity {
        if d != 2 {
            return Err(CaseError::at(
                key("angular_velocity"),
                format!("is a scalar rate for 2D cases; in {d}D use `velocity_gradient`"),
            ));
        }
        if !w.is_finite() {
            return Err(CaseError::at(key("angular_velocity"), "must be a number"));
        }
    }
    if let Some(g) = &b.velocity_gradient {
        if g.len() != d || g.iter().any(|row| row.len() != d) {
            return Err(CaseError::at(
                key("velocity_gradient"),
                format!("needs {d} rows of {d} components (the case is {d}-dimensional)"),
            ));
        }
        if g.iter().flatten().any(|v| !v.is_finite()) {
            return Err(CaseError::at(key("velocity_gradient"), "must hold numbers"));
        }
    }
    if let Some(r) = &b.radial_velocity {
        if !r.speed.is_finite() {
            return Err(CaseError::at(key("radial_velocity.speed"), "must be a number"));
        }
        if r.centre.len() != d || r.centre.iter().any(|c| !c.is_finite()) {
            return Err(CaseError::at(
                key("radial_velocity.centre"),
                format!("needs {d} numbers (the case is {d}-dimensional)"),
            ));
        }
    }
    if let Some(j) = b.jitter {
        if !(0.0..0.5).contains(&j) {
            return Err(CaseError::at(
                key("jitter"),
                format!("must be in [0, 0.5) (a fraction of the spacing), not {j}"),
            ));
        }
    }
    if b.jitter.is_some() && b.shape.is_list() {
        return Err(CaseError::at(key("jitter"), "moves lattice sites: a body of listed particles has none"));
    }
    if b.seed.is_some() && b.jitter.is_none() {
        return Err(CaseError::at(key("seed"), "seeds the jitter: set `jitter` too, or remove `seed`"));
    }
    Ok(())
}

/// [`crate::parameters::positive`] for a key known only at run time (`bodies[3].density`).
fn positive(key: &str, value: Real) -> Result<(), CaseError> {
    crate::parameters::positive("", value).map_err(|e| CaseError::at(key, e.message))
}
