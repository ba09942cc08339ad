//! The on-disk contract of the `sph` output: HDF5 snapshots and their XDMF index.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use hdf5::types::{FloatSize, IntSize, TypeDescriptor};
use sph_io::snapshot::{
    read_snapshot, write_snapshot, Field, FieldData, Header, OwnedData, OwnedField, SnapshotError,
    POSITION_XYZ_PATH,
};
use sph_io::xdmf::{write_xdmf, XdmfEntry};

/// Owned values of a snapshot, from which `Field`s borrow.
struct Values {
    dimension: usize,
    n: usize,
    reals: Vec<(&'static str, Vec<usize>, Vec<f64>)>,
    body: Vec<i32>,
}

impl Values {
    /// Every kind of field of a `dimension`-D run of `n` particles, with distinct values.
    fn new(dimension: usize, n: usize, seed: f64) -> Self {
        let series = |offset: f64, len: usize| -> Vec<f64> {
            (0..len).map(|i| seed + offset + (i as f64) * 0.37 - (i as f64).sin() * 1e-3).collect()
        };
        let d = dimension;
        let mut reals = vec![
            ("position", vec![n, d], series(0.0, n * d)),
            ("velocity", vec![n, d], series(10.0, n * d)),
            ("stress", vec![n, d, d], series(20.0, n * d * d)),
        ];
        for (k, name) in [
            "density",
            "pressure",
            "mass",
            "smoothing_length",
            "internal_energy",
            "plastic_strain",
            "von_mises",
        ]
        .into_iter()
        .enumerate()
        {
            reals.push((name, vec![n], series(100.0 * (k + 1) as f64, n)));
        }
        let body = (0..n).map(|i| (i % 3) as i32 - 1).collect();
        Values { dimension, n, reals, body }
    }

    fn fields(&self) -> Vec<Field<'_>> {
        let mut fields: Vec<Field<'_>> = self
            .reals
            .iter()
            .map(|(name, shape, values)| Field { name, shape: shape.clone(), data: FieldData::Real(values) })
            .collect();
        fields.push(Field { name: "body", shape: vec![self.n], data: FieldData::Integer(&self.body) });
        fields
    }

    fn header(&self, time: f64, step: u64) -> Header {
        Header {
            time,
            step,
            dimension: self.dimension,
            formulation: "moving referential frame".to_owned(),
            kernel: "Wendland C2 (ψ)".to_owned(),
        }
    }
}

fn by_name(fields: Vec<OwnedField>) -> BTreeMap<String, OwnedField> {
    fields.into_iter().map(|field| (field.name.clone(), field)).collect()
}

