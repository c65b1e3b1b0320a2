//! `shapespace glyphs DATA.csv (--space S.ssp | --bases A.obj B.obj …) --examples EX.csv
//! [--rbf KIND] -o sheet.png [--gltf scene.glb] [--columns c1,c2,…]`: one glyph per data row.
//!
//! The bases come from a shape space file (`shapespace space build`) or from mesh files
//! on one connectivity (same vertex count and faces, e.g. the face poses); the glyph of a
//! row is `Σ wᵢVᵢ`, its weights given by a map fitted to the examples (`glyph::Map`).
//! The sheet and the optional scene and weights file are written to temporary files
//! beside their targets and renamed only when all are complete, so a failure leaves no
//! partial output.

use std::path::{Path, PathBuf};

use crate::cli::{print_json, progress, CliError, ReadArgs, Staged};
use crate::glyph::{self, Examples, Kernel, Map, Normalization, SheetOptions, Table};
use std::io::Write;

use crate::mesh::io::write::atomically;
use crate::mesh::ShapeSet;
use crate::space::Space;

/// Arguments of `shapespace glyphs`.
#[derive(Debug, clap::Args)]
pub struct GlyphsArgs {
    /// The data table (CSV: a header row; the first text column labels the rows).
    pub data: PathBuf,
    /// The shape space (`.ssp`, from `shapespace space build`).
    #[arg(long, required_unless_present = "bases", conflicts_with = "bases")]
    pub space: Option<PathBuf>,
    /// Instead of `--space`: the bases as mesh files (OBJ/OFF/PLY) on one connectivity,
    /// in weight order.
    #[arg(long, num_args = 1..)]
    pub bases: Vec<PathBuf>,
    /// The examples (CSV `label,w0,w1,…`: a data row's label and one weight per base).
    #[arg(long)]
    pub examples: PathBuf,
    /// Radial basis map instead of the affine one: `thin-plate` or `gaussian`.
    #[arg(long)]
    pub rbf: Option<String>,
    /// Gaussian width in normalised units (default: the mean distance between examples).
    #[arg(long)]
    pub width: Option<f64>,
    /// Column scaling before the map: `zscore`, `minmax` or `none`.
    #[arg(long, default_value = "zscore")]
    pub normalize: String,
    /// Use only these numeric columns (comma-separated names).
    #[arg(long, value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// The glyph sheet (PNG).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write a glTF scene with one node per row (`.glb` binary, `.gltf` text).
    #[arg(long)]
    pub gltf: Option<PathBuf>,
    /// Also write every row's weights as CSV (`label,w0,…`).
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Pixels per glyph (square cells).
    #[arg(long, default_value_t = 160)]
    pub cell: u32,
    /// Glyphs per sheet row (default: a square grid).
    #[arg(long, default_value_t = 0)]
    pub grid: usize,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one line of JSON instead of text: `glyphs`, `bases`, `columns`, `examples`, `hull_dimension`, `output`.
    #[arg(long)]
    pub json: bool,
}

fn input(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::input(format!("{}: {e}", path.display()))
}

/// Reads the bases as one shape set (the first file's connectivity).
fn read_bases(paths: &[PathBuf], read: &ReadArgs) -> Result<ShapeSet, CliError> {
    let mut topology = None;
    let mut triangles: Option<Vec<[u32; 3]>> = None;
    let mut geometries = Vec::with_capacity(paths.len());
    let mut names = Vec::with_capacity(paths.len());
    for path in paths {
        let mesh = read.load(path)?;
        let tris = mesh.topology.triangles();
        match &triangles {
            None => triangles = Some(tris),
            Some(first) if *first != tris || mesh.topology.vertex_count() != mesh.positions.len() => {
                return Err(input(
                    path,
                    format!("not on the connectivity of {}", paths[0].display()),
                ));
            }
            Some(_) => {}
        }
        if topology.is_none() {
            topology = Some(mesh.topology);
        }
        names.push(path.file_stem().map_or_else(
            || path.display().to_string(),
            |s| s.to_string_lossy().into_owned(),
        ));
        geometries.push(mesh.positions);
    }
    let topology = topology.ok_or_else(|| CliError::input("--bases: no mesh given"))?;
    ShapeSet::new(topology, names, geometries).map_err(|e| CliError::input(format!("--bases: {e}")))
}

