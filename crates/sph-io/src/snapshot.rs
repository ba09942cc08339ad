//! Writing and reading one snapshot file (HDF5).
//!
//! # Layout
//!
//! The layout is a contract that ParaView (through the XDMF index written by
//! [`crate::xdmf`]), h5py users and the tests rely on:
//!
//! ```text
//! /                      root group, with the attributes
//!   time         f64     simulated time of the snapshot
//!   step         u64     step number
//!   dimension    u64     spatial dimension D (1, 2 or 3)
//!   formulation  string  name of the SPH formulation
//!   kernel       string  name of the smoothing kernel
//! /particles/            one dataset per field, named after the field
//!   density, pressure, mass, ...   f64 [N]         scalars
//!   position, velocity             f64 [N, D]      vectors
//!   stress                         f64 [N, D, D]   tensors
//!   body                           i32 [N]         body index
//! /xdmf/position_xyz     f64 [N, 3]  only when D = 1 (see below)
//! ```
//!
//! Every field is stored in C (row-major) order with the shape it was given, so
//! `h5py.File(path)["particles/stress"][i]` is the `D x D` stress of particle `i`. The set of
//! fields is open: [`write_snapshot`] writes whatever it is given and [`read_snapshot`] returns
//! every dataset of `/particles`, in alphabetical order.
//!
//! The string attributes are scalar variable-length UTF-8 strings, which h5py returns as `str`.
//!
//! `/xdmf/position_xyz` exists for one-dimensional snapshots only: it is the position padded
//! with zero `y` and `z` columns. XDMF geometries are `XY` or `XYZ` arrays, and ParaView's XDMF3
//! reader does not evaluate XDMF `Function` items when it builds a geometry, so a 1D geometry
//! needs a stored `N x 3` array (see [`crate::xdmf`]). It costs 24 bytes per particle, and only
//! in 1D. [`read_snapshot`] ignores it.
//!
//! # Atomic writes
//!
//! [`write_snapshot`] writes to a temporary file in the destination directory (`.NAME.tmp` for
//! `NAME`), flushes it to disk and renames it over the destination. A run that is interrupted
//! (killed, out of disk space, power cut) therefore leaves either the previous file or the
//! complete new one, never a truncated snapshot that ParaView or a restart would choke on. On
//! failure the temporary file is removed.
//!
//! # Compression
//!
//! With `compress`, every dataset is chunked and filtered by byte shuffling followed by gzip
//! (deflate level 4). Both filters are built into every HDF5 library, so h5py and ParaView read
//! the compressed files without plugins.

use std::collections::HashSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use hdf5::types::{FloatSize, IntSize, TypeDescriptor, VarLenUnicode};
use hdf5::{Dataset, File, Group};

/// Name of the group, under the root, that holds one dataset per field.
pub const PARTICLES_GROUP: &str = "particles";

/// Absolute HDF5 path of the zero-padded `N x 3` position written for 1D snapshots only.
pub const POSITION_XYZ_PATH: &str = "/xdmf/position_xyz";

/// Name of the position field: reals of shape `[N, D]`, padded into [`POSITION_XYZ_PATH`] in 1D.
pub const POSITION_FIELD: &str = "position";

/// Group and dataset names making up [`POSITION_XYZ_PATH`].
const XDMF_GROUP: &str = "xdmf";
const POSITION_XYZ_NAME: &str = "position_xyz";

/// Deflate (gzip) level used when compression is on.
const DEFLATE_LEVEL: u8 = 4;

/// The values of one field, flat in row-major (C) order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldData<'a> {
    /// Floating-point values, stored as `f64`.
    Real(&'a [f64]),
    /// Integer values (for example a body index), stored as `i32`.
    Integer(&'a [i32]),
}

impl FieldData<'_> {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            FieldData::Real(values) => values.len(),
            FieldData::Integer(values) => values.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One named field to write: `/particles/NAME`, with the given shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Field<'a> {
    /// Dataset name under `/particles`; neither empty, nor `.` or `..`, nor containing `/`.
    pub name: &'a str,
    /// Shape, first the particle count: `[N]`, `[N, D]` or `[N, D, D]`.
    pub shape: Vec<usize>,
    /// Values, as many as the product of `shape`.
    pub data: FieldData<'a>,
}

