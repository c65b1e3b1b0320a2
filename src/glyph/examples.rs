//! Examples: rows of the table pinned to shape-space weights by the user (thesis §6.1,
//! "visualization by examples").

use std::io::Read;
use std::path::Path;

use super::error::GlyphError;
use super::table::{csv_error, open_csv, Table};

/// Rows of a [`Table`] pinned to weights: the user says "this item should look like
/// that shape", and a [`super::Map`] fills in the rest.
///
/// The file format is CSV with a header `label,w0,w1,…`: the first column names a row of
/// the data by its label, the others are one weight per base of the space (the header's
/// names are free, e.g. the bases' names; only their number matters).
#[derive(Clone, Debug, PartialEq)]
pub struct Examples {
    rows: Vec<usize>,
    weights: Vec<Vec<f64>>,
    bases: usize,
}

impl Examples {
    /// Reads an examples file and matches its labels to the rows of `table`; every weight
    /// vector must have `bases` entries.
    ///
    /// # Errors
    /// [`GlyphError::Io`] naming the path, or as [`Examples::from_reader`].
    pub fn read(path: impl AsRef<Path>, table: &Table, bases: usize) -> Result<Examples, GlyphError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|source| GlyphError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Examples::from_reader(std::io::BufReader::new(file), table, bases)
    }

    /// Reads examples CSV from `reader` (see the type's documentation).
    ///
    /// # Errors
    /// [`GlyphError::Csv`]; [`GlyphError::WeightCount`] when the header or a row does not
    /// have `bases` weights; [`GlyphError::MissingValue`], [`GlyphError::NotANumber`],
    /// [`GlyphError::NotFinite`] for a bad weight; [`GlyphError::UnknownLabel`],
    /// [`GlyphError::DuplicateExample`]; [`GlyphError::NoExamples`].
    pub fn from_reader(reader: impl Read, table: &Table, bases: usize) -> Result<Examples, GlyphError> {
        let (mut csv, header) = open_csv(reader)?;
        if header.len().saturating_sub(1) != bases {
            return Err(GlyphError::WeightCount {
                line: 1,
                found: header.len().saturating_sub(1),
                expected: bases,
            });
        }
        let mut pairs = Vec::new();
        for record in csv.records() {
            let record = record.map_err(csv_error)?;
            let line = record.position().map_or(0, csv::Position::line);
            if record.len() == 1 && record.get(0) == Some("") {
                continue;
            }
            if record.len() != bases + 1 {
                return Err(GlyphError::WeightCount {
                    line,
                    found: record.len().saturating_sub(1),
                    expected: bases,
                });
            }
            let label = record.get(0).unwrap_or("").to_string();
            let mut w = Vec::with_capacity(bases);
            for (k, cell) in record.iter().enumerate().skip(1) {
                let column = || header[k].clone();
                if cell.is_empty() {
                    return Err(GlyphError::MissingValue {
                        line,
                        column: column(),
                    });
                }
                let x: f64 = cell.parse().map_err(|_| GlyphError::NotANumber {
                    line,
                    column: column(),
                    value: cell.to_string(),
                })?;
                if !x.is_finite() {
                    return Err(GlyphError::NotFinite {
                        line,
                        column: column(),
                        value: cell.to_string(),
                    });
                }
                w.push(x);
            }
            pairs.push((line, label, w));
        }
        Examples::build(table, bases, pairs)
    }

    /// Examples from `(label, weights)` pairs; lines in errors count the pairs from 2 as
    /// if they followed a header.
    ///
    /// # Errors
    /// As [`Examples::from_reader`] (without the CSV errors).
    pub fn new(table: &Table, bases: usize, pairs: Vec<(String, Vec<f64>)>) -> Result<Examples, GlyphError> {
        let pairs = pairs
            .into_iter()
            .enumerate()
            .map(|(i, (l, w))| (i as u64 + 2, l, w))
            .collect();
        Examples::build(table, bases, pairs)
    }

    fn build(
        table: &Table,
        bases: usize,
        pairs: Vec<(u64, String, Vec<f64>)>,
    ) -> Result<Examples, GlyphError> {
        let mut rows = Vec::with_capacity(pairs.len());
        let mut weights = Vec::with_capacity(pairs.len());
        for (line, label, w) in pairs {
            let row = table.find(&label).ok_or_else(|| GlyphError::UnknownLabel {
                line,
                label: label.clone(),
            })?;
            if rows.contains(&row) {
                return Err(GlyphError::DuplicateExample { line, label });
            }
            if w.len() != bases {
                return Err(GlyphError::WeightCount {
                    line,
                    found: w.len(),
                    expected: bases,
                });
            }
            if let Some(x) = w.iter().find(|x| !x.is_finite()) {
                return Err(GlyphError::NotFinite {
                    line,
                    column: "weights".into(),
                    value: x.to_string(),
                });
            }
            rows.push(row);
            weights.push(w);
        }
        if rows.is_empty() {
            return Err(GlyphError::NoExamples);
        }
        Ok(Examples { rows, weights, bases })
    }

    /// Number of examples `k`, at least one.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Always false: there is at least one example.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The table rows pinned, in file order.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// The weights of each example, in file order.
    pub fn weights(&self) -> &[Vec<f64>] {
        &self.weights
    }

    /// The number of bases `m` (length of every weight vector).
    pub fn base_count(&self) -> usize {
        self.bases
    }
}