fn assert_fields_equal(written: &[Field<'_>], read: &[OwnedField]) {
    let read = by_name(read.to_vec());
    assert_eq!(read.len(), written.len(), "number of fields");
    for field in written {
        let back = &read[field.name];
        assert_eq!(back.shape, field.shape, "shape of {}", field.name);
        match (field.data, &back.data) {
            (FieldData::Real(expected), OwnedData::Real(actual)) => {
                let expected: Vec<u64> = expected.iter().map(|x| x.to_bits()).collect();
                let actual: Vec<u64> = actual.iter().map(|x| x.to_bits()).collect();
                assert_eq!(actual, expected, "values of {}", field.name);
            }
            (FieldData::Integer(expected), OwnedData::Integer(actual)) => {
                assert_eq!(&actual[..], expected, "values of {}", field.name);
            }
            (_, other) => panic!("{} read back with the wrong type: {other:?}", field.name),
        }
    }
}

fn directory_listing(directory: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(directory)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn round_trip_2d_every_kind_of_field() {
    let directory = tempfile::tempdir().unwrap();
    let path = directory.path().join("snapshot_000042.h5");
    let values = Values::new(2, 7, 0.5);
    let header = values.header(1.25e-3, 42);
    let fields = values.fields();
    write_snapshot(&path, &header, &fields, false).unwrap();

    let (read_header, read_fields) = read_snapshot(&path).unwrap();
    assert_eq!(read_header, header);
    assert_eq!(read_header.time.to_bits(), header.time.to_bits());
    assert_fields_equal(&fields, &read_fields);
    let names: Vec<&str> = read_fields.iter().map(|field| field.name.as_str()).collect();
    let mut sorted = names.clone();
    sorted.sort_unstable();
    assert_eq!(names, sorted, "fields are returned sorted by name");

    // The attribute types are part of the contract (h5py returns `str` for the strings).
    let file = hdf5::File::open(&path).unwrap();
    let descriptor = |name: &str| file.attr(name).unwrap().dtype().unwrap().to_descriptor().unwrap();
    assert_eq!(descriptor("time"), TypeDescriptor::Float(FloatSize::U8));
    assert_eq!(descriptor("step"), TypeDescriptor::Unsigned(IntSize::U8));
    assert_eq!(descriptor("dimension"), TypeDescriptor::Unsigned(IntSize::U8));
    assert_eq!(descriptor("formulation"), TypeDescriptor::VarLenUnicode);
    assert_eq!(descriptor("kernel"), TypeDescriptor::VarLenUnicode);
    let stress = file.dataset("particles/stress").unwrap();
    assert_eq!(stress.shape(), vec![7, 2, 2]);
    let body = file.dataset("particles/body").unwrap();
    assert_eq!(body.dtype().unwrap().to_descriptor().unwrap(), TypeDescriptor::Integer(IntSize::U4));
    assert!(!file.link_exists("xdmf"), "the padded position is for 1D only");
}

#[test]
fn owned_fields_write_back_identically() {
    let directory = tempfile::tempdir().unwrap();
    let first = directory.path().join("a.h5");
    let second = directory.path().join("b.h5");
    let values = Values::new(3, 4, 2.0);
    write_snapshot(&first, &values.header(0.0, 0), &values.fields(), false).unwrap();
    let (header, fields) = read_snapshot(&first).unwrap();
    let borrowed: Vec<Field<'_>> = fields.iter().map(OwnedField::as_field).collect();
    write_snapshot(&second, &header, &borrowed, true).unwrap();
    let (header_again, fields_again) = read_snapshot(&second).unwrap();
    assert_eq!(header_again, header);
    assert_eq!(fields_again, fields);
}

#[test]
fn length_mismatch_is_an_error_and_leaves_nothing_behind() {
    let directory = tempfile::tempdir().unwrap();
    let path = directory.path().join("bad.h5");
    let values = Values::new(2, 3, 0.0);
    let mut fields = values.fields();
    let short = [1.0, 2.0, 3.0];
    fields.push(Field { name: "shear_modulus", shape: vec![3, 2], data: FieldData::Real(&short) });
    let error = write_snapshot(&path, &values.header(0.0, 0), &fields, false).unwrap_err();
    match &error {
        SnapshotError::LengthMismatch { field, shape, len, expected, .. } => {
            assert_eq!(field, "shear_modulus");
            assert_eq!(shape, &vec![3, 2]);
            assert_eq!((*len, *expected), (3, 6));
        }
        other => panic!("expected a length mismatch, got {other:?}"),
    }
    let message = error.to_string();
    assert!(message.contains("bad.h5"), "{message}");
    assert!(message.contains("shear_modulus"), "{message}");
    assert!(directory_listing(directory.path()).is_empty());
}

#[test]
fn invalid_inputs_are_rejected() {
    let directory = tempfile::tempdir().unwrap();
    let path = directory.path().join("bad.h5");
    let values = Values::new(2, 3, 0.0);
    let header = values.header(0.0, 0);
    let fields = values.fields();
    let reject = |header: &Header, fields: &[Field<'_>]| match write_snapshot(&path, header, fields, false) {
        Err(SnapshotError::InvalidInput { reason, .. }) => reason,
        other => panic!("expected invalid input, got {other:?}"),
    };

    let mut twice = fields.clone();
    twice.push(fields[3].clone());
    assert!(reject(&header, &twice).contains("twice"));

    let mut slashed = fields.clone();
    slashed[3].name = "a/b";
    assert!(reject(&header, &slashed).contains("a/b"));

    let other_count = [0.0; 4];
    let mut uneven = fields.clone();
    uneven.push(Field { name: "extra", shape: vec![4], data: FieldData::Real(&other_count) });
    assert!(reject(&header, &uneven).contains("particles"));

    let mut flat = fields.clone();
    flat[0].shape = vec![6];
    assert!(reject(&header, &flat).contains("position"));

    let mut four_d = header.clone();
    four_d.dimension = 4;
    assert!(reject(&four_d, &fields).contains("dimension"));

    assert!(directory_listing(directory.path()).is_empty());
}

#[test]
fn write_leaves_no_temporary_file_and_replaces_an_existing_snapshot() {
    let directory = tempfile::tempdir().unwrap();
    let path = directory.path().join("snapshot.h5");
    let first = Values::new(2, 5, 0.0);
    write_snapshot(&path, &first.header(0.0, 0), &first.fields(), false).unwrap();
    assert_eq!(directory_listing(directory.path()), ["snapshot.h5"]);

    let second = Values::new(2, 9, 1.0);
    write_snapshot(&path, &second.header(0.5, 10), &second.fields(), true).unwrap();
    assert_eq!(directory_listing(directory.path()), ["snapshot.h5"]);
    let (header, fields) = read_snapshot(&path).unwrap();
    assert_eq!(header, second.header(0.5, 10));
    assert_fields_equal(&second.fields(), &fields);
}

#[test]
fn compressed_snapshot_reads_back_identically() {
    let directory = tempfile::tempdir().unwrap();
    let plain = directory.path().join("plain.h5");
    let packed = directory.path().join("packed.h5");
    let values = Values::new(2, 5000, 3.0);
    let header = values.header(2.0, 7);
    let fields = values.fields();
    write_snapshot(&plain, &header, &fields, false).unwrap();
    write_snapshot(&packed, &header, &fields, true).unwrap();

    let (plain_header, plain_fields) = read_snapshot(&plain).unwrap();
    let (packed_header, packed_fields) = read_snapshot(&packed).unwrap();
    assert_eq!(packed_header, plain_header);
    assert_eq!(packed_fields, plain_fields);
    assert_fields_equal(&fields, &packed_fields);

    let file = hdf5::File::open(&packed).unwrap();
    let density = file.dataset("particles/density").unwrap();
    assert!(density.is_chunked());
    assert!(density.filters().contains(&hdf5::filters::Filter::Deflate(4)));
    let plain_file = hdf5::File::open(&plain).unwrap();
    assert!(plain_file.dataset("particles/density").unwrap().filters().is_empty());
    let size = |path: &Path| fs::metadata(path).unwrap().len();
    assert!(size(&packed) < size(&plain), "compression makes the file smaller");
}

// A small XML parser, enough to check that the XDMF index is well-formed and to walk it.

#[derive(Debug)]
struct Element {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Element>,
    text: String,
}

impl Element {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes.iter().find(|(key, _)| key == name).map(|(_, value)| value.as_str())
    }

    fn children_named(&self, name: &str) -> Vec<&Element> {
        self.children.iter().filter(|child| child.name == name).collect()
    }

    fn child(&self, name: &str) -> &Element {
        match self.children_named(name)[..] {
            [child] => child,
            [] => panic!("<{}> has no <{name}>", self.name),
            _ => panic!("<{}> has several <{name}>", self.name),
        }
    }

    fn descendants<'a>(&'a self, name: &str, found: &mut Vec<&'a Element>) {
        for child in &self.children {
            if child.name == name {
                found.push(child);
            }
            child.descendants(name, found);
        }
    }
}