/// Runs `shapespace glyphs`.
///
/// # Errors
/// [`CliError::input`] for bad input or usage, or a failed write.
pub fn run(args: &GlyphsArgs) -> Result<(), CliError> {
    let normalization = Normalization::from_name(&args.normalize).ok_or_else(|| {
        CliError::input(format!(
            "unknown --normalize '{}' (zscore, minmax, none)",
            args.normalize
        ))
    })?;
    let mut table = Table::read(&args.data).map_err(|e| input(&args.data, e))?;
    if let Some(columns) = &args.columns {
        table = table.select(columns).map_err(|e| input(&args.data, e))?;
    }
    let shapes = match &args.space {
        Some(path) => Space::read(path).map_err(|e| input(path, e))?.shapes().clone(),
        None => read_bases(&args.bases, &args.read)?,
    };
    let examples =
        Examples::read(&args.examples, &table, shapes.len()).map_err(|e| input(&args.examples, e))?;
    let map = match args.rbf.as_deref() {
        None => {
            if args.width.is_some() {
                return Err(CliError::input("--width needs --rbf gaussian"));
            }
            Map::affine_with(&table, &examples, normalization)
        }
        Some("thin-plate") => {
            if args.width.is_some() {
                return Err(CliError::input("--width needs --rbf gaussian"));
            }
            Map::rbf_with(&table, &examples, Kernel::ThinPlate, normalization)
        }
        Some("gaussian") => {
            let width = match args.width {
                Some(w) => w,
                None => {
                    let w = glyph::mean_example_distance(&table, &examples, normalization);
                    if w > 0.0 {
                        w
                    } else {
                        1.0
                    }
                }
            };
            Map::rbf_with(&table, &examples, Kernel::Gaussian { width }, normalization)
        }
        Some(other) => {
            return Err(CliError::input(format!(
                "unknown --rbf '{other}' (thin-plate, gaussian)"
            )))
        }
    }
    .map_err(|e| input(&args.examples, e))?;
    let weights = map.all_weights();
    let labels = table.labels().to_vec();
    let mut options = SheetOptions::default();
    options.render.width = args.cell;
    options.render.height = args.cell;
    options.columns = args.grid;
    options.label_scale = (args.cell / 160).max(1);

    let mut staged = Staged::default();
    let sheet_tmp = staged.path(&args.output)?;
    progress::stage(&format!("drawing {} glyphs", labels.len()));
    glyph::write_sheet(&sheet_tmp, &shapes, &weights, &labels, &options)
        .map_err(|e| input(&args.output, e))?;
    if let Some(path) = &args.gltf {
        let tmp = staged.path(path)?;
        glyph::write_scene(
            &tmp,
            &shapes,
            &weights,
            &labels,
            options.grid_columns(labels.len()),
        )
        .map_err(|e| input(path, e))?;
    }
    if let Some(path) = &args.weights {
        let tmp = staged.path(path)?;
        let mut text = String::from("label");
        for name in shapes.names() {
            text.push(',');
            text.push_str(name);
        }
        text.push('\n');
        for (label, w) in labels.iter().zip(&weights) {
            let quoted = if label.contains([',', '"', '\n']) {
                format!("\"{}\"", label.replace('"', "\"\""))
            } else {
                label.clone()
            };
            text.push_str(&quoted);
            for x in w {
                text.push_str(&format!(",{x}"));
            }
            text.push('\n');
        }
        atomically(&tmp, |w| w.write_all(text.as_bytes())).map_err(CliError::input)?;
    }
    staged.commit()?;
    if args.json {
        return print_json(&serde_json::json!({
            "glyphs": labels.len(),
            "bases": shapes.len(),
            "columns": table.column_count(),
            "examples": examples.len(),
            "hull_dimension": map.hull_dimension(),
            "output": args.output,
        }));
    }
    println!(
        "{} glyphs, {} bases, {} columns, {} examples (hull dimension {}) -> {}",
        labels.len(),
        shapes.len(),
        table.column_count(),
        examples.len(),
        map.hull_dimension(),
        args.output.display()
    );
    Ok(())
}
