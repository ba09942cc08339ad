//! Snapshots are untrusted input: the reader turns every malformed file into an error naming the
//! file (and the dataset, where one is at fault), and never panics, hangs or allocates what the
//! file does not hold.
//!
//! Valid snapshots written by `write_snapshot` (1D, 2D solid, 3D; plain and compressed) are
//! spoiled in every way the reader must survive: truncated at many lengths, attributes removed
//! and re-typed, datasets re-written with another type or shape, links and external storage,
//! absurd sizes, and seeded random byte flips. Each read runs under `catch_unwind`, and the whole
//! set under a watchdog, so that a hang fails the test instead of stalling CI.

use sph_core::random::SplitMix64;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use hdf5::types::{FixedAscii, VarLenUnicode};
use sph_io::snapshot::{
    read_snapshot, write_snapshot, Field, FieldData, Header, OwnedField, SnapshotError, MAX_PARTICLES,
    REQUIRED_FIELDS,
};

/// Random byte-flip mutants per valid snapshot.
const FLIPS_PER_SNAPSHOT: usize = 250;

/// A valid snapshot's values, from which `Field`s borrow.
struct Snapshot {
    header: Header,
    n: usize,
    reals: Vec<(&'static str, Vec<usize>, Vec<f64>)>,
    body: Vec<i32>,
}

impl Snapshot {
    fn new(dimension: usize, n: usize, solid: bool) -> Self {
        let d = dimension;
        let series = |offset: f64, len: usize| (0..len).map(|i| offset + i as f64 * 0.25).collect::<Vec<_>>();
        let mut reals =
            vec![("position", vec![n, d], series(0.0, n * d)), ("velocity", vec![n, d], series(1.0, n * d))];
        for (k, name) in
            ["density", "pressure", "internal_energy", "mass", "smoothing_length"].into_iter().enumerate()
        {
            reals.push((name, vec![n], series(10.0 * (k + 1) as f64, n)));
        }
        if solid {
            reals.push(("stress", vec![n, d, d], series(-3.0, n * d * d)));
            reals.push(("von_mises", vec![n], series(0.5, n)));
            reals.push(("plastic_strain", vec![n], series(0.0, n)));
        }
        let header = Header {
            time: 0.125,
            step: 17,
            dimension,
            formulation: "moving-frame-form1".to_owned(),
            kernel: "cubic-spline".to_owned(),
        };
        Snapshot { header, n, reals, body: (0..n as i32).map(|i| i % 3).collect() }
    }