struct Parser<'a> {
    rest: &'a str,
}

impl<'a> Parser<'a> {
    fn parse_document(text: &'a str) -> Result<Element, String> {
        let mut parser = Parser { rest: text };
        if parser.rest.starts_with("<?xml") {
            let end = parser.rest.find("?>").ok_or("unterminated XML declaration")?;
            parser.rest = &parser.rest[end + 2..];
        }
        parser.skip_misc()?;
        let root = parser.element()?;
        parser.skip_misc()?;
        if !parser.rest.is_empty() {
            return Err(format!("content after the root element: {:.40}", parser.rest));
        }
        Ok(root)
    }

    fn skip_misc(&mut self) -> Result<(), String> {
        loop {
            self.rest = self.rest.trim_start();
            if self.rest.starts_with("<!--") {
                let end = self.rest.find("-->").ok_or("unterminated comment")?;
                self.rest = &self.rest[end + 3..];
            } else {
                return Ok(());
            }
        }
    }

    fn name(&mut self) -> Result<String, String> {
        let end =
            self.rest.find(|c: char| !(c.is_alphanumeric() || "_:-.".contains(c))).unwrap_or(self.rest.len());
        let name = &self.rest[..end];
        match name.chars().next() {
            Some(first) if first.is_alphabetic() || first == '_' || first == ':' => {}
            _ => return Err(format!("invalid name at {:.40}", self.rest)),
        }
        self.rest = &self.rest[end..];
        Ok(name.to_owned())
    }