/// The values of a field read back from a file.
#[derive(Clone, Debug, PartialEq)]
pub enum OwnedData {
    /// Floating-point values.
    Real(Vec<f64>),
    /// Integer values.
    Integer(Vec<i32>),
}

/// A field read back from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedField {
    /// Dataset name under `/particles`.
    pub name: String,
    /// Shape of the dataset.
    pub shape: Vec<usize>,
    /// Values, flat in row-major (C) order.
    pub data: OwnedData,
}

impl OwnedField {
    /// Borrows this field in the form [`write_snapshot`] takes.
    pub fn as_field(&self) -> Field<'_> {
        Field {
            name: &self.name,
            shape: self.shape.clone(),
            data: match &self.data {
                OwnedData::Real(values) => FieldData::Real(values),
                OwnedData::Integer(values) => FieldData::Integer(values),
            },
        }
    }
}

/// The root attributes of a snapshot.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Simulated time.
    pub time: f64,
    /// Step number.
    pub step: u64,
    /// Spatial dimension, 1, 2 or 3.
    pub dimension: usize,
    /// Name of the SPH formulation.
    pub formulation: String,
    /// Name of the smoothing kernel.
    pub kernel: String,
}

/// Why a snapshot could not be written or read.
///
/// Each message names the file and what failed, and includes the underlying HDF5 or I/O error,
/// so that printing it with `{}` tells the whole story; for that reason the underlying error is
/// kept in a field rather than reported again by [`std::error::Error::source`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SnapshotError {
    /// A field has a different number of values than its shape calls for.
    #[error(
        "cannot write snapshot {}: field `{field}` has {len} values but its shape {shape:?} \
         needs {expected}",
        .path.display()
    )]
    LengthMismatch {
        /// Destination file.
        path: PathBuf,
        /// Name of the field.
        field: String,
        /// Shape the field was given.
        shape: Vec<usize>,
        /// Number of values it has.
        len: usize,
        /// Number of values its shape needs.
        expected: usize,
    },
    /// The header or a field does not fit the layout (bad name, shape or dimension).
    #[error("cannot write snapshot {}: {reason}", .path.display())]
    InvalidInput {
        /// Destination file.
        path: PathBuf,
        /// What is wrong, in words.
        reason: String,
    },
    /// The HDF5 library reported an error.
    #[error("HDF5 failed while {action} {}: {error}", .path.display())]
    Hdf5 {
        /// File being written or read.
        path: PathBuf,
        /// What was being done, e.g. "writing dataset `particles/density` of".
        action: String,
        /// The error reported by HDF5.
        error: hdf5::Error,
    },
    /// A file-system operation failed.
    #[error("could not {action} {}: {error}", .path.display())]
    Io {
        /// File concerned.
        path: PathBuf,
        /// What was being done, e.g. "rename the temporary file into".
        action: String,
        /// The error reported by the operating system.
        error: io::Error,
    },
    /// The file is HDF5 but does not follow the snapshot layout.
    #[error("{} is not a valid snapshot: {reason}", .path.display())]
    Format {
        /// File being read.
        path: PathBuf,
        /// What is missing or wrong, in words.
        reason: String,
    },
}

