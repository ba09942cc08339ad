//! The XDMF index of a run: one temporal collection over the snapshot files.
//!
//! ParaView cannot guess how the datasets of an HDF5 snapshot (see [`crate::snapshot`]) form a
//! particle cloud; an XDMF file tells it. [`write_xdmf`] writes one small XML file, the index
//! of the run, that ParaView opens directly ("Xdmf3 Reader" / `Xdmf3ReaderS`, or the legacy
//! "XDMF Reader") as a time series, each step pointing at its `.h5` file by the name given in
//! [`XdmfEntry::file_name`], relative to the directory of the index. The heavy data stays in
//! the snapshots; the index only describes it.
//!
//! # Model
//!
//! ```text
//! Xdmf Version="3.0"
//!   Domain
//!     Grid GridType="Collection" CollectionType="Temporal"
//!       Grid GridType="Uniform"  (one per snapshot; with mirrored copies, a Collection of
//!                                  CollectionType="Spatial" holding the particles' grid and the
//!                                  copies', named `particles` and `mirrored`)
//!         Time Value=t
//!         Topology TopologyType="Polyvertex" NumberOfElements=N NodesPerElement="1"
//!         Geometry (see below)
//!         Attribute Center="Node" (one per field but the position)
//!           DataItem Format="HDF" Dimensions=shape  FILE:/particles/NAME
//! ```
//!
//! Every `DataItem` names an HDF5 dataset with exactly the dataset's shape: the XDMF3 reader
//! selects what it reads with the shape given in the XML, so a reshaped description (say
//! `N 4` for an `N x 2 x 2` dataset) could make it fail or read the wrong values.
//!
//! The topology is a set of `N` unconnected points without a connectivity array, which would
//! cost 4 bytes per particle and snapshot and carry no information. The legacy reader
//! generates one vertex cell per particle from it; the XDMF3 reader loads the `N` points and
//! their point data without vertex cells, which ParaView draws with the "Point Gaussian"
//! representation (or after the "Convert To Point Cloud" filter).
//!
//! # Geometry
//!
//! * 3D: `GeometryType="XYZ"` on `/particles/position` (`N 3`).
//! * 2D: `GeometryType="XY"` on `/particles/position` (`N 2`); both readers set `z = 0`.
//! * 1D: `GeometryType="XYZ"` on `/xdmf/position_xyz` (`N 3`), the position padded with zero
//!   `y` and `z` that [`crate::snapshot::write_snapshot`] stores in 1D snapshots. XDMF has no
//!   `X` geometry, and a `Function` item such as `JOIN($0, 0*$0, 0*$0)` does not work: `JOIN`
//!   concatenates its arguments (giving all `x`, then all zeros, rather than `x 0 0` triples),
//!   and ParaView's XDMF3 reader sizes a geometry before it evaluates a function, so it would
//!   load no points at all.
//!
//! # Attributes
//!
//! Each field but the position is a node-centred attribute whose type follows its shape:
//!
//! * `[N]` and `[N, 1]`: `Scalar` (a 1D vector such as the velocity is a scalar);
//! * `[N, 2]` and `[N, 3]`: `Vector`. The legacy reader pads 2-component vectors to three with
//!   `z = 0`; the XDMF3 reader keeps 2 components and does not make them the active vectors;
//! * `[N, 3, 3]`: `Tensor` (9 components, a full tensor, not the symmetric `Tensor6`);
//! * any other shape, such as the `[N, 2, 2]` stress of a 2D run: `Matrix`, whose components
//!   are the row-major entries (`xx xy yx yy` for a 2D tensor); both readers load it as an
//!   array of `D x D` components.
//!
//! Reals are described as `NumberType="Float" Precision="8"`, integers as
//! `NumberType="Int" Precision="4"`, matching the snapshot datasets.
//!
//! # Atomic writes
//!
//! The index is written to `.NAME.tmp` next to its destination, flushed and renamed into place,
//! so that ParaView, or a rerun that appends steps, never sees a half-written index.
//!
//! # References
//!
//! XDMF Model and Format, <https://www.xdmf.org/index.php/XDMF_Model_and_Format>.

use std::fmt::Write as _;
use std::fs;
use std::io::{self, Write as _};
use std::path::Path;

use crate::snapshot::{self, Field, FieldData, Header, PARTICLES_GROUP, POSITION_FIELD, POSITION_XYZ_PATH};