    fn expect(&mut self, token: &str) -> Result<(), String> {
        match self.rest.strip_prefix(token) {
            Some(rest) => {
                self.rest = rest;
                Ok(())
            }
            None => Err(format!("expected `{token}` at {:.40}", self.rest)),
        }
    }

    fn element(&mut self) -> Result<Element, String> {
        self.expect("<")?;
        let name = self.name()?;
        let mut attributes: Vec<(String, String)> = Vec::new();
        loop {
            let before = self.rest.len();
            self.rest = self.rest.trim_start();
            let spaced = self.rest.len() != before;
            if let Some(rest) = self.rest.strip_prefix("/>") {
                self.rest = rest;
                return Ok(Element { name, attributes, children: Vec::new(), text: String::new() });
            }
            if let Some(rest) = self.rest.strip_prefix('>') {
                self.rest = rest;
                break;
            }
            if !spaced {
                return Err(format!("missing space before an attribute of <{name}>"));
            }
            let key = self.name()?;
            self.rest = self.rest.trim_start();
            self.expect("=")?;
            self.rest = self.rest.trim_start();
            let quote = self.rest.chars().next().ok_or("unterminated tag")?;
            if quote != '"' && quote != '\'' {
                return Err(format!("unquoted value of attribute {key} of <{name}>"));
            }
            let end =
                self.rest[1..].find(quote).ok_or_else(|| format!("unterminated value of attribute {key}"))?;
            let raw = &self.rest[1..1 + end];
            if raw.contains('<') {
                return Err(format!("`<` in the value of attribute {key} of <{name}>"));
            }
            if attributes.iter().any(|(existing, _)| *existing == key) {
                return Err(format!("attribute {key} repeated in <{name}>"));
            }
            attributes.push((key, decode(raw)?));
            self.rest = &self.rest[end + 2..];
        }
        let mut children = Vec::new();
        let mut text = String::new();
        loop {
            let next = self.rest.find('<').ok_or_else(|| format!("<{name}> is not closed"))?;
            text.push_str(&decode(&self.rest[..next])?);
            self.rest = &self.rest[next..];
            if self.rest.starts_with("</") {
                self.rest = &self.rest[2..];
                let closing = self.name()?;
                if closing != name {
                    return Err(format!("<{name}> closed by </{closing}>"));
                }
                self.rest = self.rest.trim_start();
                self.expect(">")?;
                return Ok(Element { name, attributes, children, text });
            } else if self.rest.starts_with("<!--") {
                self.skip_misc()?;
            } else {
                children.push(self.element()?);
            }
        }
    }
}

fn decode(raw: &str) -> Result<String, String> {
    let mut decoded = String::new();
    let mut rest = raw;
    while let Some(start) = rest.find('&') {
        decoded.push_str(&rest[..start]);
        let end = rest[start..].find(';').ok_or_else(|| format!("unterminated entity in {raw:?}"))?;
        let entity = &rest[start + 1..start + end];
        let character = match entity {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = entity.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()
                } else if let Some(decimal) = entity.strip_prefix('#') {
                    decimal.parse().ok()
                } else {
                    None
                };
                code.and_then(char::from_u32)
                    .ok_or_else(|| format!("unknown entity &{entity}; in {raw:?}"))?
            }
        };
        decoded.push(character);
        rest = &rest[start + end + 1..];
    }
    decoded.push_str(rest);
    Ok(decoded)
}

fn parse_xdmf(path: &Path) -> Element {
    let text = fs::read_to_string(path).unwrap();
    let root = Parser::parse_document(&text).unwrap_or_else(|error| panic!("{error}\n{text}"));
    assert_eq!(root.name, "Xdmf");
    root
}

/// Checks that the `DataItem` names an existing dataset with the shape and type it claims, and
/// returns that shape.
fn check_data_item(directory: &Path, item: &Element) -> Vec<usize> {
    assert_eq!(item.attribute("Format"), Some("HDF"));
    let dimensions: Vec<usize> = item
        .attribute("Dimensions")
        .unwrap()
        .split_whitespace()
        .map(|extent| extent.parse().unwrap())
        .collect();
    let (file_name, dataset_path) = item.text.trim().split_once(':').unwrap();
    let file = hdf5::File::open(directory.join(file_name))
        .unwrap_or_else(|error| panic!("{file_name} named in the index: {error}"));
    let dataset = file
        .dataset(dataset_path)
        .unwrap_or_else(|error| panic!("{file_name}:{dataset_path} named in the index: {error}"));
    assert_eq!(dataset.shape(), dimensions, "shape of {file_name}:{dataset_path}");
    let expected = match (item.attribute("NumberType"), item.attribute("Precision")) {
        (Some("Float"), Some("8")) => TypeDescriptor::Float(FloatSize::U8),
        (Some("Int"), Some("4")) => TypeDescriptor::Integer(IntSize::U4),
        other => panic!("unexpected number type {other:?}"),
    };
    assert_eq!(
        dataset.dtype().unwrap().to_descriptor().unwrap(),
        expected,
        "type of {file_name}:{dataset_path}"
    );
    dimensions
}