/// Writes one snapshot atomically (see the module documentation for the layout).
///
/// Every field must have as many values as the product of its shape, a shape whose first
/// extent is the same particle count `N` as the other fields, and a valid, unique name; a field
/// named [`POSITION_FIELD`] must hold reals of shape `[N, D]`. When
/// `compress` is true, datasets are chunked and gzip-compressed (deflate level 4, after byte
/// shuffling). The file appears at `path` only once it is complete.
pub fn write_snapshot(
    path: &Path,
    header: &Header,
    fields: &[Field<'_>],
    compress: bool,
) -> Result<(), SnapshotError> {
    validate(path, header, fields)?;
    let temporary = temporary_path(path).ok_or_else(|| SnapshotError::InvalidInput {
        path: path.to_path_buf(),
        reason: "the path does not end in a file name".to_owned(),
    })?;
    let result = write_hdf5(&temporary, header, fields, compress)
        .and_then(|()| sync_file(&temporary))
        .and_then(|()| {
            fs::rename(&temporary, path).map_err(|error| SnapshotError::Io {
                path: path.to_path_buf(),
                action: format!("rename the temporary file {} into place as", temporary.display()),
                error,
            })
        });
    if result.is_err() {
        // Best effort: the temporary file may not exist, and the original error matters more.
        let _ = fs::remove_file(&temporary);
    } else {
        sync_parent_directory(path);
    }
    result
}

/// Reads one snapshot: its header and every dataset of `/particles`, sorted by name.
///
/// Floating-point datasets are returned as [`OwnedData::Real`] and integer datasets of at most
/// 32 bits as [`OwnedData::Integer`]; any other type is reported as a [`SnapshotError::Format`].
pub fn read_snapshot(path: &Path) -> Result<(Header, Vec<OwnedField>), SnapshotError> {
    let hdf5_error =
        |action: String| move |error| SnapshotError::Hdf5 { path: path.to_path_buf(), action, error };
    let file = File::open(path).map_err(hdf5_error("opening".to_owned()))?;
    let header = read_header(path, &file)?;
    let group = file.group(PARTICLES_GROUP).map_err(|_| SnapshotError::Format {
        path: path.to_path_buf(),
        reason: format!("it has no `/{PARTICLES_GROUP}` group"),
    })?;
    let mut names = group.member_names().map_err(hdf5_error(format!("listing `/{PARTICLES_GROUP}` in")))?;
    names.sort();
    let mut fields = Vec::with_capacity(names.len());
    for name in names {
        let dataset = group.dataset(&name).map_err(|_| SnapshotError::Format {
            path: path.to_path_buf(),
            reason: format!("`/{PARTICLES_GROUP}/{name}` is not a dataset"),
        })?;
        fields.push(read_field(path, &dataset, name)?);
    }
    Ok((header, fields))
}

/// Returns the temporary file a write to `path` goes through: `.NAME.tmp` next to it, or
/// `None` when `path` does not end in a file name.
pub(crate) fn temporary_path(path: &Path) -> Option<PathBuf> {
    let mut temporary_name = std::ffi::OsString::from(".");
    temporary_name.push(path.file_name()?);
    temporary_name.push(".tmp");
    Some(path.with_file_name(temporary_name))
}

/// Flushes the parent directory of `path` so that a rename into it survives a power cut.
///
/// This is best effort: not every platform or file system lets a directory be opened or
/// synced, and the file itself is already complete and durable.
pub(crate) fn sync_parent_directory(path: &Path) {
    let parent = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    if let Ok(directory) = fs::File::open(parent) {
        let _ = directory.sync_all();
    }
}

fn sync_file(path: &Path) -> Result<(), SnapshotError> {
    fs::File::open(path).and_then(|file| file.sync_all()).map_err(|error| SnapshotError::Io {
        path: path.to_path_buf(),
        action: "flush to disk".to_owned(),
        error,
    })
}

fn validate(path: &Path, header: &Header, fields: &[Field<'_>]) -> Result<(), SnapshotError> {
    let invalid = |reason: String| SnapshotError::InvalidInput { path: path.to_path_buf(), reason };
    if !(1..=3).contains(&header.dimension) {
        return Err(invalid(format!("the dimension is {}, not 1, 2 or 3", header.dimension)));
    }
    for (what, value) in [("formulation", &header.formulation), ("kernel", &header.kernel)] {
        if value.contains('\0') {
            return Err(invalid(format!("the {what} name contains a NUL character")));
        }
    }
    let mut names = HashSet::new();
    let mut particles: Option<(&str, usize)> = None;
    for field in fields {
        validate_name(field.name).map_err(invalid)?;
        if !names.insert(field.name) {
            return Err(invalid(format!("field `{}` is given twice", field.name)));
        }
        let Some(&count) = field.shape.first() else {
            return Err(invalid(format!(
                "field `{}` has an empty shape; it needs at least the particle count",
                field.name
            )));
        };
        let expected =
            field.shape.iter().try_fold(1usize, |product, &extent| product.checked_mul(extent)).ok_or_else(
                || invalid(format!("the shape {:?} of field `{}` is too large", field.shape, field.name)),
            )?;
        if field.data.len() != expected {
            return Err(SnapshotError::LengthMismatch {
                path: path.to_path_buf(),
                field: field.name.to_owned(),
                shape: field.shape.clone(),
                len: field.data.len(),
                expected,
            });
        }
        if field.name == POSITION_FIELD {
            let is_real = matches!(field.data, FieldData::Real(_));
            if !is_real || field.shape != [count, header.dimension] {
                return Err(invalid(format!(
                    "field `{POSITION_FIELD}` must be reals of shape [N, {}] in a {}D snapshot, \
                     not {} of shape {:?}",
                    header.dimension,
                    header.dimension,
                    if is_real { "reals" } else { "integers" },
                    field.shape
                )));
            }
        }
        match particles {
            Some((first, n)) if n != count => {
                return Err(invalid(format!(
                    "field `{}` has {count} particles but field `{first}` has {n}",
                    field.name
                )));
            }
            Some(_) => {}
            None => particles = Some((field.name, count)),
        }
    }
    Ok(())
}

/// Checks that `name` can be a dataset name directly under `/particles`.
pub(crate) fn validate_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        Err("a field has an empty name".to_owned())
    } else if name == "." || name == ".." {
        Err(format!("`{name}` cannot be a field name"))
    } else if name.contains('/') || name.contains('\0') {
        Err(format!("field name `{}` contains `/` or a NUL character", name.escape_debug()))
    } else {
        Ok(())
    }
}