/// One step of the time series: a snapshot file and what it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct XdmfEntry {
    /// Name of the snapshot file, relative to the directory of the XDMF file.
    pub file_name: String,
    /// Simulated time of the snapshot.
    pub time: f64,
    /// Number of particles `N`.
    pub particles: usize,
    /// Spatial dimension `D`, 1, 2 or 3.
    pub dimension: usize,
    /// Every field of `/particles`: name, shape (starting with `N`) and whether it holds
    /// integers. It must include the position, of shape `[N, D]`.
    pub fields: Vec<(String, Vec<usize>, bool)>,
    /// The file of the particles' mirrored copies ([`crate::mirror`]) and their number, with
    /// the same fields: shown beside the particles, the two grids of one spatial collection.
    pub mirror: Option<(String, usize)>,
}

impl XdmfEntry {
    /// Describes the snapshot that [`snapshot::write_snapshot`] writes from `header` and
    /// `fields` into the file `file_name`.
    pub fn from_snapshot(file_name: impl Into<String>, header: &Header, fields: &[Field<'_>]) -> Self {
        XdmfEntry {
            file_name: file_name.into(),
            time: header.time,
            particles: fields.iter().find_map(|field| field.shape.first().copied()).unwrap_or(0),
            dimension: header.dimension,
            fields: fields
                .iter()
                .map(|field| {
                    let is_integer = matches!(field.data, FieldData::Integer(_));
                    (field.name.to_owned(), field.shape.clone(), is_integer)
                })
                .collect(),
            mirror: None,
        }
    }
}

/// Writes the XDMF index of `entries`, in order, atomically to `path`.
///
/// Fails with [`io::ErrorKind::InvalidInput`] when an entry cannot be described: a dimension
/// other than 1, 2 or 3, a non-finite time, no `position` field of shape `[N, D]`, a field
/// whose shape does not start with `N`, or a file or field name that XDMF cannot carry (a file
/// name must be non-empty, without `:`, control characters or surrounding spaces).
pub fn write_xdmf(path: &Path, entries: &[XdmfEntry]) -> Result<(), io::Error> {
    let document = document(entries)?;
    let temporary = snapshot::temporary_path(path).ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, format!("{} does not end in a file name", path.display()))
    })?;
    let result = write_and_sync(&temporary, document.as_bytes()).and_then(|()| fs::rename(&temporary, path));
    match result {
        Ok(()) => {
            snapshot::sync_parent_directory(path);
            Ok(())
        }
        Err(error) => {
            // Best effort: the temporary file may not exist, and the original error matters more.
            let _ = fs::remove_file(&temporary);
            Err(io::Error::new(
                error.kind(),
                format!("could not write the XDMF index {}: {error}", path.display()),
            ))
        }
    }
}

fn write_and_sync(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = fs::File::create(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// How the readers should interpret a field, from its shape.
fn attribute_type(shape: &[usize]) -> &'static str {
    match shape {
        [_] | [_, 1] => "Scalar",
        [_, 2] | [_, 3] => "Vector",
        [_, 3, 3] => "Tensor",
        _ => "Matrix",
    }
}

fn document(entries: &[XdmfEntry]) -> io::Result<String> {
    let mut xml = String::new();
    xml.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    xml.push_str("<Xdmf Version=\"3.0\">\n");
    xml.push_str("  <Domain>\n");
    xml.push_str("    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for entry in entries {
        write_grid(&mut xml, entry)?;
    }
    xml.push_str("    </Grid>\n");
    xml.push_str("  </Domain>\n");
    xml.push_str("</Xdmf>\n");
    Ok(xml)
}

fn invalid(entry: &XdmfEntry, reason: impl std::fmt::Display) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("cannot describe snapshot `{}` in the XDMF index: {reason}", entry.file_name.escape_debug()),
    )
}

fn validate(entry: &XdmfEntry) -> io::Result<()> {
    let name = &entry.file_name;
    if name.is_empty() || name.contains(':') || name.chars().any(char::is_control) || name.trim() != name {
        return Err(invalid(
            entry,
            "a file name must be non-empty, without `:`, control characters or surrounding spaces",
        ));
    }
    if !(1..=3).contains(&entry.dimension) {
        return Err(invalid(entry, format_args!("the dimension is {}, not 1, 2 or 3", entry.dimension)));
    }
    if !entry.time.is_finite() {
        return Err(invalid(entry, format_args!("the time is {}", entry.time)));
    }
    for (field, shape, _) in &entry.fields {
        snapshot::validate_name(field).map_err(|reason| invalid(entry, reason))?;
        if field.chars().any(char::is_control) {
            return Err(invalid(
                entry,
                format_args!("field name `{}` contains control characters", field.escape_debug()),
            ));
        }
        if shape.first() != Some(&entry.particles) {
            return Err(invalid(
                entry,
                format_args!(
                    "field `{field}` has shape {shape:?}, which does not start with the particle \
                     count {}",
                    entry.particles
                ),
            ));
        }
    }
    let position = entry.fields.iter().find(|(field, _, _)| field == POSITION_FIELD);
    match position {
        Some((_, shape, false)) if shape[..] == [entry.particles, entry.dimension] => Ok(()),
        Some((_, shape, is_integer)) => Err(invalid(
            entry,
            format_args!(
                "field `{POSITION_FIELD}` must be reals of shape [{}, {}], not {} of shape \
                 {shape:?}",
                entry.particles,
                entry.dimension,
                if *is_integer { "integers" } else { "reals" }
            ),
        )),
        None => Err(invalid(entry, format_args!("it has no `{POSITION_FIELD}` field"))),
    }
}