    fn write(&self, path: &Path, compress: bool) {
        let mut fields: Vec<Field<'_>> = self
            .reals
            .iter()
            .map(|(name, shape, v)| Field { name, shape: shape.clone(), data: FieldData::Real(v) })
            .collect();
        fields.push(Field { name: "body", shape: vec![self.n], data: FieldData::Integer(&self.body) });
        write_snapshot(path, &self.header, &fields, compress).expect("a valid snapshot");
    }
}

/// What one malformed file gave.
#[derive(Debug, Default)]
struct Tally {
    tried: usize,
    rejected: usize,
    accepted: usize,
}

/// Reads `path` under `catch_unwind`. A rejection must name the file (and `dataset`, when given);
/// an accepted file must be consistent (the checks hold for what is returned).
fn read(path: &Path, dataset: Option<&str>, tally: &mut Tally) -> Option<SnapshotError> {
    tally.tried += 1;
    let result = catch_unwind(AssertUnwindSafe(|| read_snapshot(path)))
        .unwrap_or_else(|_| panic!("reading {} panicked", path.display()));
    match result {
        Ok((header, fields)) => {
            tally.accepted += 1;
            assert_consistent(path, &header, &fields);
            None
        }
        Err(error) => {
            tally.rejected += 1;
            let message = error.to_string();
            let name = path.file_name().unwrap().to_string_lossy();
            assert!(message.contains(&*name), "the error does not name the file {name}: {message}");
            if let Some(dataset) = dataset {
                assert!(message.contains(dataset), "the error does not name {dataset}: {message}");
            }
            Some(error)
        }
    }
}

fn assert_consistent(path: &Path, header: &Header, fields: &[OwnedField]) {
    assert!((1..=3).contains(&header.dimension) && header.time.is_finite(), "{}", path.display());
    let n = fields.iter().find(|f| f.name == "position").expect("position").shape[0];
    for required in REQUIRED_FIELDS {
        assert!(fields.iter().any(|f| f.name == required), "{}: no {required}", path.display());
    }
    for f in fields {
        assert_eq!(f.shape[0], n, "{}: {}", path.display(), f.name);
        let len = match &f.data {
            sph_io::snapshot::OwnedData::Real(v) => v.len(),
            sph_io::snapshot::OwnedData::Integer(v) => v.len(),
        };
        assert_eq!(len, f.shape.iter().product::<usize>(), "{}: {}", path.display(), f.name);
    }
}

/// A copy of `original` at `path`, changed by `edit` through the HDF5 library.
fn edited(original: &Path, path: &Path, edit: impl FnOnce(&hdf5::File) -> hdf5::Result<()>) -> PathBuf {
    std::fs::copy(original, path).unwrap();
    let file = hdf5::File::open_rw(path).unwrap();
    edit(&file).unwrap_or_else(|e| panic!("editing {}: {e}", path.display()));
    file.close().unwrap();
    path.to_path_buf()
}

fn replace<T: hdf5::H5Type>(
    file: &hdf5::File,
    name: &str,
    shape: &[usize],
    values: &[T],
) -> hdf5::Result<()> {
    let group = file.group("particles")?;
    if group.link_exists(name) {
        group.unlink(name)?;
    }
    group.new_dataset::<T>().shape(shape).create(name)?.write_raw(values)
}

fn set_attr<T: hdf5::H5Type>(file: &hdf5::File, name: &str, value: &T) -> hdf5::Result<()> {
    if file.attr(name).is_ok() {
        file.delete_attr(name)?;
    }
    file.new_attr::<T>().shape(()).create(name)?.write_scalar(value)
}

/// Runs `f` on a thread of its own and fails if it does not finish in `limit` (a hang inside the
/// HDF5 library cannot be interrupted, so it must fail the test rather than stall it).
fn with_watchdog(limit: Duration, progress: Arc<AtomicUsize>, f: impl FnOnce() + Send + 'static) {
    let (done, finished) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        f();
        let _ = done.send(());
    });
    match finished.recv_timeout(limit) {
        Ok(()) => worker.join().expect("the worker"),
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            // The worker panicked: report its message.
            if let Err(payload) = worker.join() {
                std::panic::resume_unwind(payload);
            }
        }
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!("reading mutant {} did not finish in {limit:?}", progress.load(Ordering::SeqCst))
        }
    }
}

