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
//!   id                             i32 [N]         the particle's stable id, its row: 0..N
//! /xdmf/position_xyz     f64 [N, 3]  only when D = 1 (see below)
//! ```
//!
//! Every field is stored in C (row-major) order with the shape it was given, so
//! `h5py.File(path)["particles/stress"][i]` is the `D x D` stress of particle `i`. The set of
//! fields is open within rules: [`REQUIRED_FIELDS`] are always there, the fields above have the
//! types and shapes shown, and any other field is `[N]`, `[N, a]` or `[N, a, b]` with `a` and `b`
//! from 1 to 3 (the restart state's `deviatoric` is `[N, 3, 3]`). [`write_snapshot`] writes only
//! what follows these rules, and [`read_snapshot`] returns every dataset of `/particles`, in
//! alphabetical order, of a file that follows them.
//!
//! The string attributes are scalar variable-length UTF-8 strings, which h5py returns as `str`.
//!
//! `/xdmf/position_xyz` exists for one-dimensional snapshots only: it is the position padded
//! with zero `y` and `z` columns. XDMF geometries are `XY` or `XYZ` arrays, and ParaView's XDMF3
//! reader does not evaluate XDMF `Function` items when it builds a geometry, so a 1D geometry
//! needs a stored `N x 3` array (see [`crate::xdmf`]). It costs 24 bytes per particle, and only
//! in 1D. [`read_snapshot`] ignores it.
//!
//! # File format
//!
//! Files are written in the HDF5 1.10 file format (library version bounds 1.10 to 1.10), which
//! HDF5 1.10 and later read (h5py, ParaView 5.6 and later). Unlike the 1.0 format that HDF5
//! writes by default, it puts a checksum on every piece of metadata (superblock, object headers,
//! chunk indices), so a corrupted file is reported as corrupt instead of being misread. The
//! reader still reads older files.
//!
//! # Reading untrusted files
//!
//! A snapshot may come from anywhere, so [`read_snapshot`] checks everything before it allocates
//! or returns a value, and reports a file that fails as a [`SnapshotError::Format`] (the file) or
//! [`SnapshotError::Dataset`] (a dataset of it), naming the file, never as a panic:
//!
//! - the root attributes are present and scalar, of their types (`time` a finite real at least
//!   0; `step` and `dimension` non-negative integers, `dimension` 1, 2 or 3; the names UTF-8
//!   strings of at most [`MAX_NAME_LEN`] bytes);
//! - `/particles` holds at most [`MAX_FIELDS`] members, each a dataset of the file itself (no
//!   soft or external links, no external or virtual storage: reading a snapshot never opens
//!   another file), of real or at most 32-bit integer type, and of a shape allowed above with
//!   at most [`MAX_PARTICLES`] particles;
//! - every dataset has the same particle count `N`, the required fields are there, and the file
//!   stores the bytes the shape claims (at most about 1100 times fewer when compressed): a small
//!   or truncated file cannot make the reader allocate a huge array;
//! - values are not checked: a snapshot written when a run went unstable holds NaN and
//!   infinities on purpose (it is there to be inspected), so `sph info` counts them and warns.
//!   The restart reader checks what the solver needs.
//!
//! The HDF5 library is not hardened against crafted files. Its error stack is silenced (the
//! `hdf5` crate does it on first use), its errors become [`SnapshotError::Hdf5`], and the one
//! structure without checksums, the global heap holding the string attributes, is checked before
//! the library reads it (HDF5 1.14.6 loops forever on a corrupt one; see `global_heap.rs`).
//! `tests/fuzz_snapshots.rs` feeds truncated, re-typed, re-shaped and bit-flipped snapshots to
//! the reader.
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

use hdf5::dataset::Layout;
use hdf5::file::LibraryVersion;
use hdf5::types::{FloatSize, IntSize, TypeDescriptor, VarLenUnicode};
use hdf5::{Dataset, File, Group, LinkType};

use crate::global_heap::{self, HeapError};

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

/// The fields every snapshot holds (and the restart state too): the reader refuses a file
/// without one of them.
pub const REQUIRED_FIELDS: [&str; 7] =
    ["position", "density", "pressure", "internal_energy", "mass", "smoothing_length", "body"];

/// The particles' stable ids, written in every snapshot (whatever `output.fields` chooses) but
/// not required of a file: snapshots written before it existed have none. Particle `i` of every
/// dataset is the particle of id `i`, whatever order the solver stores them in.
pub const ID_FIELD: &str = "id";

