//! Why a table, an examples file, a map or a glyph output failed.

use std::path::PathBuf;

use crate::mesh::io::WriteError;
use crate::render::RenderError;

/// Errors of [`super::Table`], [`super::Examples`], [`super::Map`] and the glyph outputs.
///
/// Cells are named by their 1-based line in the file (the header is line 1) and their
/// column's header name, so a message points at the cell to fix.
#[derive(Debug, thiserror::Error)]
pub enum GlyphError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The CSV syntax is broken (e.g. an unclosed quote) or the text is not UTF-8.
    #[error("line {}: malformed CSV", line.map_or_else(|| "?".to_string(), |l| l.to_string()))]
    Csv {
        /// The line where the reader stopped, if known.
        line: Option<u64>,
        /// The reader's error.
        #[source]
        source: csv::Error,
    },
    /// The file has a header but no data rows (or no header at all).
    #[error("no data rows")]
    NoRows,
    /// Two header fields have the same name.
    #[error("column name '{name}' appears twice in the header")]
    DuplicateColumn {
        /// The repeated name.
        name: String,
    },
    /// A header field is empty.
    #[error("header field {index} (1-based) is empty")]
    EmptyColumnName {
        /// 1-based position in the header.
        index: usize,
    },
    /// A row has more or fewer fields than the header.
    #[error("line {line}: {found} fields, the header has {expected}")]
    FieldCount {
        /// 1-based line of the row.
        line: u64,
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// No column holds numbers.
    #[error("no numeric column")]
    NoNumericColumns,
    /// A cell of a numeric column is empty.
    #[error("line {line}, column '{column}': missing value")]
    MissingValue {
        /// 1-based line of the row.
        line: u64,
        /// The column's name.
        column: String,
    },
    /// A cell of a numeric column is not a number.
    #[error("line {line}, column '{column}': '{value}' is not a number")]
    NotANumber {
        /// 1-based line of the row.
        line: u64,
        /// The column's name.
        column: String,
        /// The cell's text.
        value: String,
    },
    /// A cell is NaN or infinite.
    #[error("line {line}, column '{column}': '{value}' is not finite")]
    NotFinite {
        /// 1-based line of the row.
        line: u64,
        /// The column's name.
        column: String,
        /// The cell's text.
        value: String,
    },
    /// A row's label is empty.
    #[error("line {line}: empty label")]
    EmptyLabel {
        /// 1-based line of the row.
        line: u64,
    },
    /// Two rows have the same label, so examples could not tell them apart.
    #[error("label '{label}' on lines {first} and {second}")]
    DuplicateLabel {
        /// The label.
        label: String,
        /// 1-based line of its first row.
        first: u64,
        /// 1-based line of the repeat.
        second: u64,
    },
    /// A requested column is not in the table.
    #[error("no column '{name}' (numeric columns: {available})")]
    UnknownColumn {
        /// The requested name.
        name: String,
        /// The numeric columns, comma-separated.
        available: String,
    },
    /// A requested column holds text, not numbers.
    #[error("column '{name}' is not numeric")]
    TextColumn {
        /// The column.
        name: String,
    },
    /// A table was built with inconsistent sizes.
    #[error("{what}")]
    Shape {
        /// What does not fit.
        what: String,
    },
    /// An example names a row the table does not have.
    #[error("line {line}: no row labelled '{label}' in the data")]
    UnknownLabel {
        /// 1-based line in the examples file.
        line: u64,
        /// The label.
        label: String,
    },
    /// The same row is pinned twice.
    #[error("line {line}: row '{label}' is already an example")]
    DuplicateExample {
        /// 1-based line in the examples file.
        line: u64,
        /// The label.
        label: String,
    },
    /// An example's weight count differs from the number of bases.
    #[error("line {line}: {found} weights, the space has {expected} bases")]
    WeightCount {
        /// 1-based line in the examples file (1 = the header).
        line: u64,
        /// Weights given.
        found: usize,
        /// Bases in the space.
        expected: usize,
    },
    /// An examples file without examples.
    #[error("no examples: pin at least one row to weights")]
    NoExamples,
    /// Two examples sit at the same point of the (normalised) data space, so no map can
    /// send them to different weights, and the radial basis system is singular.
    #[error("examples '{first}' and '{second}' have the same attribute values")]
    CoincidentExamples {
        /// One label.
        first: String,
        /// The other.
        second: String,
    },
    /// The radial basis system is numerically singular.
    #[error("the radial basis system is singular (condition number {condition:e})")]
    Singular {
        /// Ratio of the largest to the smallest singular value (may be infinite).
        condition: f64,
    },
    /// A Gaussian width that is not a finite positive number.
    #[error("Gaussian width {width} (must be finite and positive)")]
    BadWidth {
        /// The width given.
        width: f64,
    },
    /// A point or weight vector of the wrong length.
    #[error("{found} values, expected {expected}")]
    Dimension {
        /// Values given.
        found: usize,
        /// Values expected.
        expected: usize,
    },
    /// A row index past the end of the table.
    #[error("row {row} of {rows}")]
    NoSuchRow {
        /// The index.
        row: usize,
        /// Rows in the table.
        rows: usize,
    },
    /// A glyph's weights give non-finite positions.
    #[error("glyph '{label}' has non-finite positions (weights too large?)")]
    NonFiniteGlyph {
        /// The row's label.
        label: String,
    },
    /// Drawing or writing the sheet failed.
    #[error("sheet: {0}")]
    Render(#[from] RenderError),
    /// Writing the glTF scene failed.
    #[error("scene: {0}")]
    Write(#[from] WriteError),
}
