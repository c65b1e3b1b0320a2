//! A data table: rows are items, numeric columns are attributes (thesis §6.3).

use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

use super::error::GlyphError;

/// How attribute columns are scaled before a map is fitted, so that columns measured in
/// different units weigh alike in the radial basis distances.
///
/// The scaling is computed over all rows of the table (not only the examples), and the
/// examples live in the scaled space. An affine map gives the same weights under any of
/// these (they are affine changes of each column), a radial basis map does not.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Normalization {
    /// `(x − mean) / standard deviation` (population deviation); a constant column
    /// becomes all zeros.
    #[default]
    ZScore,
    /// `(x − min) / (max − min)`, into `[0, 1]`; a constant column becomes all zeros.
    MinMax,
    /// The values as read.
    None,
}

impl Normalization {
    /// The normalisation named `zscore`, `minmax` or `none`.
    pub fn from_name(name: &str) -> Option<Normalization> {
        match name {
            "zscore" => Some(Normalization::ZScore),
            "minmax" => Some(Normalization::MinMax),
            "none" => Some(Normalization::None),
            _ => None,
        }
    }
}

/// A per-column affine scaling `x ↦ (x − offset) · factor`.
#[derive(Clone, Debug, PartialEq)]
pub struct Scaling {
    /// Subtracted first, one per column.
    pub offset: Vec<f64>,
    /// Then multiplied, one per column (0 for a constant column).
    pub factor: Vec<f64>,
}

impl Scaling {
    /// Applies the scaling to one row.
    pub fn apply(&self, row: &[f64]) -> Vec<f64> {
        row.iter()
            .zip(self.offset.iter().zip(&self.factor))
            .map(|(x, (o, f))| (x - o) * f)
            .collect()
    }
}

/// A table of items: one label and `d` finite numbers per row.
///
/// Read from CSV ([`Table::read`]): the first line is the header; a column is *numeric*
/// when more than half of its non-empty cells parse as numbers (so one typo does not turn
/// a numeric column into text), otherwise it is *text*. The first text column labels the
/// rows (row numbers `1`, `2`, … when there is none); other text columns are ignored.
/// Every cell of a numeric column must be a finite number.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    label_column: Option<String>,
    labels: Vec<String>,
    lines: Vec<u64>,
    columns: Vec<String>,
    ignored: Vec<String>,
    /// Row-major, `labels.len() × columns.len()`.
    values: Vec<f64>,
}

/// Parses a cell as a number, as the table reader does (surrounding blanks ignored).
fn parse_number(cell: &str) -> Option<f64> {
    cell.trim().parse::<f64>().ok()
}

pub(super) fn csv_error(source: csv::Error) -> GlyphError {
    let line = source.position().map(csv::Position::line);
    GlyphError::Csv { line, source }
}

/// A CSV reader as tables and examples files are read (a header row, rows of any length,
/// cells trimmed) and its header.
pub(super) fn open_csv<R: Read>(reader: R) -> Result<(csv::Reader<R>, Vec<String>), GlyphError> {
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(reader);
    let header = csv
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(str::to_string)
        .collect();
    Ok((csv, header))
}