fn write_grid(xml: &mut String, entry: &XdmfEntry) -> io::Result<()> {
    validate(entry)?;
    let Some((mirror, m)) = &entry.mirror else {
        write_uniform(xml, "      ", &entry.file_name, entry, Some(entry.time));
        return Ok(());
    };
    let copies = XdmfEntry {
        file_name: mirror.clone(),
        particles: *m,
        fields: (entry.fields.iter())
            .map(|(name, shape, integer)| {
                let mut shape = shape.clone();
                shape[0] = *m;
                (name.clone(), shape, *integer)
            })
            .collect(),
        mirror: None,
        ..entry.clone()
    };
    validate(&copies)?;
    let file = escape(&entry.file_name);
    let _ = writeln!(xml, "      <Grid Name=\"{file}\" GridType=\"Collection\" CollectionType=\"Spatial\">");
    let _ = writeln!(xml, "        <Time Value=\"{:?}\"/>", entry.time);
    write_uniform(xml, "        ", "particles", entry, None);
    write_uniform(xml, "        ", "mirrored", &copies, None);
    xml.push_str("      </Grid>\n");
    Ok(())
}

/// One uniform grid of `entry`'s particles named `name`, at `indent`, with its time if given.
fn write_uniform(xml: &mut String, indent: &str, name: &str, entry: &XdmfEntry, time: Option<f64>) {
    let n = entry.particles;
    let file = escape(&entry.file_name);
    // Writing into a `String` cannot fail, so the `fmt::Result`s below are always `Ok`.
    let _ = writeln!(xml, "{indent}<Grid Name=\"{}\" GridType=\"Uniform\">", escape(name));
    if let Some(time) = time {
        let _ = writeln!(xml, "{indent}  <Time Value=\"{time:?}\"/>");
    }
    let _ = writeln!(
        xml,
        "{indent}  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" \
         NodesPerElement=\"1\"/>"
    );
    let (geometry_type, geometry_shape, geometry_path) = match entry.dimension {
        1 => ("XYZ", vec![n, 3], POSITION_XYZ_PATH.to_owned()),
        2 => ("XY", vec![n, 2], format!("/{PARTICLES_GROUP}/{POSITION_FIELD}")),
        _ => ("XYZ", vec![n, 3], format!("/{PARTICLES_GROUP}/{POSITION_FIELD}")),
    };
    let inner = format!("{indent}    ");
    let _ = writeln!(xml, "{indent}  <Geometry GeometryType=\"{geometry_type}\">");
    write_data_item(xml, &inner, &file, &geometry_shape, false, &geometry_path);
    let _ = writeln!(xml, "{indent}  </Geometry>");
    for (field, shape, is_integer) in &entry.fields {
        if field == POSITION_FIELD {
            continue;
        }
        let _ = writeln!(
            xml,
            "{indent}  <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">",
            escape(field),
            attribute_type(shape)
        );
        let dataset = escape(&format!("/{PARTICLES_GROUP}/{field}"));
        write_data_item(xml, &inner, &file, shape, *is_integer, &dataset);
        let _ = writeln!(xml, "{indent}  </Attribute>");
    }
    let _ = writeln!(xml, "{indent}</Grid>");
}

/// Writes a `DataItem` pointing at `file:dataset`; both are already escaped.
fn write_data_item(
    xml: &mut String,
    indent: &str,
    file: &str,
    shape: &[usize],
    is_integer: bool,
    dataset: &str,
) {
    let dimensions = shape.iter().map(usize::to_string).collect::<Vec<_>>().join(" ");
    let (number_type, precision) = if is_integer { ("Int", 4) } else { ("Float", 8) };
    let _ = writeln!(
        xml,
        "{indent}<DataItem Dimensions=\"{dimensions}\" NumberType=\"{number_type}\" \
         Precision=\"{precision}\" Format=\"HDF\">{file}:{dataset}</DataItem>"
    );
}

/// Escapes the characters that XML does not allow as such in text and attribute values.
fn escape(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for character in text.chars() {
        match character {
            '&' => escaped.push_str("&amp;"),
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '"' => escaped.push_str("&quot;"),
            '\'' => escaped.push_str("&apos;"),
            other => escaped.push(other),
        }
    }
    escaped
}