/// Whether the field table ([`sph_core::fields`]) makes `name` a snapshot field of one real a
/// particle (density, pressure, plastic strain, temperature, damage, ...): reals of shape `[N]`.
fn is_real_scalar(name: &str) -> bool {
    use sph_core::fields::{Field, Kind as FieldKind, Layout};
    Field::named(name).is_some_and(|f| {
        let spec = f.spec();
        spec.snapshot && spec.layout == Layout::Scalar && spec.kind == FieldKind::Real
    })
}

/// The most particles a snapshot may hold: the reader refuses larger counts before allocating.
pub const MAX_PARTICLES: usize = 1 << 30;

/// The most datasets `/particles` may hold.
pub const MAX_FIELDS: usize = 256;

/// The longest `formulation` or `kernel` name, in bytes.
pub const MAX_NAME_LEN: usize = 256;

/// The most a compressed dataset may expand on reading: deflate's bound is about 1032.
const MAX_COMPRESSION: u64 = 1100;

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
    /// A dataset of the file does not follow the snapshot layout (type, shape, storage).
    #[error("{} is not a valid snapshot: dataset `{dataset}` {reason}", .path.display())]
    Dataset {
        /// File being read.
        path: PathBuf,
        /// The dataset's absolute path in the file, e.g. `/particles/velocity`.
        dataset: String,
        /// What is wrong, in words.
        reason: String,
    },
}