fn write_hdf5(
    path: &Path,
    header: &Header,
    fields: &[Field<'_>],
    compress: bool,
) -> Result<(), SnapshotError> {
    let hdf5_error =
        |action: String| move |error| SnapshotError::Hdf5 { path: path.to_path_buf(), action, error };
    let file = File::create(path).map_err(hdf5_error("creating".to_owned()))?;
    write_contents(path, &file, header, fields, compress)?;
    file.close().map_err(hdf5_error("closing".to_owned()))
}

fn write_contents(
    path: &Path,
    file: &File,
    header: &Header,
    fields: &[Field<'_>],
    compress: bool,
) -> Result<(), SnapshotError> {
    let hdf5_error =
        |action: String| move |error| SnapshotError::Hdf5 { path: path.to_path_buf(), action, error };
    write_scalar_attribute(file, "time", &header.time)
        .map_err(hdf5_error("writing the `time` attribute of".to_owned()))?;
    write_scalar_attribute(file, "step", &header.step)
        .map_err(hdf5_error("writing the `step` attribute of".to_owned()))?;
    // `validate` has checked that the dimension is 1, 2 or 3.
    let dimension = header.dimension as u64;
    write_scalar_attribute(file, "dimension", &dimension)
        .map_err(hdf5_error("writing the `dimension` attribute of".to_owned()))?;
    for (name, value) in [("formulation", &header.formulation), ("kernel", &header.kernel)] {
        write_string_attribute(path, file, name, value)?;
    }

    let group = file
        .create_group(PARTICLES_GROUP)
        .map_err(hdf5_error(format!("creating group `/{PARTICLES_GROUP}` in")))?;
    for field in fields {
        let action = || format!("writing dataset `{PARTICLES_GROUP}/{}` of", field.name);
        match field.data {
            FieldData::Real(values) => write_dataset(&group, field.name, &field.shape, values, compress),
            FieldData::Integer(values) => write_dataset(&group, field.name, &field.shape, values, compress),
        }
        .map_err(hdf5_error(action()))?;
    }

    if header.dimension == 1 {
        let position = fields.iter().find(|field| field.name == POSITION_FIELD);
        if let Some(FieldData::Real(x)) = position.map(|field| field.data) {
            write_padded_position(path, file, x, compress)?;
        }
    }
    Ok(())
}

fn write_padded_position(path: &Path, file: &File, x: &[f64], compress: bool) -> Result<(), SnapshotError> {
    let padded: Vec<f64> = x.iter().flat_map(|&x| [x, 0.0, 0.0]).collect();
    let hdf5_error =
        |action: String| move |error| SnapshotError::Hdf5 { path: path.to_path_buf(), action, error };
    let group =
        file.create_group(XDMF_GROUP).map_err(hdf5_error(format!("creating group `/{XDMF_GROUP}` in")))?;
    write_dataset(&group, POSITION_XYZ_NAME, &[x.len(), 3], &padded, compress)
        .map_err(hdf5_error(format!("writing dataset `{POSITION_XYZ_PATH}` of")))
}

fn write_dataset<T: hdf5::H5Type>(
    group: &Group,
    name: &str,
    shape: &[usize],
    values: &[T],
    compress: bool,
) -> hdf5::Result<()> {
    let builder = group.new_dataset::<T>().shape(shape);
    let dataset = if compress {
        builder.shuffle().deflate(DEFLATE_LEVEL).create(name)?
    } else {
        builder.create(name)?
    };
    dataset.write_raw(values)
}

fn write_scalar_attribute<T: hdf5::H5Type>(file: &File, name: &str, value: &T) -> hdf5::Result<()> {
    file.new_attr::<T>().shape(()).create(name)?.write_scalar(value)
}

fn write_string_attribute(path: &Path, file: &File, name: &str, value: &str) -> Result<(), SnapshotError> {
    let value = VarLenUnicode::from_str(value).map_err(|error| SnapshotError::InvalidInput {
        path: path.to_path_buf(),
        reason: format!("the {name} name cannot be stored: {error}"),
    })?;
    write_scalar_attribute(file, name, &value).map_err(|error| SnapshotError::Hdf5 {
        path: path.to_path_buf(),
        action: format!("writing the `{name}` attribute of"),
        error,
    })
}

fn read_header(path: &Path, file: &File) -> Result<Header, SnapshotError> {
    let attribute = |name: &str| {
        file.attr(name).map_err(|_| SnapshotError::Format {
            path: path.to_path_buf(),
            reason: format!("the root attribute `{name}` is missing"),
        })
    };
    let unreadable = |name: &'static str, expected: &'static str| {
        move |error: hdf5::Error| SnapshotError::Format {
            path: path.to_path_buf(),
            reason: format!("the root attribute `{name}` is not {expected}: {error}"),
        }
    };
    let time = attribute("time")?.read_scalar::<f64>().map_err(unreadable("time", "a real number"))?;
    let step = attribute("step")?.read_scalar::<u64>().map_err(unreadable("step", "an unsigned integer"))?;
    let dimension = attribute("dimension")?
        .read_scalar::<u64>()
        .map_err(unreadable("dimension", "an unsigned integer"))?;
    let dimension = usize::try_from(dimension).map_err(|_| SnapshotError::Format {
        path: path.to_path_buf(),
        reason: format!("the dimension {dimension} does not fit in memory sizes"),
    })?;
    let formulation = attribute("formulation")?
        .read_scalar::<VarLenUnicode>()
        .map_err(unreadable("formulation", "a UTF-8 string"))?
        .as_str()
        .to_owned();
    let kernel = attribute("kernel")?
        .read_scalar::<VarLenUnicode>()
        .map_err(unreadable("kernel", "a UTF-8 string"))?
        .as_str()
        .to_owned();
    Ok(Header { time, step, dimension, formulation, kernel })
}

fn read_field(path: &Path, dataset: &Dataset, name: String) -> Result<OwnedField, SnapshotError> {
    let hdf5_error = |action: &str, error: hdf5::Error| SnapshotError::Hdf5 {
        path: path.to_path_buf(),
        action: format!("{action} dataset `{PARTICLES_GROUP}/{name}` of"),
        error,
    };
    let descriptor = dataset
        .dtype()
        .and_then(|dtype| dtype.to_descriptor())
        .map_err(|error| hdf5_error("reading the type of", error))?;
    let data = match descriptor {
        TypeDescriptor::Float(FloatSize::U4 | FloatSize::U8) => {
            OwnedData::Real(dataset.read_raw::<f64>().map_err(|error| hdf5_error("reading", error))?)
        }
        TypeDescriptor::Integer(IntSize::U1 | IntSize::U2 | IntSize::U4)
        | TypeDescriptor::Unsigned(IntSize::U1 | IntSize::U2) => {
            OwnedData::Integer(dataset.read_raw::<i32>().map_err(|error| hdf5_error("reading", error))?)
        }
        other => {
            return Err(SnapshotError::Format {
                path: path.to_path_buf(),
                reason: format!(
                    "dataset `{PARTICLES_GROUP}/{name}` has type {other}, neither real nor an \
                     integer of at most 32 bits"
                ),
            })
        }
    };
    Ok(OwnedField { shape: dataset.shape(), name, data })
}
