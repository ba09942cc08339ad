//! CSV tables of serde rows: the studies' data files (`convergence.csv`, `scaling.csv`,
//! `docs/stability/*.csv`) are written through [`write_rows`] or [`write_rows_after`], so quoting
//! and escaping are the `csv` crate's (RFC 4180: a cell is quoted only where it holds a comma, a
//! quote or a line break). Numbers are written as serde gives them, `f64` in the shortest form
//! that reads back to the same value; [`Fixed`] and [`Scientific`] keep a fixed number of
//! decimals where a column is rounded on purpose (to keep a file small or a column readable).

use std::io;
use std::path::Path;

use serde::{Serialize, Serializer};

/// Writes `rows` to `path`: a header of the row type's field names (a struct deriving
/// `Serialize`), then one record per row. An empty `rows` writes an empty file.
pub fn write_rows<R: Serialize>(path: &Path, rows: impl IntoIterator<Item = R>) -> io::Result<()> {
    let mut writer = csv::Writer::from_path(path)?;
    for row in rows {
        writer.serialize(row)?;
    }
    writer.flush()
}

/// Writes `header`, then `rows` (tuples or structs, one record each), to `path`.
pub fn write_rows_after<R: Serialize>(
    path: &Path,
    header: &[&str],
    rows: impl IntoIterator<Item = R>,
) -> io::Result<()> {
    let mut writer = csv::WriterBuilder::new().has_headers(false).from_path(path)?;
    writer.write_record(header)?;
    for row in rows {
        writer.serialize(row)?;
    }
    writer.flush()
}

/// A number written with `N` decimals, as `format!("{:.N$}")` writes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed<const N: usize>(pub f64);

impl<const N: usize> Serialize for Fixed<N> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&format_args!("{:.N$}", self.0))
    }
}

/// A number in scientific notation with `N` decimals, as `format!("{:.N$e}")` writes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scientific<const N: usize>(pub f64);

impl<const N: usize> Serialize for Scientific<N> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&format_args!("{:.N$e}", self.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row<'a> {
        name: &'a str,
        count: u64,
        value: f64,
        rounded: Fixed<3>,
        rate: Scientific<2>,
        missing: Option<f64>,
    }

    #[test]
    fn rows_are_written_under_their_field_names_quoted_only_where_needed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let rows = [
            Row {
                name: "a",
                count: 1,
                value: 0.1,
                rounded: Fixed(1.0),
                rate: Scientific(1234.5),
                missing: None,
            },
            Row {
                name: "b, \"c\"",
                count: 2,
                value: 1e-7,
                rounded: Fixed(2.0 / 3.0),
                rate: Scientific(0.0),
                missing: Some(2.5),
            },
        ];
        write_rows(&path, rows).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "name,count,value,rounded,rate,missing\n\
             a,1,0.1,1.000,1.23e3,\n\
             \"b, \"\"c\"\"\",2,1e-7,0.667,0.00e0,2.5\n"
        );
        write_rows_after(&path, &["x", "y"], [(1.5, Fixed::<5>(0.123456))]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "x,y\n1.5,0.12346\n");
    }
}