/// Writes one snapshot atomically (see the module documentation for the layout).
///
/// Every field must have as many values as the product of its shape, a shape whose first
/// extent is the same particle count `N` as the other fields, and a valid, unique name; the
/// [`REQUIRED_FIELDS`] must be there, and the fields of the layout (such as [`POSITION_FIELD`],
/// reals of shape `[N, D]`) of their type and shape, so that [`read_snapshot`] accepts every file
/// written here. When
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
/// The file is untrusted input, and everything is checked before a value is allocated (see
/// "Reading" in the module documentation): the root attributes, the required fields, every
/// dataset's type and shape against the others, and its size against what the file stores. A
/// file that fails is a [`SnapshotError::Format`] or [`SnapshotError::Dataset`] naming the file
/// (and the dataset), never a panic. Floating-point datasets are returned as
/// [`OwnedData::Real`] and integer datasets of at most 32 bits as [`OwnedData::Integer`].
pub fn read_snapshot(path: &Path) -> Result<(Header, Vec<OwnedField>), SnapshotError> {
    without_file_locks();
    let format = |reason: String| SnapshotError::Format { path: path.to_path_buf(), reason };
    let hdf5_error =
        |action: String| move |error| SnapshotError::Hdf5 { path: path.to_path_buf(), action, error };
    let metadata = fs::metadata(path).map_err(|error| SnapshotError::Io {
        path: path.to_path_buf(),
        action: "read".to_owned(),
        error,
    })?;
    if !metadata.is_file() {
        return Err(format("it is not a file".to_owned()));
    }
    let file_len = metadata.len();
    global_heap::check(path).map_err(|e| match e {
        HeapError::Io(error) => {
            SnapshotError::Io { path: path.to_path_buf(), action: "read".to_owned(), error }
        }
        HeapError::Stalls(at) => {
            format(format!("the global heap at byte {at} (which holds the string attributes) is corrupt"))
        }
    })?;
    let file = File::open(path).map_err(hdf5_error("opening".to_owned()))?;
    let header = read_header(path, &file)?;
    hard_link(path, &file, PARTICLES_GROUP, "the group")?;
    let group =
        file.group(PARTICLES_GROUP).map_err(|_| format(format!("it has no `/{PARTICLES_GROUP}` group")))?;
    let links = group
        .iter_visit_default(Vec::new(), |_, name, info, links| {
            links.push((name.to_owned(), info.link_type));
            links.len() <= MAX_FIELDS
        })
        .map_err(hdf5_error(format!("listing `/{PARTICLES_GROUP}` in")))?;
    if links.len() > MAX_FIELDS {
        return Err(format(format!("`/{PARTICLES_GROUP}` holds more than {MAX_FIELDS} members")));
    }
    let mut plans = Vec::with_capacity(links.len());
    for (name, link_type) in links {
        let dataset = |reason: String| dataset_error(path, &name, reason);
        if link_type != LinkType::Hard {
            return Err(dataset("is a link to elsewhere; a snapshot holds its datasets itself".to_owned()));
        }
        let Ok(handle) = group.dataset(&name) else {
            return Err(dataset("is not a dataset".to_owned()));
        };
        plans.push(plan_field(path, file_len, handle, name)?);
    }
    plans.sort_by(|a, b| a.name.cmp(&b.name));
    check_fields(path, &header, &plans)?;
    let mut fields = Vec::with_capacity(plans.len());
    for plan in plans {
        fields.push(read_field(path, plan)?);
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
    if !(header.time.is_finite() && header.time >= 0.0) {
        return Err(invalid(format!("the time is {}, not a finite time at least 0", header.time)));
    }
    for (what, value) in [("formulation", &header.formulation), ("kernel", &header.kernel)] {
        if value.contains('\0') {
            return Err(invalid(format!("the {what} name contains a NUL character")));
        }
        if value.len() > MAX_NAME_LEN {
            return Err(invalid(format!("the {what} name is longer than {MAX_NAME_LEN} bytes")));
        }
    }
    if fields.len() > MAX_FIELDS {
        return Err(invalid(format!(
            "{} fields are more than the {MAX_FIELDS} a snapshot holds",
            fields.len()
        )));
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
        shape_rule(&field.shape).map_err(|reason| invalid(format!("field `{}` {reason}", field.name)))?;
        let kind = match field.data {
            FieldData::Real(_) => Kind::Real,
            FieldData::Integer(_) => Kind::Integer,
        };
        layout_rule(field.name, kind, &field.shape, count, header.dimension)
            .map_err(|reason| invalid(format!("field `{}` {reason}", field.name)))?;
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
    if let Some(missing) = REQUIRED_FIELDS.iter().find(|r| !names.contains(*r)) {
        return Err(invalid(format!("the required field `{missing}` is missing")));
    }
    Ok(())
}

/// The shapes a field may have: `[N]`, `[N, a]` or `[N, a, b]` with `N` at most
/// [`MAX_PARTICLES`] and `a`, `b` from 1 to 3.
fn shape_rule(shape: &[usize]) -> Result<(), String> {
    if !(1..=3).contains(&shape.len()) {
        return Err(format!("has the shape {shape:?}; fields are [N], [N, D] or [N, D, D]"));
    }
    if shape[0] > MAX_PARTICLES {
        return Err(format!("has {} particles; a snapshot holds at most {MAX_PARTICLES}", shape[0]));
    }
    if shape[1..].iter().any(|&extent| !(1..=3).contains(&extent)) {
        return Err(format!("has the shape {shape:?}; its extents after N must be 1, 2 or 3"));
    }
    Ok(())
}

/// The type and shape of the fields the layout defines, for `n` particles in `d` dimensions:
/// `position` and `velocity` reals `[N, D]`, `stress` reals `[N, D, D]`, `body` integers `[N]`,
/// the scalars reals `[N]`. Other fields are free (within [`shape_rule`]).
fn layout_rule(name: &str, kind: Kind, shape: &[usize], n: usize, d: usize) -> Result<(), String> {
    let expected = match name {
        "position" | "velocity" => (Kind::Real, vec![n, d]),
        "stress" => (Kind::Real, vec![n, d, d]),
        "body" => (Kind::Integer, vec![n]),
        name if is_real_scalar(name) => (Kind::Real, vec![n]),
        _ => return Ok(()),
    };
    if (kind, shape) == (expected.0, &expected.1[..]) {
        return Ok(());
    }
    let what = |k: Kind| if k == Kind::Real { "reals" } else { "integers" };
    Err(format!(
        "must be {} of shape {:?} in a {d}D snapshot, not {} of shape {shape:?}",
        what(expected.0),
        expected.1,
        what(kind)
    ))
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

/// Turns HDF5's advisory file locks off for this process, unless the user's environment sets
/// `HDF5_USE_FILE_LOCKING` itself; the library reads the variable once, when it starts, so this
/// runs before the first HDF5 call of the process. The locks protect nothing here: every file is
/// written whole under a temporary name and renamed into place, and read only once complete.
/// They do fail where `flock` is unsupported or unreliable (the NFS and Lustre file systems of
/// clusters), and they failed here with EAGAIN when a test reopened a restart file it had just
/// written (`crates/sph-cli/tests/layout.rs`, once in four runs of the whole suite).
fn without_file_locks() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os("HDF5_USE_FILE_LOCKING").is_none() {
            std::env::set_var("HDF5_USE_FILE_LOCKING", "FALSE");
        }
    });
}

