//! What a snapshot of a solver holds: the one definition, shared by the CLI's run loop and the
//! Python module's `Simulation.write_snapshot`, so that both write the same layout.

use sph_core::scene::{Solver, State};

use crate::snapshot::{Field, FieldData, Header};

/// The header and fields of a snapshot of `solver`, whose `state` is `solver.state()`.
pub fn snapshot_contents<'a>(solver: &dyn Solver, state: &'a State) -> (Header, Vec<Field<'a>>) {
    let (n, d) = (solver.len(), state.dimension);
    let header = Header {
        time: solver.time(),
        step: solver.steps(),
        dimension: d,
        formulation: solver.formulation().to_string(),
        kernel: solver.kernel().to_string(),
    };
    let s = state;
    let mut fields = vec![
        Field { name: "position", shape: vec![n, d], data: FieldData::Real(&s.position) },
        Field { name: "velocity", shape: vec![n, d], data: FieldData::Real(&s.velocity) },
        Field { name: "density", shape: vec![n], data: FieldData::Real(&s.density) },
        Field { name: "pressure", shape: vec![n], data: FieldData::Real(&s.pressure) },
        Field { name: "internal_energy", shape: vec![n], data: FieldData::Real(&s.internal_energy) },
        Field { name: "mass", shape: vec![n], data: FieldData::Real(&s.mass) },
        Field { name: "smoothing_length", shape: vec![n], data: FieldData::Real(&s.smoothing_length) },
        Field { name: "body", shape: vec![n], data: FieldData::Integer(&s.body) },
    ];
    if let Some(stress) = &s.stress {
        fields.push(Field { name: "stress", shape: vec![n, d, d], data: FieldData::Real(stress) });
    }
    if let Some(v) = &s.von_mises {
        fields.push(Field { name: "von_mises", shape: vec![n], data: FieldData::Real(v) });
    }
    if let Some(e) = &s.plastic_strain {
        fields.push(Field { name: "plastic_strain", shape: vec![n], data: FieldData::Real(e) });
    }
    (header, fields)
}