/// Checks one uniform grid of the index against its snapshot, and returns the attribute types
/// by field name.
fn check_grid(directory: &Path, grid: &Element, n: usize, dimension: usize) -> BTreeMap<String, String> {
    let topology = grid.child("Topology");
    assert_eq!(topology.attribute("TopologyType"), Some("Polyvertex"));
    assert_eq!(topology.attribute("NumberOfElements"), Some(n.to_string().as_str()));

    let geometry = grid.child("Geometry");
    let expected_type = if dimension == 2 { "XY" } else { "XYZ" };
    assert_eq!(geometry.attribute("GeometryType"), Some(expected_type));
    let geometry_shape = check_data_item(directory, geometry.child("DataItem"));
    assert_eq!(geometry_shape, vec![n, if dimension == 2 { 2 } else { 3 }]);

    let mut types = BTreeMap::new();
    for attribute in grid.children_named("Attribute") {
        assert_eq!(attribute.attribute("Center"), Some("Node"));
        let shape = check_data_item(directory, attribute.child("DataItem"));
        assert_eq!(shape[0], n);
        types.insert(
            attribute.attribute("Name").unwrap().to_owned(),
            attribute.attribute("AttributeType").unwrap().to_owned(),
        );
    }
    types
}

#[test]
fn xdmf_2d_series_is_well_formed_and_names_existing_datasets() {
    let directory = tempfile::tempdir().unwrap();
    let mut entries = Vec::new();
    let times = [0.0, 0.125, 1.0e-7];
    for (step, time) in times.into_iter().enumerate() {
        let values = Values::new(2, 6, step as f64);
        let header = values.header(time, step as u64 * 10);
        let fields = values.fields();
        let file_name = format!("snapshot_{step:06}.h5");
        write_snapshot(&directory.path().join(&file_name), &header, &fields, step == 1).unwrap();
        entries.push(XdmfEntry::from_snapshot(file_name, &header, &fields));
    }
    let index = directory.path().join("run.xdmf");
    write_xdmf(&index, &entries).unwrap();
    assert!(directory_listing(directory.path()).iter().all(|name| !name.ends_with(".tmp")));

    let root = parse_xdmf(&index);
    let collection = root.child("Domain").child("Grid");
    assert_eq!(collection.attribute("GridType"), Some("Collection"));
    assert_eq!(collection.attribute("CollectionType"), Some("Temporal"));
    let grids = collection.children_named("Grid");
    assert_eq!(grids.len(), times.len());
    for (grid, time) in grids.iter().zip(times) {
        let value: f64 = grid.child("Time").attribute("Value").unwrap().parse().unwrap();
        assert_eq!(value.to_bits(), time.to_bits());
        let types = check_grid(directory.path(), grid, 6, 2);
        assert!(!types.contains_key("position"), "the position is the geometry");
        assert_eq!(types["velocity"], "Vector");
        assert_eq!(types["stress"], "Matrix");
        assert_eq!(types["density"], "Scalar");
        assert_eq!(types["body"], "Scalar");
        assert_eq!(types.len(), 10);
    }
    let mut items = Vec::new();
    root.descendants("DataItem", &mut items);
    assert_eq!(items.len(), times.len() * 11);
}