fn write_hdf5(
    path: &Path,
    header: &Header,
    fields: &[Field<'_>],
    compress: bool,
) -> Result<(), SnapshotError> {
    without_file_locks();
    let hdf5_error =
        |action: String| move |error| SnapshotError::Hdf5 { path: path.to_path_buf(), action, error };
    let file = File::with_options()
        .with_fapl(|fapl| fapl.libver_bounds(LibraryVersion::V110, LibraryVersion::V110))
        .create(path)
        .map_err(hdf5_error("creating".to_owned()))?;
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
    let format = |reason: String| SnapshotError::Format { path: path.to_path_buf(), reason };
    let attribute = |name: &str| {
        let attribute =
            file.attr(name).map_err(|_| format(format!("the root attribute `{name}` is missing")))?;
        let descriptor = attribute.dtype().and_then(|t| t.to_descriptor()).map_err(|error| {
            format(format!("the root attribute `{name}` has a type HDF5 cannot describe: {error}"))
        })?;
        if !attribute.is_scalar() {
            return Err(format(format!(
                "the root attribute `{name}` has the shape {:?}; it must be a single value",
                attribute.shape()
            )));
        }
        Ok((attribute, descriptor))
    };
    let wrong = |name: &str, expected: &str, found: &dyn std::fmt::Display| {
        format(format!("the root attribute `{name}` must be {expected}, not {found}"))
    };
    let unreadable = |name: &str, error: hdf5::Error| {
        format(format!("the root attribute `{name}` cannot be read: {error}"))
    };

    let (time, descriptor) = attribute("time")?;
    if !matches!(descriptor, TypeDescriptor::Float(_)) {
        return Err(wrong("time", "a real number", &descriptor));
    }
    let time = time.read_scalar::<f64>().map_err(|e| unreadable("time", e))?;
    if !(time.is_finite() && time >= 0.0) {
        return Err(wrong("time", "a finite time at least 0", &time));
    }
    let count = |name: &str| -> Result<u64, SnapshotError> {
        let (attribute, descriptor) = attribute(name)?;
        match descriptor {
            TypeDescriptor::Unsigned(_) => attribute.read_scalar::<u64>().map_err(|e| unreadable(name, e)),
            TypeDescriptor::Integer(_) => {
                let value = attribute.read_scalar::<i64>().map_err(|e| unreadable(name, e))?;
                u64::try_from(value).map_err(|_| wrong(name, "at least 0", &value))
            }
            other => Err(wrong(name, "an integer", &other)),
        }
    };
    let step = count("step")?;
    let dimension = count("dimension")?;
    if !(1..=3).contains(&dimension) {
        return Err(wrong("dimension", "1, 2 or 3", &dimension));
    }
    let dimension = dimension as usize;
    let text = |name: &str| -> Result<String, SnapshotError> {
        let (attribute, descriptor) = attribute(name)?;
        if descriptor != TypeDescriptor::VarLenUnicode {
            return Err(wrong(name, "a variable-length UTF-8 string", &descriptor));
        }
        let value = attribute.read_scalar::<VarLenUnicode>().map_err(|e| unreadable(name, e))?;
        let value = value.as_str();
        if value.len() > MAX_NAME_LEN || value.contains('\0') {
            return Err(wrong(
                name,
                &format!("a name of at most {MAX_NAME_LEN} bytes"),
                &value.escape_debug(),
            ));
        }
        Ok(value.to_owned())
    };
    let formulation = text("formulation")?;
    let kernel = text("kernel")?;
    Ok(Header { time, step, dimension, formulation, kernel })
}

/// Refuses a root member `name` that is a soft or external link: the reader follows no link out
/// of the file, so a snapshot cannot make it open another file.
fn hard_link(path: &Path, file: &File, name: &str, what: &str) -> Result<(), SnapshotError> {
    let link = file
        .iter_visit_default(None, |_, member, info, found| {
            if member == name {
                *found = Some(info.link_type);
            }
            found.is_none()
        })
        .map_err(|error| SnapshotError::Hdf5 {
            path: path.to_path_buf(),
            action: "listing the root group of".to_owned(),
            error,
        })?;
    match link {
        Some(LinkType::Hard) | None => Ok(()),
        Some(_) => Err(SnapshotError::Format {
            path: path.to_path_buf(),
            reason: format!("{what} `/{name}` is a link to elsewhere; a snapshot holds its data itself"),
        }),
    }
}

/// The kind of values of a dataset, from its HDF5 type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Real,
    Integer,
}

/// A dataset whose type, shape and storage have been checked, not yet read.
struct Plan {
    name: String,
    dataset: Dataset,
    kind: Kind,
    shape: Vec<usize>,
}

fn dataset_error(path: &Path, name: &str, reason: String) -> SnapshotError {
    SnapshotError::Dataset { path: path.to_path_buf(), dataset: format!("/{PARTICLES_GROUP}/{name}"), reason }
}