impl Table {
    /// Reads a CSV file (see the type's documentation for the rules).
    ///
    /// # Errors
    /// [`GlyphError::Io`] naming the path, or as [`Table::from_reader`].
    pub fn read(path: impl AsRef<Path>) -> Result<Table, GlyphError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|source| GlyphError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Table::from_reader(std::io::BufReader::new(file))
    }

    /// Reads CSV text from `reader`.
    ///
    /// # Errors
    /// [`GlyphError::Csv`] for broken CSV, [`GlyphError::NoRows`],
    /// [`GlyphError::EmptyColumnName`], [`GlyphError::DuplicateColumn`],
    /// [`GlyphError::FieldCount`], [`GlyphError::NoNumericColumns`], and for the cells of
    /// numeric columns [`GlyphError::MissingValue`], [`GlyphError::NotANumber`],
    /// [`GlyphError::NotFinite`]; for labels [`GlyphError::EmptyLabel`] and
    /// [`GlyphError::DuplicateLabel`]. Cell errors name the 1-based line and the column.
    pub fn from_reader(reader: impl Read) -> Result<Table, GlyphError> {
        let (mut csv, header) = open_csv(reader)?;
        let mut seen = HashMap::new();
        for (i, name) in header.iter().enumerate() {
            if name.is_empty() {
                return Err(GlyphError::EmptyColumnName { index: i + 1 });
            }
            if seen.insert(name.as_str(), i).is_some() {
                return Err(GlyphError::DuplicateColumn { name: name.clone() });
            }
        }
        let mut rows: Vec<(u64, csv::StringRecord)> = Vec::new();
        for record in csv.records() {
            let record = record.map_err(csv_error)?;
            let line = record.position().map_or(0, csv::Position::line);
            if record.len() == 1 && record.get(0) == Some("") {
                continue; // a blank line
            }
            if record.len() != header.len() {
                return Err(GlyphError::FieldCount {
                    line,
                    found: record.len(),
                    expected: header.len(),
                });
            }
            rows.push((line, record));
        }
        if rows.is_empty() || header.is_empty() {
            return Err(GlyphError::NoRows);
        }
        // Column kinds: numeric when most non-empty cells are numbers.
        let numeric: Vec<bool> = (0..header.len())
            .map(|c| {
                let (mut numbers, mut filled) = (0usize, 0usize);
                for (_, r) in &rows {
                    let cell = r.get(c).unwrap_or("");
                    if !cell.is_empty() {
                        filled += 1;
                        numbers += usize::from(parse_number(cell).is_some());
                    }
                }
                filled > 0 && 2 * numbers > filled
            })
            .collect();
        let label_index = (0..header.len()).find(|&c| !numeric[c]);
        let columns: Vec<String> = (0..header.len())
            .filter(|&c| numeric[c])
            .map(|c| header[c].clone())
            .collect();
        if columns.is_empty() {
            return Err(GlyphError::NoNumericColumns);
        }
        let ignored = (0..header.len())
            .filter(|&c| !numeric[c] && Some(c) != label_index)
            .map(|c| header[c].clone())
            .collect();
        let mut values = Vec::with_capacity(rows.len() * columns.len());
        let mut labels = Vec::with_capacity(rows.len());
        let mut lines = Vec::with_capacity(rows.len());
        for (k, (line, record)) in rows.iter().enumerate() {
            for c in (0..header.len()).filter(|&c| numeric[c]) {
                let cell = record.get(c).unwrap_or("");
                let column = || header[c].clone();
                if cell.is_empty() {
                    return Err(GlyphError::MissingValue {
                        line: *line,
                        column: column(),
                    });
                }
                let x = parse_number(cell).ok_or_else(|| GlyphError::NotANumber {
                    line: *line,
                    column: column(),
                    value: cell.to_string(),
                })?;
                if !x.is_finite() {
                    return Err(GlyphError::NotFinite {
                        line: *line,
                        column: column(),
                        value: cell.to_string(),
                    });
                }
                values.push(x);
            }
            let label = match label_index {
                Some(c) => record.get(c).unwrap_or("").to_string(),
                None => (k + 1).to_string(),
            };
            if label.is_empty() {
                return Err(GlyphError::EmptyLabel { line: *line });
            }
            labels.push(label);
            lines.push(*line);
        }
        let table = Table {
            label_column: label_index.map(|c| header[c].clone()),
            labels,
            lines,
            columns,
            ignored,
            values,
        };
        table.check_labels()?;
        Ok(table)
    }

    /// A table from labels, column names and row-major values (`labels.len()` rows of
    /// `columns.len()` values), e.g. for generated data. Lines are numbered as if read
    /// from a file with a header (row `i` on line `i + 2`).
    ///
    /// # Errors
    /// [`GlyphError::Shape`] when the sizes do not fit, [`GlyphError::NoRows`],
    /// [`GlyphError::NoNumericColumns`], [`GlyphError::DuplicateColumn`],
    /// [`GlyphError::NotFinite`], [`GlyphError::EmptyLabel`],
    /// [`GlyphError::DuplicateLabel`].
    pub fn from_rows(
        labels: Vec<String>,
        columns: Vec<String>,
        values: Vec<f64>,
    ) -> Result<Table, GlyphError> {
        if labels.is_empty() {
            return Err(GlyphError::NoRows);
        }
        if columns.is_empty() {
            return Err(GlyphError::NoNumericColumns);
        }
        if values.len() != labels.len() * columns.len() {
            return Err(GlyphError::Shape {
                what: format!(
                    "{} values for {} rows × {} columns",
                    values.len(),
                    labels.len(),
                    columns.len()
                ),
            });
        }
        let mut seen = HashMap::new();
        for name in &columns {
            if seen.insert(name.as_str(), ()).is_some() {
                return Err(GlyphError::DuplicateColumn { name: name.clone() });
            }
        }
        let lines: Vec<u64> = (0..labels.len() as u64).map(|i| i + 2).collect();
        for (i, x) in values.iter().enumerate() {
            if !x.is_finite() {
                return Err(GlyphError::NotFinite {
                    line: lines[i / columns.len()],
                    column: columns[i % columns.len()].clone(),
                    value: x.to_string(),
                });
            }
        }
        for (l, label) in lines.iter().zip(&labels) {
            if label.is_empty() {
                return Err(GlyphError::EmptyLabel { line: *l });
            }
        }
        let table = Table {
            label_column: None,
            labels,
            lines,
            columns,
            ignored: Vec::new(),
            values,
        };
        table.check_labels()?;
        Ok(table)
    }

    fn check_labels(&self) -> Result<(), GlyphError> {
        let mut first: HashMap<&str, u64> = HashMap::with_capacity(self.labels.len());
        for (label, &line) in self.labels.iter().zip(&self.lines) {
            if let Some(&f) = first.get(label.as_str()) {
                return Err(GlyphError::DuplicateLabel {
                    label: label.clone(),
                    first: f,
                    second: line,
                });
            }
            first.insert(label, line);
        }
        Ok(())
    }

    /// Keeps only the numeric columns `names`, in that order (the CLI's `--columns`).
    ///
    /// # Errors
    /// [`GlyphError::TextColumn`] for the label or an ignored text column,
    /// [`GlyphError::UnknownColumn`] for a name not in the header,
    /// [`GlyphError::DuplicateColumn`] for a name given twice, and
    /// [`GlyphError::NoNumericColumns`] for an empty list.
    pub fn select<S: AsRef<str>>(&self, names: &[S]) -> Result<Table, GlyphError> {
        if names.is_empty() {
            return Err(GlyphError::NoNumericColumns);
        }
        let mut picked = Vec::with_capacity(names.len());
        for name in names {
            let name = name.as_ref();
            if let Some(c) = self.columns.iter().position(|c| c == name) {
                if picked.contains(&c) {
                    return Err(GlyphError::DuplicateColumn { name: name.into() });
                }
                picked.push(c);
            } else if self.label_column.as_deref() == Some(name) || self.ignored.iter().any(|c| c == name) {
                return Err(GlyphError::TextColumn { name: name.into() });
            } else {
                return Err(GlyphError::UnknownColumn {
                    name: name.into(),
                    available: self.columns.join(","),
                });
            }
        }
        let d = self.columns.len();
        let values = (0..self.labels.len())
            .flat_map(|r| picked.iter().map(move |&c| self.values[r * d + c]))
            .collect();
        Ok(Table {
            columns: picked.iter().map(|&c| self.columns[c].clone()).collect(),
            values,
            ..self.clone()
        })
    }

    /// Number of rows (items), at least one.
    pub fn row_count(&self) -> usize {
        self.labels.len()
    }

    /// Number of numeric columns `d`, at least one.
    pub fn column_count(&self) -> usize {
        self.columns.len()
    }

    /// The numeric columns' names, in file order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The name of the label column, or `None` when rows are labelled by number.
    pub fn label_column(&self) -> Option<&str> {
        self.label_column.as_deref()
    }

    /// Text columns other than the label column, which are not used.
    pub fn ignored_columns(&self) -> &[String] {
        &self.ignored
    }

    /// All row labels, in file order.
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// The 1-based file line of each row.
    pub fn lines(&self) -> &[u64] {
        &self.lines
    }

    /// The values of row `i` (`None` past the end).
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let d = self.columns.len();
        self.values.get(i * d..(i + 1) * d)
    }

    /// The row labelled `label`.
    pub fn find(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The scaling `normalization` gives each column, computed over all rows.
    pub fn scaling(&self, normalization: Normalization) -> Scaling {
        let (n, d) = (self.row_count(), self.column_count());
        let column = |c: usize| (0..n).map(move |r| self.values[r * d + c]);
        let (offset, factor) = (0..d)
            .map(|c| match normalization {
                Normalization::None => (0.0, 1.0),
                Normalization::ZScore => {
                    let mean = column(c).sum::<f64>() / n as f64;
                    let var = column(c).map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
                    let sd = var.sqrt();
                    (mean, if sd > 0.0 && sd.is_finite() { 1.0 / sd } else { 0.0 })
                }
                Normalization::MinMax => {
                    let lo = column(c).fold(f64::INFINITY, f64::min);
                    let hi = column(c).fold(f64::NEG_INFINITY, f64::max);
                    let span = hi - lo;
                    (
                        lo,
                        if span > 0.0 && span.is_finite() {
                            1.0 / span
                        } else {
                            0.0
                        },
                    )
                }
            })
            .unzip();
        Scaling { offset, factor }
    }
}