#[test]
fn xdmf_1d_and_3d_geometries() {
    let directory = tempfile::tempdir().unwrap();
    for dimension in [1, 3] {
        let values = Values::new(dimension, 4, 1.0);
        let header = values.header(0.5, 3);
        let fields = values.fields();
        let file_name = format!("snapshot_{dimension}d.h5");
        let path = directory.path().join(&file_name);
        write_snapshot(&path, &header, &fields, false).unwrap();
        let index = directory.path().join(format!("run_{dimension}d.xdmf"));
        write_xdmf(&index, &[XdmfEntry::from_snapshot(&file_name, &header, &fields)]).unwrap();

        let root = parse_xdmf(&index);
        let grid = root.child("Domain").child("Grid").child("Grid");
        let types = check_grid(directory.path(), grid, 4, dimension);
        let geometry = grid.child("Geometry").child("DataItem");
        let file = hdf5::File::open(&path).unwrap();
        if dimension == 1 {
            assert_eq!(geometry.text, format!("{file_name}:{POSITION_XYZ_PATH}"));
            assert_eq!(types["velocity"], "Scalar");
            assert_eq!(types["stress"], "Matrix");
            let padded: Vec<f64> = file.dataset(POSITION_XYZ_PATH).unwrap().read_raw().unwrap();
            let x = &values.reals[0].2;
            let expected: Vec<f64> = x.iter().flat_map(|&x| [x, 0.0, 0.0]).collect();
            assert_eq!(padded, expected);
            let (_, read_fields) = read_snapshot(&path).unwrap();
            assert_fields_equal(&fields, &read_fields);
        } else {
            assert_eq!(geometry.text, format!("{file_name}:/particles/position"));
            assert_eq!(types["velocity"], "Vector");
            assert_eq!(types["stress"], "Tensor");
            assert!(!file.link_exists("xdmf"));
        }
    }
}

#[test]
fn xdmf_escapes_names() {
    let directory = tempfile::tempdir().unwrap();
    let values = Values::new(2, 3, 0.0);
    let header = values.header(0.0, 0);
    let odd = [1.0, 2.0, 3.0];
    let odd_name = "a<b> & \"c\" 'd'";
    let mut fields = values.fields();
    fields.push(Field { name: odd_name, shape: vec![3], data: FieldData::Real(&odd) });
    let file_name = "R&D <1>.h5";
    write_snapshot(&directory.path().join(file_name), &header, &fields, false).unwrap();
    let index = directory.path().join("index.xdmf");
    write_xdmf(&index, &[XdmfEntry::from_snapshot(file_name, &header, &fields)]).unwrap();

    let text = fs::read_to_string(&index).unwrap();
    assert!(!text.contains(odd_name) && !text.contains(file_name));
    let root = parse_xdmf(&index);
    let grid = root.child("Domain").child("Grid").child("Grid");
    assert_eq!(grid.attribute("Name"), Some(file_name));
    let types = check_grid(directory.path(), grid, 3, 2);
    assert_eq!(types[odd_name], "Scalar");
}

#[test]
fn xdmf_rejects_what_it_cannot_describe() {
    let directory = tempfile::tempdir().unwrap();
    let index = directory.path().join("index.xdmf");
    let values = Values::new(2, 3, 0.0);
    let header = values.header(0.0, 0);
    let fields = values.fields();
    let good = XdmfEntry::from_snapshot("s.h5", &header, &fields);
    let reject = |entry: XdmfEntry| {
        let error = write_xdmf(&index, &[good.clone(), entry]).unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput);
        error.to_string()
    };

    let mut no_position = good.clone();
    no_position.fields.retain(|(name, _, _)| name != "position");
    assert!(reject(no_position).contains("position"));

    let mut colon = good.clone();
    colon.file_name = "c:s.h5".to_owned();
    assert!(reject(colon).contains("c:s.h5"));

    let mut short = good.clone();
    short.fields[4].1 = vec![2];
    assert!(reject(short).contains("particle count"));

    let mut infinite = good.clone();
    infinite.time = f64::INFINITY;
    assert!(reject(infinite).contains("time"));

    assert!(directory_listing(directory.path()).is_empty(), "nothing was written");
}

#[test]
fn reading_something_else_is_a_format_error() {
    let directory = tempfile::tempdir().unwrap();
    let path = directory.path().join("other.h5");
    let file = hdf5::File::create(&path).unwrap();
    file.new_attr::<f64>().shape(()).create("time").unwrap().write_scalar(&1.0).unwrap();
    file.close().unwrap();
    match read_snapshot(&path) {
        Err(error @ SnapshotError::Format { .. }) => {
            let message = error.to_string();
            assert!(message.contains("other.h5") && message.contains("step"), "{message}");
        }
        other => panic!("expected a format error, got {other:?}"),
    }
    match read_snapshot(&directory.path().join("missing.h5")) {
        Err(error @ SnapshotError::Io { .. }) => {
            assert!(error.to_string().contains("missing.h5"));
        }
        other => panic!("expected an I/O error, got {other:?}"),
    }
}