/// Checks one dataset on its own, before anything is read: its type, rank, extents, and that the
/// file stores the values its shape claims (so that a small file cannot make the reader allocate
/// a huge array).
fn plan_field(path: &Path, file_len: u64, dataset: Dataset, name: String) -> Result<Plan, SnapshotError> {
    let error = |reason: String| dataset_error(path, &name, reason);
    let hdf5 = |what: &'static str| {
        let name = &name;
        move |e: hdf5::Error| dataset_error(path, name, format!("{what}: {e}"))
    };
    let dtype = dataset.dtype().map_err(hdf5("its type cannot be read"))?;
    let descriptor = dtype.to_descriptor().map_err(hdf5("its type cannot be described"))?;
    let kind = match descriptor {
        TypeDescriptor::Float(FloatSize::U4 | FloatSize::U8) => Kind::Real,
        TypeDescriptor::Integer(IntSize::U1 | IntSize::U2 | IntSize::U4)
        | TypeDescriptor::Unsigned(IntSize::U1 | IntSize::U2) => Kind::Integer,
        other => {
            return Err(error(format!("has type {other}, neither real nor an integer of at most 32 bits")))
        }
    };
    let shape = dataset.get_shape().map_err(hdf5("its shape cannot be read"))?;
    shape_rule(&shape).map_err(error)?;
    let dcpl = dataset.dcpl().map_err(hdf5("its storage cannot be read"))?;
    let layout = dcpl.get_layout().map_err(hdf5("its layout cannot be read"))?;
    if layout == Layout::Virtual {
        return Err(error("is a virtual dataset (its values are in other files)".to_owned()));
    }
    if !dcpl.get_external().map_err(hdf5("its storage cannot be read"))?.is_empty() {
        return Err(error("stores its values in external files".to_owned()));
    }
    let filtered = !dcpl.get_filters().map_err(hdf5("its filters cannot be read"))?.is_empty();
    // At most 9 N values of at most 8 bytes: no overflow in 64 bits.
    let values = shape.iter().map(|&e| e as u64).product::<u64>();
    let needed = values * dtype.size() as u64;
    let stored = dataset.storage_size();
    let short = if filtered {
        // Deflate expands at most about 1032-fold (shuffle does not change the size).
        stored.saturating_mul(MAX_COMPRESSION) < needed
    } else {
        stored < needed
    };
    if short || stored > file_len {
        return Err(error(format!(
            "has the shape {shape:?} ({needed} bytes) but the file stores {stored} bytes of it{}: \
             the file is truncated or the dataset was re-shaped",
            if filtered { " compressed" } else { "" }
        )));
    }
    Ok(Plan { name, dataset, kind, shape })
}

/// Checks the datasets against each other and against the header: one particle count `N`, the
/// required fields present, and the fields the layout defines of their type and shape.
fn check_fields(path: &Path, header: &Header, plans: &[Plan]) -> Result<(), SnapshotError> {
    let d = header.dimension;
    for required in REQUIRED_FIELDS {
        if !plans.iter().any(|p| p.name == required) {
            return Err(SnapshotError::Format {
                path: path.to_path_buf(),
                reason: format!("it has no `/{PARTICLES_GROUP}/{required}` dataset"),
            });
        }
    }
    // The particle count is the position's, once the position itself is right.
    let n = plans.iter().find(|p| p.name == POSITION_FIELD).map_or(0, |p| p.shape[0]);
    let position_first = plans.iter().filter(|p| p.name == POSITION_FIELD).chain(plans);
    for plan in position_first {
        let error = |reason: String| dataset_error(path, &plan.name, reason);
        if plan.shape[0] != n {
            return Err(error(format!("has {} particles but `{POSITION_FIELD}` has {n}", plan.shape[0])));
        }
        layout_rule(&plan.name, plan.kind, &plan.shape, n, d).map_err(error)?;
    }
    Ok(())
}

fn read_field(path: &Path, plan: Plan) -> Result<OwnedField, SnapshotError> {
    let Plan { name, dataset, kind, shape } = plan;
    let read_error = |error: hdf5::Error| dataset_error(path, &name, format!("cannot be read: {error}"));
    let data = match kind {
        Kind::Real => OwnedData::Real(dataset.read_raw::<f64>().map_err(read_error)?),
        Kind::Integer => OwnedData::Integer(dataset.read_raw::<i32>().map_err(read_error)?),
    };
    Ok(OwnedField { shape, name, data })
}