#[test]
fn structurally_malformed_snapshots_are_errors_naming_the_file_and_dataset() {
    let started = std::time::Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.h5");
    let snapshot = Snapshot::new(2, 12, true);
    snapshot.write(&good, false);
    let n = snapshot.n;
    let mut tally = Tally::default();
    assert!(read(&good, None, &mut tally).is_none(), "the valid snapshot reads");
    let mut k = 0;
    let mut next = |label: &str| {
        k += 1;
        dir.path().join(format!("m{k:03}_{label}.h5"))
    };

    // Root attributes: removed, re-typed, out of range.
    for attribute in ["time", "step", "dimension", "formulation", "kernel"] {
        let path = edited(&good, &next("no_attr"), |f| f.delete_attr(attribute));
        let e = read(&path, None, &mut tally).expect("rejected");
        assert!(e.to_string().contains(attribute), "{e}");
    }
    let text = VarLenUnicode::from_str("soon").unwrap();
    type Edit = Box<dyn Fn(&hdf5::File) -> hdf5::Result<()>>;
    let attribute_edits: Vec<(&str, Edit)> = vec![
        ("time", Box::new(move |f| set_attr(f, "time", &text))),
        ("time", Box::new(|f| set_attr(f, "time", &3i64))),
        ("time", Box::new(|f| set_attr(f, "time", &f64::NAN))),
        ("time", Box::new(|f| set_attr(f, "time", &-1.0f64))),
        (
            "time",
            Box::new(|f| {
                f.delete_attr("time")?;
                f.new_attr::<f64>().shape([2]).create("time")?.write_raw(&[0.0, 1.0])
            }),
        ),
        ("step", Box::new(|f| set_attr(f, "step", &2.5f64))),
        ("step", Box::new(|f| set_attr(f, "step", &-1i64))),
        ("dimension", Box::new(|f| set_attr(f, "dimension", &0u64))),
        ("dimension", Box::new(|f| set_attr(f, "dimension", &4u64))),
        ("dimension", Box::new(|f| set_attr(f, "dimension", &2.0f64))),
        ("dimension", Box::new(|f| set_attr(f, "dimension", &u64::MAX))),
        ("formulation", Box::new(|f| set_attr(f, "formulation", &7i32))),
        ("kernel", Box::new(|f| set_attr(f, "kernel", &FixedAscii::<16>::from_ascii("cubic").unwrap()))),
        ("kernel", Box::new(|f| set_attr(f, "kernel", &VarLenUnicode::from_str(&"k".repeat(300)).unwrap()))),
        // The header says 3D but the vectors are 2D.
        ("/particles/position", Box::new(|f| set_attr(f, "dimension", &3u64))),
    ];
    for (named, edit) in attribute_edits {
        let path = edited(&good, &next("attr"), |f| edit(f));
        let e = read(&path, None, &mut tally).expect("rejected");
        assert!(e.to_string().contains(named), "{e}");
    }

    // Required datasets removed.
    for field in REQUIRED_FIELDS {
        let path = edited(&good, &next("no_field"), |f| f.group("particles")?.unlink(field));
        let e = read(&path, None, &mut tally).expect("rejected");
        assert!(e.to_string().contains(&format!("/particles/{field}")), "{e}");
    }

    // Datasets re-written with another type or shape.
    let reals = |len: usize| vec![0.5f64; len];
    let cases: Vec<(&str, Edit)> = vec![
        ("velocity", Box::new(move |f| replace(f, "velocity", &[n, 3], &reals(n * 3)))),
        ("velocity", Box::new(move |f| replace(f, "velocity", &[n], &reals(n)))),
        ("stress", Box::new(move |f| replace(f, "stress", &[n, 2], &reals(n * 2)))),
        ("position", Box::new(move |f| replace(f, "position", &[n * 2], &reals(n * 2)))),
        ("position", Box::new(move |f| replace(f, "position", &[n, 2, 1, 1], &reals(n * 2)))),
        ("density", Box::new(move |f| replace(f, "density", &[n + 1], &reals(n + 1)))),
        ("density", Box::new(move |f| replace(f, "density", &[n], &vec![1i32; n]))),
        ("body", Box::new(move |f| replace(f, "body", &[n], &reals(n)))),
        ("body", Box::new(move |f| replace(f, "body", &[n], &vec![1i64; n]))),
        ("body", Box::new(move |f| replace(f, "body", &[n], &vec![1u32; n]))),
        ("extra", Box::new(move |f| replace(f, "extra", &[n, 5], &reals(n * 5)))),
        ("extra", Box::new(move |f| replace(f, "extra", &[], &[1.0f64]))),
        (
            "extra",
            Box::new(move |f| {
                let names = vec![VarLenUnicode::from_str("a").unwrap(); n];
                replace(f, "extra", &[n], &names)
            }),
        ),
        ("sub", Box::new(|f| f.group("particles")?.create_group("sub").map(|_| ()))),
        ("soft", Box::new(|f| f.group("particles")?.link_soft("/particles/density", "soft"))),
        ("far", Box::new(|f| f.group("particles")?.link_external("/etc/hostname", "/x", "far"))),
        // Values in another file of the machine.
        (
            "outside",
            Box::new(move |f| {
                f.group("particles")?
                    .new_dataset::<f64>()
                    .shape([n])
                    .with_dcpl(|p| p.external("/etc/hostname", 0, 8 * n))
                    .create("outside")
                    .map(|_| ())
            }),
        ),
        // Sizes the file does not hold: a chunked dataset with no chunk written, and one past the
        // particle limit (the reader must refuse both before allocating).
        (
            "density",
            Box::new(move |f| {
                let group = f.group("particles")?;
                group.unlink("density")?;
                group.new_dataset::<f64>().shape([1usize << 29]).chunk([1024]).create("density").map(|_| ())
            }),
        ),
        (
            "mass",
            Box::new(|f| {
                let group = f.group("particles")?;
                group.unlink("mass")?;
                group.new_dataset::<f64>().shape([MAX_PARTICLES + 1]).chunk([1024]).create("mass").map(|_| ())
            }),
        ),
    ];
    for (dataset, edit) in cases {
        let path = edited(&good, &next(dataset), |f| edit(f));
        read(&path, Some(&format!("/particles/{dataset}")), &mut tally).expect("rejected");
    }

    // Whole-file damage: `/particles` missing or not a group, not HDF5, empty, a directory.
    let path = edited(&good, &next("no_group"), |f| f.unlink("particles"));
    read(&path, None, &mut tally).expect("rejected");
    let path = edited(&good, &next("group_is_data"), |f| {
        f.unlink("particles")?;
        f.new_dataset::<f64>().shape([3]).create("particles")?.write_raw(&[1.0, 2.0, 3.0])
    });
    read(&path, None, &mut tally).expect("rejected");
    let text_file = next("text");
    std::fs::write(&text_file, "[simulation]\nname = \"x\"\n").unwrap();
    read(&text_file, None, &mut tally).expect("rejected");
    let empty = next("empty");
    std::fs::write(&empty, "").unwrap();
    read(&empty, None, &mut tally).expect("rejected");
    let directory = next("directory");
    std::fs::create_dir(&directory).unwrap();
    read(&directory, None, &mut tally).expect("rejected");
    read(&next("missing"), None, &mut tally).expect("rejected");
    eprintln!(
        "structural mutants: {} tried, {} rejected, {} accepted (the valid original), 0 panics, {:.2} s",
        tally.tried,
        tally.rejected,
        tally.accepted,
        started.elapsed().as_secs_f64()
    );
    assert_eq!(tally.accepted, 1, "only the valid snapshot reads");
}

