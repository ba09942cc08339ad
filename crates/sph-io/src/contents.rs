//! What a snapshot of a solver holds: the one definition, shared by the CLI's run loop and the
//! Python module's `Simulation.write_snapshot`, so that both write the same layout. The fields
//! and their shapes come from the field table of `sph-core` ([`sph_core::fields`]).

use sph_core::fields::{Field as Column, FieldData as Values};
use sph_core::scene::{Solver, State};

use crate::snapshot::{Field, FieldData, Header};

/// The header of a snapshot of `solver`.
pub fn header(solver: &dyn Solver) -> Header {
    Header {
        time: solver.time(),
        step: solver.steps(),
        dimension: solver.dimension(),
        formulation: solver.formulation().to_string(),
        kernel: solver.kernel().to_string(),
    }
}

/// The datasets of `fields` for `n` particles in `dimension` dimensions, each with the name and
/// shape the field table gives it.
pub fn datasets<'a>(
    n: usize,
    dimension: usize,
    fields: impl Iterator<Item = (Column, &'a Values)>,
) -> Vec<Field<'a>> {
    fields
        .map(|(column, values)| {
            let spec = column.spec();
            let mut shape = vec![n];
            shape.extend(spec.layout.shape(dimension));
            let data = match values {
                Values::Real(v) => FieldData::Real(v),
                Values::Integer(v) => FieldData::Integer(v),
            };
            Field { name: spec.name, shape, data }
        })
        .collect()
}

/// The header and fields of a snapshot of `solver`, whose `state` is `solver.state()`.
pub fn snapshot_contents<'a>(solver: &dyn Solver, state: &'a State) -> (Header, Vec<Field<'a>>) {
    (header(solver), datasets(solver.len(), state.dimension, state.fields()))
}

/// As [`snapshot_contents`], writing of the optional fields only those named in `fields` (the
/// fields of [`crate::snapshot::REQUIRED_FIELDS`] and [`crate::snapshot::ID_FIELD`] are always
/// written); `None` writes them all.
pub fn chosen_contents<'a>(
    solver: &dyn Solver,
    state: &'a State,
    fields: Option<&[String]>,
) -> (Header, Vec<Field<'a>>) {
    let keep = |c: &Column| {
        let name = c.spec().name;
        fields.is_none_or(|f| f.iter().any(|n| n == name))
            || crate::snapshot::REQUIRED_FIELDS.contains(&name)
            || name == crate::snapshot::ID_FIELD
    };
    (header(solver), datasets(solver.len(), state.dimension, state.fields().filter(|(c, _)| keep(c))))
}