#[test]
fn truncated_and_bit_flipped_snapshots_never_panic_or_hang() {
    let progress = Arc::new(AtomicUsize::new(0));
    let counter = progress.clone();
    with_watchdog(Duration::from_secs(300), progress, move || {
        let started = std::time::Instant::now();
        let dir = tempfile::tempdir().unwrap();
        let mut tally = Tally::default();
        let mut rng = SplitMix64(0x005e_ed0f_5a4d);
        let mut k = 0;
        for (dimension, n, solid, compress) in
            [(1, 40, false, false), (2, 30, true, false), (2, 30, true, true), (3, 8, true, false)]
        {
            let good = dir.path().join(format!("good_{dimension}d_{compress}.h5"));
            Snapshot::new(dimension, n, solid).write(&good, compress);
            let bytes = std::fs::read(&good).unwrap();
            assert!(read(&good, None, &mut tally).is_none());
            // Truncated at 60 lengths spread over the file, and just short of its end.
            let lengths = (0..60).map(|i| i * bytes.len() / 60).chain([bytes.len() - 1, bytes.len() - 8]);
            for len in lengths {
                k += 1;
                counter.store(k, Ordering::SeqCst);
                let path = dir.path().join(format!("t{k:04}.h5"));
                std::fs::write(&path, &bytes[..len]).unwrap();
                read(&path, None, &mut tally).expect("a truncated file is rejected");
            }
            // 1 to 8 flipped bits anywhere, and sometimes a truncation too.
            for _ in 0..FLIPS_PER_SNAPSHOT {
                k += 1;
                counter.store(k, Ordering::SeqCst);
                let mut mutant = bytes.clone();
                for _ in 0..1 + rng.below(8) {
                    let at = rng.below(mutant.len());
                    mutant[at] ^= 1 << rng.below(8);
                }
                if rng.below(4) == 0 {
                    mutant.truncate(rng.below(mutant.len()));
                }
                let path = dir.path().join(format!("f{k:04}.h5"));
                std::fs::write(&path, &mutant).unwrap();
                read(&path, None, &mut tally);
                std::fs::remove_file(&path).unwrap();
            }
        }
        eprintln!(
            "truncated and bit-flipped mutants: {} tried, {} rejected, {} accepted (4 of them the \
             valid originals), 0 panics, {:.2} s",
            tally.tried,
            tally.rejected,
            tally.accepted,
            started.elapsed().as_secs_f64()
        );
        assert!(tally.tried >= 4 * (62 + FLIPS_PER_SNAPSHOT));
    });
}

/// HDF5 1.14.6 loops forever on a global heap object of index 0 and size 0; the reader refuses
/// the file before the library sees it.
#[test]
fn a_corrupt_global_heap_is_refused_instead_of_hanging() {
    let progress = Arc::new(AtomicUsize::new(0));
    with_watchdog(Duration::from_secs(60), progress, || {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.h5");
        Snapshot::new(1, 5, false).write(&good, false);
        let mut bytes = std::fs::read(&good).unwrap();
        let heap = bytes.windows(4).position(|w| w == b"GCOL").expect("the strings' global heap");
        // The first object's header follows the 16-byte collection header: index 0, size 0.
        bytes[heap + 16..heap + 18].fill(0);
        bytes[heap + 24..heap + 32].fill(0);
        let bad = dir.path().join("stalls.h5");
        std::fs::write(&bad, &bytes).unwrap();
        let e = read(&bad, None, &mut Tally::default()).expect("rejected");
        assert!(e.to_string().contains("global heap"), "{e}");
    });
}

/// Snapshots are written in the HDF5 1.10 format (superblock version 3), whose metadata carries
/// checksums, so that corruption is detected rather than misread.
#[test]
fn snapshots_are_written_with_checksummed_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.h5");
    Snapshot::new(2, 4, false).write(&path, true);
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89HDF\r\n\x1a\n");
    assert_eq!(bytes[8], 3, "superblock version");
}
